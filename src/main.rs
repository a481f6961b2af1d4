//! The `prefilter` command line.
//!
//! ```text
//! prefilter render INPUT.svg -o OUTPUT.png|OUTPUT.npy [--method METHOD] [--width W] [--zoom Z]
//!                  [--linear] [--tolerance PX] [--png16] [--max-input BYTES]
//! prefilter report [INPUT...] [--methods LIST] [--runs N] [--width W] [--max-input BYTES] -o DIR
//! ```
//! Exit status: 0 on success, 1 with one `error: …` line for bad input (or SIGINT/SIGTERM,
//! after removing the unfinished output), 2 for usage errors.

use clap::{Parser, Subcommand};
use prefilter::input::{parse_byte_size, InputFile};
use prefilter::output::{Format, PendingOutput};
use prefilter::{ColorSpace, Method, RenderOptions, DEFAULT_TOLERANCE};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// `--max-input`'s default, as `--help` shows it (`prefilter::input::DEFAULT_MAX_INPUT`).
const DEFAULT_MAX_INPUT: &str = "256MiB";

#[derive(Parser)]
#[command(
    name = "prefilter",
    version,
    about = "Analytic prefiltering 2D rasterizer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render an SVG file to PNG or .npy (float32 premultiplied RGBA, height × width × 4).
    ///
    /// The output is written to a temporary `.NAME.prefilter-XXXXXXXX.tmp` beside it and
    /// renamed into place: on an error, SIGINT or SIGTERM no output is left and an existing
    /// file keeps its contents (a process killed with SIGKILL leaves its temporary behind).
    Render {
        /// The SVG file to read (a regular file; directories, devices, FIFOs and sockets are
        /// refused).
        input: PathBuf,
        /// Output file: .png or .npy (never the input file itself).
        #[arg(short, long)]
        output: PathBuf,
        /// The rendering method (see the list below).
        #[arg(short, long, default_value = "exact", long_help = prefilter::methods::help())]
        method: String,
        /// Output width in pixels; the height follows the aspect ratio.
        #[arg(long)]
        width: Option<u32>,
        /// Scale factor on the SVG's own size.
        #[arg(long, conflicts_with = "width")]
        zoom: Option<f64>,
        /// Composite in linear light instead of sRGB-encoded values.
        #[arg(long)]
        linear: bool,
        /// Curve flattening tolerance in pixels.
        #[arg(long, default_value_t = DEFAULT_TOLERANCE)]
        tolerance: f64,
        /// Write 16-bit PNG instead of 8-bit.
        #[arg(long)]
        png16: bool,
        /// Memory budget for what the input makes us allocate, when read and when rendered
        /// (2GiB, 512MiB, 1e9 or bytes); over it, the input is refused with an error.
        #[arg(long, value_name = "BYTES", default_value = "2GiB", value_parser = parse_byte_size)]
        max_memory: u64,
        /// Largest input file read, in bytes: 1000000, 1e6, 64KiB, 256MiB, 2GiB, 5MB.
        #[arg(long, value_name = "BYTES", default_value = DEFAULT_MAX_INPUT, value_parser = parse_byte_size)]
        max_input: u64,
        /// Directory `<image>` files are read from: relative hrefs only, resolved inside it
        /// (symlinks too), regular files up to --max-input. Without it no file is read.
        #[arg(long, value_name = "DIR")]
        resources: Option<PathBuf>,
    },
    /// Render every input with every method, time it, measure it against the ground truth
    /// and write DIR/report.csv, DIR/report.md and DIR/report.svg.
    ///
    /// An input that cannot be read or rendered becomes an error row (the `error` column)
    /// and the others are measured; the report is written, then the run exits with status 1.
    Report {
        /// SVG files (default: svg-fixtures/*.svg).
        inputs: Vec<PathBuf>,
        /// Comma-separated methods.
        #[arg(long, default_value = prefilter::report::DEFAULT_METHODS)]
        methods: String,
        /// Timed runs per render (1 to 1000), after one warm-up; the median is reported.
        #[arg(long, default_value_t = 5,
              value_parser = clap::value_parser!(u32).range(1..=i64::from(prefilter::report::MAX_RUNS)))]
        runs: u32,
        /// Output width in pixels; the height follows the aspect ratio.
        #[arg(long)]
        width: Option<u32>,
        /// Largest input file read, in bytes: 1000000, 1e6, 64KiB, 256MiB, 2GiB, 5MB.
        #[arg(long, value_name = "BYTES", default_value = DEFAULT_MAX_INPUT, value_parser = parse_byte_size)]
        max_input: u64,
        /// Memory budget of reading each input and of each render (2GiB, 512MiB, 1e9 or
        /// bytes); an input over it becomes an error row.
        #[arg(long, value_name = "BYTES", default_value = "2GiB", value_parser = parse_byte_size)]
        max_memory: u64,
        /// Output directory (created if missing).
        #[arg(short, long)]
        output: PathBuf,
    },
}

