//! `vivpeak`: peak vertical VIV amplitude of bridge decks from wind-tunnel data.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use vivpeak_cli::case::Case;

/// Peak vertical vortex-induced vibration (VIV) amplitude of bridge decks, from wind-tunnel
/// data to the full bridge (Zhang, Xu & Yu's envelope model, Eq. 12).
///
/// Start with `vivpeak run examples/marra2015/case.toml`, then write a case file of your own
/// (see README.md).
#[derive(Parser, Debug)]
#[command(name = "vivpeak", version, about, long_about = None, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fit the envelope and compute peak amplitudes for a case file (TOML).
    Run {
        /// The case file.
        case: PathBuf,
        /// Print one JSON object instead of tables.
        #[arg(long)]
        json: bool,
        /// Print no warnings.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Integrate the case's `[simulate]` table in time and compare the record's steady
    /// amplitude with harmonic balance.
    Simulate {
        /// The case file.
        case: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Write the record as CSV `t,y,v` (s, m, m/s) to this file.
        #[arg(long, value_name = "SERIES.csv")]
        out: Option<PathBuf>,
        /// Print no warnings.
        #[arg(long, short)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                if io.kind() == std::io::ErrorKind::BrokenPipe {
                    return ExitCode::SUCCESS;
                }
            }
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run { case, json, quiet } => {
            let case = Case::load(&case)?;
            let report = vivpeak_cli::run::run(&case)?;
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
            if json {
                serde_json::to_writer(&mut out, &report)?;
                out.write_all(b"\n")?;
            } else {
                out.write_all(vivpeak_cli::output::render(&report).as_bytes())?;
            }
            out.flush()?;
            if !quiet {
                for w in &report.warnings {
                    eprintln!("warning: {w}");
                }
            }
            Ok(())
        }
        Command::Simulate {
            case,
            json,
            out,
            quiet,
        } => {
            let case = Case::load(&case)?;
            let report = vivpeak_cli::simulate::run(&case, out.as_deref())?;
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::new(stdout.lock());
            if json {
                serde_json::to_writer(&mut w, &report)?;
                w.write_all(b"\n")?;
            } else {
                w.write_all(vivpeak_cli::simulate::render(&report).as_bytes())?;
            }
            w.flush()?;
            if !quiet {
                for m in &report.warnings {
                    eprintln!("warning: {m}");
                }
            }
            Ok(())
        }
    }
}
