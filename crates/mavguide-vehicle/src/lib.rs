//! mavguide-vehicle
