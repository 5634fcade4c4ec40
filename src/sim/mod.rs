//! The fixed-step closed loop and what it records.

pub mod trace;

pub use trace::{STANDARD_COLUMNS, Trace};
