//! `vivpeak`: peak vertical VIV amplitude of bridge decks from wind-tunnel data.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use vivpeak_cli::case::Case;

/// Peak vertical vortex-induced vibration (VIV) amplitude of bridge decks, from wind-tunnel
/// data to the full bridge (Zhang, Xu & Yu's envelope model, Eq. 12).
#[derive(Parser, Debug)]
#[command(
    name = "vivpeak",
    version,
    arg_required_else_help = true,
    after_help = "Start here: `vivpeak example` runs every bundled example and writes an HTML report to\n./vivpeak-examples/ (open index.html). Then write a case file of your own (README.md,\n\"The case file\") and run `vivpeak run CASE.toml` or `vivpeak report CASE.toml` (written\nto ./vivpeak-report/ unless --out DIR)."
)]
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
        /// Print every table whole, however wide (by default a table wider than 100 columns
        /// is split into parts).
        #[arg(long)]
        wide: bool,
        /// Print no warnings.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write an HTML report with figures (SVG and PNG), CSV and JSON for a case file.
    Report {
        /// The case file.
        case: PathBuf,
        /// The directory to write into (created if needed).
        #[arg(long, short, default_value = "vivpeak-report")]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run every bundled example and write their reports (the place to start).
    Example {
        /// The directory to write into (created if needed).
        #[arg(long, short, default_value = "vivpeak-examples")]
        out: PathBuf,
        /// Print nothing but errors.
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

/// A progress bar on stderr, shown only when stdout is a terminal and not `--quiet`.
fn progress(len: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stdout().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A warning as printed on stderr: wrapped to 100 columns for a terminal, one line each
/// for a pipe or a log file (where scripts match them whole).
fn warning(w: &str) -> String {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        vivpeak_cli::output::text::warning_lines(w)
    } else {
        format!("warning: {w}\n")
    }
}

/// A spinner on stderr with the step and the time so far, for jobs that may take more than
/// a second (a 10^7-value sweep, a 600-element girder, a long record): shown only when
/// stderr is a terminal and not `--quiet`; it turns on its own thread.
fn spinner(quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    // Cleared when dropped too, so that an error's message starts on a clean line.
    let bar =
        indicatif::ProgressBar::new_spinner().with_finish(indicatif::ProgressFinish::AndClear);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// The rayon pool of the run, started first thing so that its threads are up while the
/// case is read: `RAYON_NUM_THREADS` threads, else `VIVPEAK_THREADS` (the tool's older name
/// for it, e.g. 1 when many cases run side by side), else one per core. The main thread is
/// one of them: a parallel step started here runs at once and hands pieces to the others
/// rather than waking a worker and sleeping till it is done, and there are no more threads
/// than cores (measured: half the context switches; the bridge case 16.2 → 16.0 ms, the
/// 10^5-row `--json` sweep 42 → 36 ms).
fn threads_from_env() {
    // At most four threads a core: more only add start-up time (100 000 took minutes).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let n = std::env::var("RAYON_NUM_THREADS")
        .or_else(|_| std::env::var("VIVPEAK_THREADS"))
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
        .map(|n| {
            if n > 4 * cores {
                eprintln!(
                    "warning: {n} threads asked for (RAYON_NUM_THREADS / VIVPEAK_THREADS) on {cores} core(s): using {}",
                    4 * cores
                );
            }
            n.min(4 * cores)
        });
    let mut pool = rayon::ThreadPoolBuilder::new().use_current_thread();
    if let Some(n) = n {
        pool = pool.num_threads(n);
    }
    // Fails only if the pool already exists, which it cannot yet; rayon then makes its own.
    let _ = pool.build_global();
}

/// Standard output without its line buffer: a long `--json` is written in 64 KB blocks,
/// which the line buffer would search for their last newline, one by one.
#[cfg(unix)]
fn stdout_file() -> Box<dyn Write> {
    use std::os::fd::AsFd;
    match std::io::stdout().as_fd().try_clone_to_owned() {
        Ok(fd) => Box::new(std::fs::File::from(fd)),
        Err(_) => Box::new(std::io::stdout()),
    }
}

#[cfg(not(unix))]
fn stdout_file() -> Box<dyn Write> {
    Box::new(std::io::stdout())
}

/// The command line, with a suggestion for a mistyped subcommand that clap's own
/// similarity misses, such as two letters swapped in a short name (`rnu` for `run`).
fn parse_cli() -> Cli {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    use clap::CommandFactory;
    let mut e = match Cli::try_parse() {
        Ok(cli) => return cli,
        Err(e) => e,
    };
    if e.kind() == ErrorKind::InvalidSubcommand && e.get(ContextKind::SuggestedSubcommand).is_none()
    {
        if let Some(ContextValue::String(typed)) = e.get(ContextKind::InvalidSubcommand).cloned() {
            let cmd = Cli::command();
            let names: Vec<&str> = cmd.get_subcommands().map(|c| c.get_name()).collect();
            if let Some(best) = vivpeak_cli::diag::did_you_mean(&typed, names) {
                e.insert(
                    ContextKind::SuggestedSubcommand,
                    ContextValue::String(best.to_string()),
                );
            }
        }
    }
    e.exit()
}

/// An error writing standard output, named as such ("standard output: cannot write: no
/// space left on device"); a closed pipe stays an I/O error, which `main` treats as the
/// reader having had enough.
fn stdout_error(e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        e.into()
    } else {
        anyhow::anyhow!(
            "standard output: cannot write: {}",
            vivpeak_cli::diag::io_cause(&e)
        )
    }
}

fn main() -> ExitCode {
    threads_from_env();
    let cli = parse_cli();
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                if io.kind() == std::io::ErrorKind::BrokenPipe {
                    return ExitCode::SUCCESS;
                }
            }
            let message = format!("{e:#}");
            eprintln!("error: {message}");
            // A defect of the tool, not of the input: its own status, so that scripts can
            // tell the two apart.
            if vivpeak_cli::diag::is_internal(&message) {
                ExitCode::from(3)
            } else {
                ExitCode::from(2)
            }
        }
    }
}

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run {
            case,
            json,
            wide,
            quiet,
        } => {
            use vivpeak_cli::output::text;
            let bar = spinner(quiet);
            bar.set_message("reading the case");
            let case = Case::load(&case)?;
            bar.set_message("fitting the models");
            let models = vivpeak_cli::run::models(&case)?;
            bar.set_message("computing");
            let report = vivpeak_cli::run::run_with(&case, &models)?;
            bar.set_message("writing");
            let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout_file());
            if json {
                vivpeak_cli::output::json::write(&mut out, &report)
                    .and_then(|()| out.write_all(b"\n"))
                    .map_err(stdout_error)?;
            } else {
                let width = (!wide).then_some(vivpeak_cli::table::WIDTH);
                out.write_all(text::render_body(&report, width).as_bytes())
                    .map_err(stdout_error)?;
            }
            out.flush().map_err(stdout_error)?;
            bar.finish_and_clear();
            // After the rows: the sweep's warnings are known once they are computed.
            let warnings = report.warnings.all();
            if !quiet {
                for w in &warnings {
                    eprint!("{}", warning(w));
                }
            }
            if !json {
                // The verdict last, after the warnings.
                let verdict = text::render_verdict(&report, Some((warnings.len(), !quiet)));
                out.write_all(verdict.as_bytes()).map_err(stdout_error)?;
                out.flush().map_err(stdout_error)?;
            }
            Ok(())
        }
        Command::Report { case, out, quiet } => {
            let case = Case::load(&case)?;
            let bar = progress(2 + 3, quiet);
            let written = vivpeak_cli::output::html::write(&case, &out, |step| {
                bar.set_message(step.to_string());
                bar.inc(1);
            })?;
            bar.finish_and_clear();
            if !quiet {
                for w in &written.warnings {
                    eprint!("{}", warning(w));
                }
                print!("{}", vivpeak_cli::output::text::report_closing(&written));
            }
            Ok(())
        }
        Command::Example { out, quiet } => {
            use vivpeak_cli::examples::{claim, index, unpack, EXAMPLES};
            claim(&out)?;
            let bar = progress(EXAMPLES.iter().filter(|e| e.runs).count() as u64, quiet);
            let mut done = Vec::new();
            // Unpack everything first: examples refer to each other's data.
            let mut cases = Vec::new();
            for ex in EXAMPLES {
                let case_path = unpack(ex, &out)?;
                if ex.runs {
                    cases.push((ex, case_path));
                }
            }
            for (ex, case_path) in cases {
                bar.set_message(ex.name);
                let case = Case::load(&case_path)?;
                let written = vivpeak_cli::output::html::write(&case, &out.join(ex.name), |_| {})?;
                bar.inc(1);
                done.push((ex, written));
            }
            bar.finish_and_clear();
            let index_path = out.join("index.html");
            vivpeak_cli::output::html::write_atomic(&index_path, index(&done).as_bytes())?;
            if !quiet {
                print!("{}", vivpeak_cli::examples::closing(&done, &index_path));
            }
            Ok(())
        }
        Command::Simulate {
            case,
            json,
            out,
            quiet,
        } => {
            let bar = spinner(quiet);
            bar.set_message("reading the case");
            let case = Case::load(&case)?;
            bar.set_message("integrating the record");
            let report = vivpeak_cli::simulate::run(&case, out.as_deref())?;
            bar.finish_and_clear();
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::new(stdout.lock());
            if json {
                serde_json::to_writer(&mut w, &report)
                    .map_err(std::io::Error::from)
                    .and_then(|()| w.write_all(b"\n"))
                    .map_err(stdout_error)?;
            } else {
                w.write_all(vivpeak_cli::simulate::render(&report).as_bytes())
                    .map_err(stdout_error)?;
            }
            w.flush().map_err(stdout_error)?;
            if !quiet {
                for m in &report.warnings {
                    eprint!("{}", warning(m));
                }
            }
            Ok(())
        }
    }
}
