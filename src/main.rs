//! The `closedlight` command line.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::io::{self, BufReader};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "closedlight",
    version,
    about = "Closed-form light integrals for rectangle lights, their exact variants and baselines",
    long_about = "closedlight evaluates the closed-form light integrals of Alnasser and Foroosh \
(\"A Closed-Form Model for Image-Based Distant Lighting\") for rectangle lights, the exact \
variants (Lambert's polygon formula, Arvo's recurrence), and Monte Carlo baselines, and reports \
how much error each method buys for how much time."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate shading methods on JSON lines (stdin or --input), one result line per input line.
    #[command(long_about = EVAL_HELP)]
    Eval {
        /// Read input lines from this file instead of stdin.
        #[arg(long)]
        input: Option<PathBuf>,
    },
    /// Print error and run-time tables of every method (a few seconds).
    Report {
        /// Which tables: `area-error` (error vs exact at several d^2/A and CPU time per
        /// evaluation), `stiff` (f32 error on the stiff cases), `trinomial-f32`, or `all`.
        #[arg(default_value = "all")]
        table: String,
        /// Random configurations per d^2/A bucket.
        #[arg(long, default_value_t = 400)]
        count: usize,
    },
}

const EVAL_HELP: &str = "Evaluate shading methods on JSON lines.

Each input line is an object:
  {\"method\": \"lambert-exact\",
   \"light\": {\"corner\": [x,y,z], \"edge1\": [..], \"edge2\": [..], \"radiance\": [r,g,b]},
   \"p\": [..], \"n\": [..], \"r\": [..], \"shininess\": 20, \"seed\": 1}

light: a rectangle (corner, edge1, edge2, radiance), a point (position, normal, intensity) or a
line (start, edge, normal, intensity); optional \"two_sided\": true. It emits toward
edge1 x edge2. r (unit mirror direction) and shininess: for phong-* methods, and for mc-* methods
to estimate S instead of E. seed: Monte Carlo only.

Output per line: {\"rgb\": [..]} (lambert-*: irradiance E = integral L max(0, n.w) dw;
phong-*: lobe integral S = integral L max(0, R.w)^s dw over n.w >= 0; no material factors),
with \"stderr\" for Monte Carlo, or {\"error\": \"...\"} for a line that cannot be evaluated.
The exit code is non-zero only if the input cannot be read.

Methods: lambert-exact, lambert-paper-centre, lambert-paper-mean, phong-exact (integer s),
phong-paper-trinomial-centre|mean (integer s <= 1000), phong-paper-stable-centre|mean (real s),
mc-area:N, mc-solid-angle:N.";

fn main() {
    if let Err(e) = run() {
        eprintln!("closedlight: {e:#}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eval { input } => {
            let stdout = io::stdout().lock();
            match input {
                Some(path) => {
                    let f = std::fs::File::open(&path)
                        .with_context(|| format!("cannot open {}", path.display()))?;
                    closedlight::eval::eval_stream(BufReader::new(f), stdout)
                        .with_context(|| format!("reading {}", path.display()))?;
                }
                None => closedlight::eval::eval_stream(io::stdin().lock(), stdout)
                    .context("reading stdin")?,
            }
        }
        Command::Report { table, count } => {
            closedlight::report::run(&table, count, &mut io::stdout().lock())?;
        }
    }
    Ok(())
}
