//! `stewart view`: one self-contained HTML page that animates a plan.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use dynamics::nalgebra::Vector3;
use planner::LengthMeasure;
use serde_json::Value;

use crate::outdir::read_plan;

/// Relative tolerance for "the plan was made with this robot": the CSV holds lengths
/// printed to about 15 digits, so a correct robot matches to ~1e-12; a wrong one is off
/// by far more than this.
const SAME_ROBOT_RTOL: f64 = 1e-6;

/// Run the command.
pub(crate) fn run(
    plan_dir: &Path,
    out: &Path,
    task: Option<&Path>,
    robot: Option<&Path>,
    max_frames: usize,
) -> Result<ExitCode> {
    anyhow::ensure!(max_frames >= 2, "--max-frames must be at least 2");
    // trajectory.csv checked against summary.json's record of it before anything else.
    let plan = read_plan(plan_dir)?;
    let csv_path = plan_dir.join(planner::TRAJECTORY_FILE);
    let frames = viz::PlanFrames::from_csv(plan.csv.as_slice())
        .with_context(|| format!("in {}", csv_path.display()))?;
    let task = task
        .map(|p| planner::Task::from_file(p).with_context(|| format!("in task {}", p.display())))
        .transpose()?;
    let robot_path: PathBuf = match (robot, &task) {
        (Some(r), _) => r.to_path_buf(),
        (None, Some(t)) => t.robot.clone(),
        (None, None) => bail!("give --task TASK.json (robot and limits) or --robot ROBOT.json"),
    };
    let robot = dynamics::Robot::from_file(&robot_path)
        .with_context(|| format!("in robot {}", robot_path.display()))?;
    check_same_robot(&robot, &frames, &robot_path)?;
    let (f_max, length_limits) = match &task {
        Some(t) => (
            t.limits.f_max,
            (t.limits.length_applies_to == LengthMeasure::Leg)
                .then_some([t.limits.l_min, t.limits.l_max]),
        ),
        None => (
            f_max_from_summary(&plan.summary, &plan_dir.join(planner::SUMMARY_FILE))?,
            None,
        ),
    };
    let page = viz::html(
        &robot,
        &frames,
        &viz::ViewOptions {
            title: plan_dir.display().to_string(),
            f_max,
            length_limits,
            max_frames,
        },
    );
    planner::write_atomic(out, page.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// The first row's leg lengths must be the robot's at the first row's pose.
fn check_same_robot(robot: &dynamics::Robot, frames: &viz::PlanFrames, path: &Path) -> Result<()> {
    let x = frames.pose[0];
    let r = geometry::rotation_zyx(x[3], x[4], x[5]);
    let p = Vector3::new(x[0], x[1], x[2]);
    for i in 0..6 {
        let l = (p + r * robot.platform_points()[i] - robot.base_points()[i]).norm();
        let planned = frames.lengths[0][i];
        if (l - planned).abs() > SAME_ROBOT_RTOL * planned.abs().max(1.0) {
            bail!(
                "robot {} does not match the plan: leg {} is {l} m long at the first pose, the plan says {planned} m \
                 (give the robot or task the plan was made with)",
                path.display(),
                i + 1
            );
        }
    }
    Ok(())
}

/// Without a task: `f_max = check.max_force.value + check.margins.f_max` from summary.json.
fn f_max_from_summary(v: &Value, path: &Path) -> Result<f64> {
    let get = |ptr: &str| {
        v.pointer(ptr).and_then(Value::as_f64).with_context(|| {
            format!(
                "{}: missing number `{}` (or give --task for the force limit)",
                path.display(),
                ptr.trim_start_matches('/').replace('/', ".")
            )
        })
    };
    let f_max = get("/check/max_force/value")? + get("/check/margins/f_max")?;
    anyhow::ensure!(
        f_max.is_finite() && f_max > 0.0,
        "{}: check.max_force.value + check.margins.f_max = {f_max} is not a positive force limit",
        path.display()
    );
    Ok(f_max)
}