/// Set once the one `error:` line has been printed: a signal arriving while the main thread
/// reports its own error must not add a second one.
static ERROR_REPORTED: AtomicBool = AtomicBool::new(false);

/// Print `error: MESSAGE` on one line, unless an error was already printed.
fn report_error(message: &str) {
    if !ERROR_REPORTED.swap(true, Ordering::SeqCst) {
        eprintln!("error: {}", message.replace(['\n', '\r'], " "));
    }
}

/// On SIGINT or SIGTERM: remove the unfinished outputs, print one error line, exit with 1.
/// signal-hook runs this on a thread of its own (the signal handler itself only wakes it),
/// so it may take locks and touch files, which a signal handler must not.
#[cfg(unix)]
fn remove_outputs_on_interrupt() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    // Without the handler the default action still ends the process: only the cleanup
    // would be missing, so a failure to install it is not worth refusing to run.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                prefilter::output::abandon_pending_outputs();
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                report_error(&format!("interrupted by {name}; unfinished output removed"));
                std::process::exit(1);
            }
        });
}

#[cfg(not(unix))]
fn remove_outputs_on_interrupt() {}

fn main() -> ExitCode {
    // A bug must still end as one error line and exit status 1, never a backtrace dump. The
    // hook only keeps the message: a panic caught and turned into an error on the way (in a
    // third-party renderer) must not print anything.
    static PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
    std::panic::set_hook(Box::new(|info| {
        let message = info.to_string().replace('\n', ": ");
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(message);
    }));
    let cli = Cli::parse();
    remove_outputs_on_interrupt();
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            report_error(&e.to_string());
            ExitCode::from(1)
        }
        Err(_) => {
            let message = PANIC.lock().unwrap_or_else(|e| e.into_inner()).take();
            report_error(&format!(
                "internal error (please report): {}",
                message.unwrap_or_default()
            ));
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> prefilter::Result<()> {
    match cli.command {
        Command::Render {
            input,
            output,
            method,
            width,
            zoom,
            linear,
            tolerance,
            png16,
            max_memory,
            max_input,
            resources,
        } => {
            let method: Method = method.parse()?;
            if let Some(dir) = &resources {
                if !dir.is_dir() {
                    return Err(prefilter::Error::Io(format!(
                        "--resources {}: not a directory",
                        dir.display()
                    )));
                }
            }
            // Refuse a bad output before doing any work: a wrong extension, the input itself,
            // an unwritable folder (the temporary is created now and renamed at the end).
            let format = Format::from_path(&output, png16)?;
            let input = InputFile::open(&input, max_input)?;
            prefilter::output::refuse_input_as_output(&input, &output)?;
            let pending = PendingOutput::create(&output)?;
            let options = RenderOptions {
                width,
                zoom,
                tolerance,
                color_space: if linear {
                    ColorSpace::Linear
                } else {
                    ColorSpace::Srgb
                },
                max_memory,
            };
            let text = input.read_text()?;
            let budget = prefilter::Budget::new(max_memory);
            let read = prefilter::svg::Options {
                resources,
                max_input,
            };
            let doc = prefilter::svg::parse_with_options(&text, &budget, &read)?;
            // One budget for the whole run: the render gets what reading left.
            let options = RenderOptions {
                max_memory: budget.remaining(),
                ..options
            };
            if !doc.unsupported.is_empty() {
                eprintln!(
                    "warning: not supported yet (skipped unless noted): {}",
                    doc.unsupported.join(", ")
                );
            }
            let image = prefilter::render_document(&text, &doc.scene, &method, &options)?;
            pending.commit(&prefilter::output::encode(&image, format)?)
        }
        Command::Report {
            inputs,
            methods,
            runs,
            width,
            max_input,
            max_memory,
            output,
        } => {
            let config = prefilter::report::Config {
                inputs,
                methods,
                runs,
                width,
                max_input,
                max_memory,
                out_dir: output,
            };
            let rows = prefilter::report::run(&config)?;
            match prefilter::report::failures(&rows, &config.out_dir) {
                Some(summary) => Err(prefilter::Error::Io(summary)),
                None => Ok(()),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn help_states_the_library_default_input_limit() {
        assert_eq!(
            prefilter::input::parse_byte_size(super::DEFAULT_MAX_INPUT),
            Ok(prefilter::input::DEFAULT_MAX_INPUT)
        );
    }

    #[test]
    fn command_line_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
