//! spline (placeholder, being built).
