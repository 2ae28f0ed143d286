//! mavguide-world
