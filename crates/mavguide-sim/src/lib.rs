//! mavguide-sim
