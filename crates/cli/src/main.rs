//! `stewart`: plan singularity-free trajectories and evaluate inverse dynamics.
//!
//! ```text
//! stewart plan TASK.json --out DIR [--seed N] [--quiet] [--json] [--threads N]
//! stewart inverse-dynamics --robot ROBOT.json --trajectory IN.csv [--out OUT.csv]
//! stewart view PLAN_DIR --out plan.html (--task TASK.json | --robot ROBOT.json)
//! stewart export-mjcf ROBOT.json --out robot.xml [--task TASK.json] [--pose px,py,pz,psi,theta,phi]
//! stewart fk ROBOT.json --lengths l1,l2,l3,l4,l5,l6 --near px,py,pz,psi,theta,phi [--json]
//! stewart export PLAN_DIR --task TASK.json --format ros-json|ros-yaml|csv --rate HZ --out FILE [--units si|mm-deg]
//! ```
//! Exit codes (`output::EXIT_CODES`, also in `--help` and the README): 0 success; 1
//! error (bad input, I/O; nothing written); 2 usage error (clap's); 3 a plan was written
//! but the dense post-check found it infeasible; 130 `plan` stopped by Ctrl-C or SIGTERM
//! (nothing written).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "stewart",
    version,
    about = "Singularity-free, dynamics-aware trajectory planning for Stewart-Gough platforms",
    after_help = output::EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a trajectory for a task file; writes DIR/trajectory.csv and DIR/summary.json.
    Plan {
        /// Task file (JSON; see README.md, section "Task (data/tasks/*.json)").
        task: PathBuf,
        /// Output directory (created if missing). It must be new or hold only a previous
        /// plan (trajectory.csv, summary.json): the pair is replaced together.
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
        /// Trajectory CSV with the columns t,px,py,pz,psi,theta,phi,vpx,...,aphi (in any
        /// order; other columns, e.g. of `stewart plan`'s trajectory.csv, are ignored).
        #[arg(long)]
        trajectory: PathBuf,
        /// Output CSV (default: stdout).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write one self-contained HTML page (no server, no network) that animates a plan in
    /// 3D with play/pause, a time slider, speed, legs coloured by |f|/f_max and plots.
    View {
        /// Plan directory written by `stewart plan` (reads trajectory.csv, and summary.json
        /// for the force limit when --task is not given).
        plan_dir: PathBuf,
        /// Output HTML file.
        #[arg(long)]
        out: PathBuf,
        /// The task the plan was made for: gives the robot and the limits.
        #[arg(long, required_unless_present = "robot")]
        task: Option<PathBuf>,
        /// The robot the plan was made with (overrides the task's robot).
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Embed at most this many frames (evenly spaced) of the trajectory.
        #[arg(long, default_value_t = viz::DEFAULT_MAX_FRAMES)]
        max_frames: usize,
    },
    /// Write the robot as a MuJoCo model (MJCF XML): free platform, two-segment legs,
    /// universal joints, prismatic joints with force actuators, loops closed by connect
    /// constraints.
    ExportMjcf {
        /// Robot file (JSON).
        robot: PathBuf,
        /// Output XML file.
        #[arg(long)]
        out: PathBuf,
        /// Task file: the stroke range (l_min, l_max), the actuators' force range (f_max) and
        /// the reference pose (its start pose).
        #[arg(long)]
        task: Option<PathBuf>,
        /// Reference pose px,py,pz,psi,theta,phi the model is written in (default: the
        /// task's start, else a level platform above the base).
        #[arg(
            long,
            value_delimiter = ',',
            allow_negative_numbers = true,
            value_name = "PX,PY,PZ,PSI,THETA,PHI"
        )]
        pose: Option<Vec<f64>>,
        /// Integration time step, s.
        #[arg(long, default_value_t = 0.001)]
        timestep: f64,
    },
    /// Forward kinematics: the platform pose of six leg lengths, the solution on the
    /// branch (sign of det(Jacob)) of the seed pose --near. Prints the pose, the
    /// leg-length residual and the Newton iterations.
    Fk {
        /// Robot file (JSON).
        robot: PathBuf,
        /// Leg lengths l1,...,l6 in m: base joint centre to platform joint centre (the
        /// l1..l6 of trajectory.csv), not the strokes.
        #[arg(
            long,
            required = true,
            value_delimiter = ',',
            allow_negative_numbers = true,
            value_name = "L1,L2,L3,L4,L5,L6"
        )]
        lengths: Vec<f64>,
        /// Seed pose px,py,pz,psi,theta,phi (m, rad; ZYX Euler angles). Required: the
        /// robot file has no home pose, and one set of lengths has up to 40 poses. The
        /// answer is the solution reached from it, with its det(Jacob) sign.
        #[arg(
            long,
            required = true,
            value_delimiter = ',',
            allow_negative_numbers = true,
            value_name = "PX,PY,PZ,PSI,THETA,PHI"
        )]
        near: Vec<f64>,
        /// Print one JSON object (pose, residual, iterations, det_jacobian, pivot_ratio).
        #[arg(long)]
        json: bool,
    },
    /// Time a plan's path time-optimally; writes DIR/trajectory.csv and DIR/summary.json.
    Retime {
        /// Directory of a plan (reads its summary.json).
        plan_dir: PathBuf,
        /// The plan's task file (limits, robot).
        #[arg(long)]
        task: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Output sampling rate, Hz (default: the plan's row spacing).
        #[arg(long, allow_negative_numbers = true)]
        rate: Option<f64>,
        /// Grid intervals in the path parameter.
        #[arg(long, default_value_t = 1000)]
        grid: usize,
        /// Smooth option: average sdot^2 over this window in s (0 < W <= 0.5), then slow
        /// down just enough to keep the limits (default: the bang-bang optimum).
        #[arg(long, allow_negative_numbers = true)]
        smooth: Option<f64>,
        /// Jerk-limited timing: the leg jerk limit, m/s^3 (continuous sddot; not with
        /// --smooth).
        #[arg(long, allow_negative_numbers = true)]
        jerk: Option<f64>,
    },
    /// Write a plan resampled at a controller's rate, its own timing sampled (no
    /// re-timing): a ROS-style joint trajectory of the legs and of the task coordinates
    /// (JSON or YAML), or a CSV (docs/guide.md, "Exporting a plan for a controller").
    Export {
        /// Plan directory of `stewart plan` or `stewart retime` (checked as `view` does).
        plan_dir: PathBuf,
        /// The plan's task file (the robot, for the legs).
        #[arg(long)]
        task: PathBuf,
        /// Output format.
        #[arg(long, value_enum)]
        format: export::Format,
        /// Samples per second, Hz; the last sample is at t_f exactly.
        #[arg(long, allow_negative_numbers = true)]
        rate: f64,
        /// Output file (written whole or not at all).
        #[arg(long)]
        out: PathBuf,
        /// Units of the CSV: si (m, rad) or mm-deg (mm, deg); ROS formats are SI.
        #[arg(long, value_enum, default_value = "si")]
        units: export::Units,
    },
}

