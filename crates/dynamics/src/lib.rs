//! dynamics (placeholder, being built).
