//! pso (placeholder, being built).
