//! mavguide-sensors
