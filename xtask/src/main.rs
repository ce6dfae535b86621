//! `cargo xtask <task>`: reproduction tasks for the chapter.
//!
//! One binary, one module per task; `main` only parses the command line and dispatches.
//! Paths are resolved from the workspace root (the parent of this crate's manifest
//! directory), so the tasks work from any current directory.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod between;
mod figures;
mod json;
mod layers;
mod paths;
mod pso_compare;
mod quality;
mod schema;
mod signs;

/// Reproduction tasks for the Stewart–Gough planner chapter.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Debug, Subcommand)]
enum Task {
    /// Reconstruct the example robot's lost minus signs and write
    /// `data/robots/chapter-no-spin.json`.
    Signs {
        /// Recompute and verify that the file in the repository matches; write nothing
        /// and exit non-zero on a mismatch (for CI).
        #[arg(long)]
        check: bool,
    },
    /// Plan the chapter's examples with the shipped task files and write Figs. 3–9 and
    /// the convergence plot (SVG, each with its CSV) and `summary.csv`.
    Figures {
        /// Output directory [default: `out/figures` under the workspace root].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Small optimiser budget (12 particles x 20 iterations) for CI; still checks
        /// that every file is written.
        #[arg(long)]
        quick: bool,
        /// Also rerun every plan with seeds 1..=N and write the spread to `seeds.csv`.
        #[arg(long, value_name = "N", default_value_t = 0)]
        seeds: u64,
    },
    /// Plot l̈ and the leg forces over t of a bang-bang re-timing beside a jerk-limited
    /// one (two `stewart retime` output directories) into one SVG.
    JerkFigure {
        /// The bang-bang re-timing's directory.
        #[arg(long, value_name = "DIR")]
        bang: PathBuf,
        /// The jerk-limited re-timing's directory (`stewart retime ... --jerk J`).
        #[arg(long, value_name = "DIR")]
        jerk: PathBuf,
        /// Output SVG.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
    },
    /// Evaluate the pseudo-cost and the node violations along the straight segment in
    /// decision space between two plans of one task (`stewart plan` output directories):
    /// is there a barrier between two optima?
    Between {
        /// The task file both plans were made for.
        #[arg(long, value_name = "FILE")]
        task: PathBuf,
        /// The first plan's directory (`alpha = 0`).
        #[arg(long, value_name = "DIR")]
        a: PathBuf,
        /// The second plan's directory (`alpha = 1`).
        #[arg(long, value_name = "DIR")]
        b: PathBuf,
        /// Steps along the segment.
        #[arg(long, default_value_t = 20)]
        steps: usize,
    },
    /// Check that every workspace crate's modules form layers: no import cycle of files
    /// or of sibling modules, the declared `[package.metadata.layers]` order, no path
    /// naming the crate root, no `crate::`/`super::`/`self::` path outside the `use`
    /// header (test code excluded). Exits non-zero on any finding.
    Layers {
        /// Check only this crate (package or target name; repeatable) [default: all].
        #[arg(long = "crate", value_name = "NAME")]
        crates: Vec<String>,
        /// Also print each crate's top-level module graph with the names each arrow takes.
        #[arg(long)]
        graph: bool,
    },
    /// Write the JSON Schemas of the task file and the robot file
    /// (`data/schema/task.schema.json`, `data/schema/robot.schema.json`) from the types.
    Schema {
        /// Write nothing; exit non-zero when a committed schema differs from the generated
        /// one (for CI).
        #[arg(long)]
        check: bool,
    },
    /// Run the PSO comparison example of `stewart-pso` (a child `cargo run --release`).
    PsoCompare {
        /// Pass `--quick` to the example.
        #[arg(long)]
        quick: bool,
    },
    /// Plan the shipped tasks for seeds 1..=N at the default budget and at `--factor`
    /// times it; print feasible count, median / best / worst cost, gaps and wall time.
    Quality {
        /// Task names (file stems in `data/tasks`), comma-separated [default: all].
        #[arg(long, value_delimiter = ',')]
        tasks: Option<Vec<String>>,
        /// Seeds 1..=N.
        #[arg(long, value_name = "N", default_value_t = 10)]
        seeds: u64,
        /// The larger budget: 2 × particles, FACTOR/2 × iterations, FACTOR × refine
        /// evaluations; 1 = the default budget only.
        #[arg(long, default_value_t = 10)]
        factor: u32,
        /// Plan with each of these control-point counts instead of the task's.
        #[arg(long, value_delimiter = ',')]
        control_points: Option<Vec<usize>>,
        /// Plan with each of these Simpson intervals per segment instead of the task's.
        #[arg(long, value_delimiter = ',')]
        simpson: Option<Vec<usize>>,
        /// Write one CSV row per plan here.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// CI-size smoke run: 2 tasks, 2 seeds, 10 particles × 10 iterations.
        #[arg(long)]
        quick: bool,
        /// Gaps against this reference file's best per task (`data/quality/reference.csv`)
        /// instead of the best of this run.
        #[arg(long, value_name = "FILE")]
        reference: Option<PathBuf>,
        /// Lower this reference file's rows with the feasible runs that beat them (the
        /// file is created if missing).
        #[arg(long, value_name = "FILE")]
        update_reference: Option<PathBuf>,
        /// Tabulate the runs of an `--out` CSV instead of planning (e.g. against a
        /// reference that changed since).
        #[arg(long, value_name = "FILE")]
        from_csv: Option<PathBuf>,
        /// Plan N generated tasks per shipped robot (no search keys; every cost kind,
        /// both orientations, fixed and free time, both timings) instead of the shipped
        /// tasks.
        #[arg(long, value_name = "N")]
        random: Option<usize>,
        /// The seed of `--random`'s generator (tune on one, report on another).
        #[arg(long, value_name = "G", default_value_t = 1)]
        generator_seed: u64,
        /// Write `--random`'s tasks into this directory as task files.
        #[arg(long, value_name = "DIR", requires = "random")]
        write_tasks: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Signs { check } => signs::run(check),
        Task::Schema { check } => schema::run(check),
        Task::PsoCompare { quick } => pso_compare::run(quick),
        Task::Layers { crates, graph } => layers::run(&layers::Options { crates, graph }),
        Task::Between { task, a, b, steps } => {
            between::run(&task, &a, &b, steps).map(|()| ExitCode::SUCCESS)
        }
        Task::Quality {
            tasks,
            seeds,
            factor,
            control_points,
            simpson,
            out,
            quick,
            reference,
            update_reference,
            from_csv,
            random,
            generator_seed,
            write_tasks,
        } => quality::run(&quality::Options {
            tasks,
            seeds,
            factor,
            control_points,
            simpson,
            out,
            quick,
            reference,
            update_reference,
            from_csv,
            random,
            generator_seed,
            write_tasks,
        }),
        Task::JerkFigure { bang, jerk, out } => {
            figures::jerk::run(&bang, &jerk, &out).map(|()| ExitCode::SUCCESS)
        }
        Task::Figures { out, quick, seeds } => {
            figures::run(&figures::Options { out, quick, seeds })
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
