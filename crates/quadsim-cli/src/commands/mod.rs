//! One module per `quadsim` subcommand.

pub mod model;
