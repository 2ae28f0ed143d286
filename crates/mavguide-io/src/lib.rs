//! mavguide-io
