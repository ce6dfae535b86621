//! `stewart`: plan singularity-free trajectories and evaluate inverse dynamics.
//!
//! ```text
//! stewart plan TASK.json --out DIR [--seed N] [--quiet] [--json] [--threads N]
//! stewart inverse-dynamics --robot ROBOT.json --trajectory IN.csv [--out OUT.csv]
//! ```
//! Exit codes: 0 success; 1 bad input or failure (nothing written); 2 a plan was written
//! but the dense post-check found it infeasible.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use planner::trajectory::{evaluate, read_trajectory, to_csv};

#[derive(Parser)]
#[command(
    name = "stewart",
    version,
    about = "Singularity-free, dynamics-aware trajectory planning for Stewart-Gough platforms"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a trajectory for a task file; writes DIR/trajectory.csv and DIR/summary.json.
    Plan {
        /// Task file (JSON; see README "Task files").
        task: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Override the task's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// No progress bar and no summary on the terminal.
        #[arg(long)]
        quiet: bool,
        /// Print summary.json to stdout instead of the human summary.
        #[arg(long)]
        json: bool,
        /// Worker threads for evaluating particles (default: all cores). The plan does
        /// not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Actuator forces, leg lengths, rates and accelerations along a given trajectory.
    InverseDynamics {
        /// Robot file (JSON).
        #[arg(long)]
        robot: PathBuf,
        /// Trajectory CSV with header t,px,py,pz,psi,theta,phi,vpx,...,aphi.
        #[arg(long)]
        trajectory: PathBuf,
        /// Output CSV (default: stdout).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan {
            task,
            out,
            seed,
            quiet,
            json,
            threads,
        } => run_plan(&task, &out, seed, quiet, json, threads),
        Command::InverseDynamics {
            robot,
            trajectory,
            out,
        } => run_inverse_dynamics(&robot, &trajectory, out.as_deref()),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes, `outer: inner: …`, leaving out a cause whose message the
/// text already holds (several library errors print their source themselves).
fn error_chain(e: &anyhow::Error) -> String {
    let mut out = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
    }
    out
}

fn run_inverse_dynamics(robot: &Path, trajectory: &Path, out: Option<&Path>) -> Result<ExitCode> {
    let robot = dynamics::Robot::from_file(robot)?;
    let file = std::fs::File::open(trajectory)
        .with_context(|| format!("cannot open {}", trajectory.display()))?;
    let rows = read_trajectory(file).with_context(|| format!("in {}", trajectory.display()))?;
    let evaluated =
        evaluate(&robot, &rows).with_context(|| format!("in {}", trajectory.display()))?;
    let text = to_csv(&evaluated);
    match out {
        Some(path) => planner::write_atomic(path, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

fn run_plan(
    task: &Path,
    out: &Path,
    seed: Option<u64>,
    quiet: bool,
    json: bool,
    threads: Option<usize>,
) -> Result<ExitCode> {
    if let Some(n) = threads {
        anyhow::ensure!(n >= 1, "--threads must be at least 1");
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting up threads")?;
    }
    let mut problem = planner::load(task).with_context(|| format!("in task {}", task.display()))?;
    if let Some(s) = seed {
        let mut t = problem.task().clone();
        t.seed = s;
        problem = planner::Problem::new(t, problem.robot().clone())?;
    }
    if out.exists() && !out.is_dir() {
        anyhow::bail!("--out {} exists and is not a directory", out.display());
    }
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(problem.task().optimizer.max_iterations as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} it  {msg}")
                .expect("valid template"),
        );
        b
    };
    let plan = planner::plan(&problem, |p| {
        bar.set_position(p.iteration as u64);
        bar.set_message(format!(
            "best {:.6e}  {}  {} evals",
            p.best,
            if p.feasible { "feasible" } else { "infeasible" },
            p.evaluations
        ));
    })?;
    bar.finish_and_clear();
    let summary = plan.summary(&problem);
    let summary_json = serde_json::to_string_pretty(&summary)? + "\n";
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    planner::write_atomic(&out.join("trajectory.csv"), to_csv(&plan.rows).as_bytes())?;
    planner::write_atomic(&out.join("summary.json"), summary_json.as_bytes())?;
    if json {
        print!("{summary_json}");
    } else if !quiet {
        print_summary(&summary, out);
    }
    if !summary.feasible {
        eprintln!("WARNING: the planned trajectory is NOT feasible:");
        for v in &summary.violations {
            eprintln!("  - {v}");
        }
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(s: &planner::Summary, out: &Path) {
    let c = &s.check;
    println!(
        "plan: {} cost = {:.6e} (penalty {:.3e}), t_f = {:.3} s, seed {}",
        s.cost.kind, s.cost.value, s.cost.penalty, s.t_f, s.seed
    );
    println!(
        "  force integral {:.1} N s, actuator energy {:.1} J, literal energy {:.3} J",
        s.cost.force_integral_ns, s.cost.actuator_energy_j, s.cost.literal_energy_j
    );
    println!(
        "  max |f| = {:.1} N (leg {}, t = {:.2} s); margin to f_max {:.1} N",
        c.max_force.value, c.max_force.leg, c.max_force.t, c.margins.f_max
    );
    println!(
        "  leg lengths {:.4}..{:.4} m; max |ldot| {:.4} m/s; max |lddot| {:.4} m/s^2",
        c.min_length.value, c.max_length.value, c.max_ldot.value, c.max_lddot.value
    );
    println!(
        "  min |det J| = {:.3e} at t = {:.2} s (start {:.3e}); sign changes {}",
        c.min_abs_det.value, c.min_abs_det.t, c.det_start, c.det_sign_changes
    );
    println!(
        "  {} evaluations, {} iterations ({:?}), {:.2} s",
        s.optimizer.evaluations,
        s.optimizer.iterations,
        s.optimizer.stop_reason,
        s.optimizer.wall_time_s
    );
    println!(
        "  {}: wrote {}/trajectory.csv and summary.json",
        if s.feasible { "FEASIBLE" } else { "INFEASIBLE" },
        out.display()
    );
}