mod export;
mod export_mjcf;
mod fk;
mod inverse_dynamics;
mod outdir;
mod output;
mod plan;
mod resample;
mod retime;
mod view;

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
        } => plan::run(&task, &out, seed, quiet, json, threads),
        Command::InverseDynamics {
            robot,
            trajectory,
            out,
        } => inverse_dynamics::run(&robot, &trajectory, out.as_deref()),
        Command::View {
            plan_dir,
            out,
            task,
            robot,
            max_frames,
        } => view::run(
            &plan_dir,
            &out,
            task.as_deref(),
            robot.as_deref(),
            max_frames,
        ),
        Command::ExportMjcf {
            robot,
            out,
            task,
            pose,
            timestep,
        } => export_mjcf::run(&robot, &out, task.as_deref(), pose.as_deref(), timestep),
        Command::Fk {
            robot,
            lengths,
            near,
            json,
        } => fk::run(&robot, &lengths, &near, json),
        Command::Retime {
            plan_dir,
            task,
            out,
            rate,
            grid,
            smooth,
            jerk,
        } => retime::run(&plan_dir, &task, &out, rate, grid, smooth, jerk),
        Command::Export {
            plan_dir,
            task,
            format,
            rate,
            out,
            units,
        } => export::run(&plan_dir, &task, format, rate, &out, units),
    };
    match result {
        Ok(code) => code,
        // The reader went away (`stewart ... | head`): end quietly, as Unix tools do.
        Err(e) if output::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            output::warn(&format!("error: {}", error_chain(&e)));
            ExitCode::from(output::EXIT_ERROR)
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
