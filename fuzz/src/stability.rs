//! Placeholder, filled below.
pub fn check(_data: &[u8]) {}
