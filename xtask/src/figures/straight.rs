//! Fig. 3: `det(Jacob)` along the straight constant-orientation path, and that path
//! itself (drawn beside the plans of Figs. 4 and 9).

use std::path::Path;

use anyhow::{Context, Result};
use dynamics::Robot;
use dynamics::nalgebra::Vector6;
use planner::Task;

use super::columns::write_csv;
use super::common::{FIG3_PLOT_STRIDE, FIG3_SAMPLES, REPRODUCTION_ROBOT, TASK_DIR};
use super::plot::{LegendAt, Panel, Series, render};

/// `det(Jacob)` along the straight constant-orientation path.
pub(crate) struct StraightPath {
    /// Start pose.
    pub(crate) x0: [f64; 6],
    /// Goal pose.
    pub(crate) xf: [f64; 6],
    /// `(s, det)` samples, `s ∈ [0, 1]`.
    pub(crate) det: Vec<(f64, f64)>,
    /// Zero crossings of `det` (linear interpolation between samples).
    pub(crate) crossings: Vec<f64>,
}

/// Sample `det(Jacob)` at `n` poses `x(s) = (1 − s) x_0 + s x_f`.
pub(crate) fn straight_path(
    robot: &Robot,
    x0: [f64; 6],
    xf: [f64; 6],
    n: usize,
) -> Result<StraightPath> {
    let mut det = Vec::with_capacity(n);
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64;
        let x = Vector6::from_fn(|i, _| (1.0 - s) * x0[i] + s * xf[i]);
        let kin = robot
            .kinematics(&x)
            .with_context(|| format!("kinematics on the straight path at s = {s}"))?;
        det.push((s, kin.det()));
    }
    let crossings = det
        .windows(2)
        .filter(|w| w[0].1.signum() != w[1].1.signum())
        .map(|w| {
            let ((s0, d0), (s1, d1)) = (w[0], w[1]);
            s0 + (s1 - s0) * d0 / (d0 - d1)
        })
        .collect();
    Ok(StraightPath {
        x0,
        xf,
        det,
        crossings,
    })
}

pub(super) fn straight_path_of(root: &Path) -> Result<(StraightPath, Task)> {
    let path = root.join(TASK_DIR).join("force-constant.json");
    let mut task =
        Task::from_file(&path).with_context(|| format!("task file {}", path.display()))?;
    task.robot = root.join(REPRODUCTION_ROBOT);
    let robot = Robot::from_file(&task.robot)
        .with_context(|| format!("robot file {}", task.robot.display()))?;
    Ok((
        straight_path(&robot, task.start, task.goal, FIG3_SAMPLES)?,
        task,
    ))
}

pub(super) fn fig3(root: &Path, out: &Path) -> Result<StraightPath> {
    let (sp, task) = straight_path_of(root)?;
    write_csv(
        &out.join("fig3.csv"),
        &["s", "px_m", "py_m", "pz_m", "det_jacob_m3"],
        sp.det.iter().map(|&(s, d)| {
            let p = |i: usize| (1.0 - s) * sp.x0[i] + s * sp.xf[i];
            vec![s, p(0), p(1), p(2), d]
        }),
    )?;
    let crossings = sp
        .crossings
        .iter()
        .map(|s| format!("{s:.2}"))
        .collect::<Vec<_>>()
        .join(", ");
    let panel = Panel::new(
        format!(
            "x(s) = (1 − s) x_0 + s x_f, x_0 = {:?}, x_f = {:?}; robot {}",
            sp.x0,
            sp.xf,
            task.robot
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        ),
        "s, fraction of the straight path (–)",
        "det(Jacob) (m³)",
    )
    .with(Series::line(
        "det(Jacob)",
        0,
        sp.det.iter().copied().step_by(FIG3_PLOT_STRIDE).collect(),
    ))
    .with(Series::reference("0", vec![(0.0, 0.0), (1.0, 0.0)]))
    .with(Series::markers(
        format!("det = 0 at s = {crossings}"),
        sp.crossings.iter().map(|&s| (s, 0.0)).collect(),
    ))
    .legend(LegendAt::UpperLeft);
    render(
        &out.join("fig3.svg"),
        "Fig. 3 — det(Jacob) along the straight constant-orientation path",
        &[panel],
        (1, 1),
        (1000, 600),
    )?;
    Ok(sp)
}

// ---------------------------------------------------------------------------------------
// Trajectory columns and CSV.
