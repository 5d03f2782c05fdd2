//! The command line's integration tests, one binary (each file a module): the real
//! `vivpeak` binary run in temporary directories. One binary links the crate once instead
//! of seven times.

mod beyond_data;
mod bridge;
mod cli;
mod envelope_fit;
mod files;
mod fit_checks;
mod identify;
mod report;
mod simulate;
mod simulate_kernel;
mod simulate_mode;
mod snapshot;
mod util;
mod verdict;
