//! One module per subcommand.

pub mod catalog;
pub mod clumpfind;
pub mod cosmos;
pub mod detect;
mod example_data;
pub mod glimpse_example;
pub mod reconstruct;
pub mod simulate;
pub mod study;
