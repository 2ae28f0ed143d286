//! mavguide-maps
