#![warn(missing_docs)]
//! The `vivpeak` command line as a library: case files, jobs, and their output, so that the
//! binary stays thin and the tests and benchmarks can drive the same code.

pub mod case;
pub mod data;
pub mod diag;
pub mod examples;
pub mod files;
pub mod output;
pub mod run;
pub mod simulate;
pub mod table;
