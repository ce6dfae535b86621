//! planner (placeholder, being built).
