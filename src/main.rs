//! The `prefilter` command line.
//!
//! ```text
//! prefilter render INPUT.svg -o OUTPUT.png|OUTPUT.npy [--method METHOD] [--width W] [--zoom Z]
//!                  [--linear] [--tolerance PX] [--png16]
//! prefilter report [INPUT...] [--methods LIST] [--runs N] [--width W] -o DIR
//! ```
//! Exit status: 0 on success, 1 with one `error: …` line for bad input, 2 for usage errors.

use clap::{Parser, Subcommand};
use prefilter::{ColorSpace, Method, RenderOptions, DEFAULT_TOLERANCE};
use std::path::PathBuf;
use std::process::ExitCode;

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
    Render {
        /// The SVG file to read.
        input: PathBuf,
        /// Output file: .png or .npy.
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
        /// Memory budget for what the input makes us allocate (2GiB, 512MiB, 1e9 or bytes);
        /// over it, the input is refused with an error.
        #[arg(long, value_name = "BYTES", default_value = "2GiB", value_parser = prefilter::budget::parse_bytes)]
        max_memory: u64,
    },
    /// Render every input with every method, time it, measure it against the ground truth
    /// and write DIR/report.csv, DIR/report.md and DIR/report.svg.
    Report {
        /// SVG files (default: svg-fixtures/*.svg).
        inputs: Vec<PathBuf>,
        /// Comma-separated methods.
        #[arg(long, default_value = prefilter::report::DEFAULT_METHODS)]
        methods: String,
        /// Timed runs per render, after one warm-up; the median is reported.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
        runs: u32,
        /// Output width in pixels; the height follows the aspect ratio.
        #[arg(long)]
        width: Option<u32>,
        /// Output directory (created if missing).
        #[arg(short, long)]
        output: PathBuf,
    },
}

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
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
        Err(_) => {
            let message = PANIC.lock().unwrap_or_else(|e| e.into_inner()).take();
            eprintln!(
                "error: internal error (please report): {}",
                message.unwrap_or_default()
            );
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
        } => {
            let method: Method = method.parse()?;
            // Refuse a bad output name before doing any work.
            prefilter::output::Format::from_path(&output, png16)?;
            let options = RenderOptions {
                width,
                zoom,
                tolerance,
                color_space: if linear {
                    ColorSpace::Linear
                } else {
                    ColorSpace::Srgb
                },
            };
            let text = prefilter::svg::read_text(&input)?;
            let doc = prefilter::svg::parse_with(&text, &prefilter::Budget::new(max_memory))?;
            if !doc.unsupported.is_empty() {
                eprintln!(
                    "warning: not supported yet, skipped: {}",
                    doc.unsupported.join(", ")
                );
            }
            let image = prefilter::render_document(&text, &doc.scene, &method, &options)?;
            prefilter::output::write(&image, &output, png16)
        }
        Command::Report {
            inputs,
            methods,
            runs,
            width,
            output,
        } => {
            let config = prefilter::report::Config {
                inputs,
                methods,
                runs,
                width,
                out_dir: output,
            };
            prefilter::report::run(&config)?;
            Ok(())
        }
    }
}
