//! `quadsim`: the command line of the quadsim simulator.

mod commands;

use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};

/// quadsim: an elastic-bladed quadrotor simulator (Estelles & Tomas-Rodriguez 2015, reproduced
/// and extended).
#[derive(Parser)]
#[command(name = "quadsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a parameter sweep in parallel: summary.csv as runs finish, resumable, MCAP per run
    /// on request.
    Sweep(commands::sweep::Args),
    /// Run one scenario: MCAP log (Foxglove), CSV, metrics JSON and a summary.
    Run {
        /// Scenario file (TOML); the built-in default (the paper's 1 m X displacement with the
        /// elastic complete model) if omitted.
        scenario: Option<PathBuf>,
        /// Output directory.
        #[arg(long, short, default_value = "quadsim-out")]
        out: PathBuf,
    },
    /// Show a scenario fully resolved, or list every scenario key.
    Scenario {
        #[command(subcommand)]
        action: ScenarioAction,
    },
    /// Build the vehicle's body tree and inspect or export it.
    Model {
        #[command(subcommand)]
        action: ModelAction,
    },
}

#[derive(Subcommand)]
enum ScenarioAction {
    /// Print the scenario with every key resolved, as TOML that runs as is, each value with its
    /// meaning, unit and allowed values as a comment.
    Show {
        /// Scenario file (TOML); the built-in default if omitted.
        scenario: Option<PathBuf>,
    },
    /// List every scenario key with its unit, allowed values and meaning.
    Keys,
}

#[derive(Subcommand)]
enum ModelAction {
    /// Print the tree: bodies, joints, DOF count, total mass and inertia.
    Info {
        /// Scenario file (TOML); the built-in paper scenario if omitted.
        scenario: Option<PathBuf>,
    },
    /// Write the body tree for other tools (URDF viewers, Pinocchio, MuJoCo) or as JSON.
    Export {
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Urdf)]
        format: Format,
        /// Output file; standard output if omitted.
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Scenario file (TOML); the built-in paper scenario if omitted.
        scenario: Option<PathBuf>,
    },
    /// Linearise about hover (or rest): A, B, C, D with named signals, as FILE.json and FILE.mat.
    Linearize {
        /// Output path; .json and .mat are appended (a .json or .mat extension is replaced).
        #[arg(long, short, default_value = "linear")]
        out: PathBuf,
        /// Operating point.
        #[arg(long, value_enum, default_value_t = Point::Hover)]
        at: Point,
        /// Scenario file (TOML); the built-in paper scenario if omitted.
        scenario: Option<PathBuf>,
    },
    /// Natural frequencies and damping ratios, labelled, at rest and at hover; and the blade
    /// against the Euler-Bernoulli cantilever.
    Modes {
        /// Scenario file (TOML); the built-in paper scenario if omitted.
        scenario: Option<PathBuf>,
    },
}

/// Operating points for linearisation.
#[derive(Clone, Copy, ValueEnum)]
pub enum Point {
    /// Hover trim with the scenario's aerodynamics.
    Hover,
    /// At rest, not rotating, in vacuum, without gravity.
    Rest,
}

/// Export formats.
#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// URDF (links, joints, inertias, visuals; springs as Gazebo extensions).
    Urdf,
    /// quadsim's own model description as JSON, springs included.
    Json,
}

/// Exit codes: 0 done, 1 an input or file error, 2 a usage error (clap), 3 a run that diverged
/// (`quadsim run`), 130 a sweep interrupted by Ctrl-C (resume it by running it again).
fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<std::process::ExitCode> {
    match cli.command {
        Command::Sweep(args) => commands::sweep::sweep(args),
        Command::Run { scenario, out } => commands::run::run(scenario.as_deref(), &out),
        Command::Model { action } => model(action).map(|()| std::process::ExitCode::SUCCESS),
        Command::Scenario { action } => {
            match action {
                ScenarioAction::Show { scenario } => {
                    let (s, source) = quadsim_io::scenario_file::load(scenario.as_deref())?;
                    commands::emit(&quadsim_io::scenario_keys::annotated(&s, &source));
                }
                ScenarioAction::Keys => commands::emit(&quadsim_io::scenario_keys::key_list()),
            }
            Ok(std::process::ExitCode::SUCCESS)
        }
    }
}

fn model(action: ModelAction) -> Result<()> {
    {
        match action {
            ModelAction::Info { scenario } => commands::model::info(scenario.as_deref()),
            ModelAction::Export {
                format,
                out,
                scenario,
            } => commands::model::export(scenario.as_deref(), format, out.as_deref()),
            ModelAction::Linearize { out, at, scenario } => {
                commands::model::linearize(scenario.as_deref(), at, &out)
            }
            ModelAction::Modes { scenario } => commands::model::modes(scenario.as_deref()),
        }
    }
}
