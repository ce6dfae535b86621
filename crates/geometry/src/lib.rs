//! geometry (placeholder, being built).
