//! One module per `quadsim` subcommand.

pub mod model;
pub mod run;
pub mod sweep;
