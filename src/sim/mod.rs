//! The fixed-step closed loop ([`runner`]), what it records ([`trace`]) and
//! how a run is scored ([`metrics`]).

pub mod metrics;
pub mod runner;
pub mod trace;

pub use metrics::{Summary, summarize};
pub use runner::{RunOutput, SimError, Simulation, Stop, Tick, errors_and_rates, run_world};
pub use trace::{STANDARD_COLUMNS, Trace};
