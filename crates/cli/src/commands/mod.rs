//! One module per subcommand.

pub mod catalog;
pub mod clumpfind;
pub mod detect;
pub mod reconstruct;
pub mod simulate;
pub mod study;
