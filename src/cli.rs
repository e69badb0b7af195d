//! Command-line arguments (clap).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Simulator of the nonholonomic manipulator (Nakamura, Chung & Sørdalen, IEEE T-RA 2001): an
/// n-joint arm driven by two motors through ball-and-wheel "nonholonomic gears".
#[derive(Debug, Parser)]
#[command(
    name = "nhsim",
    version,
    after_help = "Examples:\n  nhsim scenes\n  nhsim run paper/sim4 --plot sim4.png\n  nhsim run my_scene.toml --out out/mine --json\n  nhsim check"
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scene and write DIR/trace.csv and DIR/summary.json.
    #[command(
        after_help = "Examples:\n  nhsim run paper/sim1\n  nhsim run paper/expA --plot expA.png\n  nhsim run scenes/builtin/paper/sim3.toml --out /tmp/sim3 --json"
    )]
    Run(RunArgs),
    /// Run scenes that carry [expect] entries and compare; exit 1 on any FAIL.
    #[command(after_help = "Examples:\n  nhsim check\n  nhsim check paper/sim1 paper/expA")]
    Check(CheckArgs),
    /// List the shipped scenes.
    Scenes,
}

/// Which plant to run.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum PlantArg {
    /// The kinematic model (8)–(10), RK4.
    Kinematic,
    /// Rigid bodies with Hertz contacts and friction (not yet available).
    Dynamic,
}

/// `nhsim run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A shipped scene name (see `nhsim scenes`, e.g. paper/sim4) or a path to a .toml file.
    pub scene: String,
    /// Plant to run on (default: the scene's `simulation.plant`).
    #[arg(long, value_enum)]
    pub plant: Option<PlantArg>,
    /// Output directory (default: out/<scene name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON only.
    #[arg(long)]
    pub json: bool,
    /// Draw joint angles and inputs against time to this PNG file.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// `nhsim check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenes to check (default: every shipped scene with [expect] entries).
    pub scenes: Vec<String>,
}
