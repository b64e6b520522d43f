//! `brume`: the command-line front end. Thin: parse arguments, build settings from
//! defaults ← scene file ← flags, run the [`Renderer`](brume::app::Renderer), print one
//! line of stats. Every failure prints one line naming the file and exits non-zero.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// brume: a spectral path tracer for fog, haze, sky and sun.
#[derive(Parser, Debug)]
#[command(name = "brume", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (.toml scene file, .gltf, .glb or .obj) to PNG and/or EXR.
    Render(cli::RenderArgs),
    /// Print what a scene contains and which effects a render would simulate.
    Info(cli::InfoArgs),
    /// Summary statistics of an EXR image (mean, max, non-finite pixels).
    Stats(cli::StatsArgs),
    /// Write a sky model as a lat-long EXR (an HDRI for Blender and other renderers).
    Sky(cli::SkyArgs),
    /// Compare two EXRs: mean-luminance ratio and relative RMSE of luminance.
    Compare(cli::CompareArgs),
    /// Accuracy vs time: error against a reference for swept settings (CSV, report, plot).
    Accuracy(cli::AccuracyArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => cli::render(a, std::io::stderr().is_terminal()),
        Command::Info(a) => cli::info(a),
        Command::Stats(a) => cli::stats(a),
        Command::Sky(a) => cli::sky(a),
        Command::Compare(a) => cli::compare(a),
        Command::Accuracy(a) => cli::accuracy(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(brume::Error::Interrupted(m)) => {
            eprintln!("{m}");
            // 128 + SIGINT, the shell convention for a process stopped by Ctrl-C.
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Default output path: the scene's file stem with `.png`, in the current directory.
fn default_output(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "brume".into());
    PathBuf::from(format!("{stem}.png"))
}
