//! `stewart retime`: time an existing plan's path time-optimally, sample it at a
//! controller rate, dense-check it, write trajectory and summary.

use std::path::Path;
use std::process::ExitCode;

use std::fmt::Write as _;

use anyhow::{Context, Result, ensure};
use planner::retime::{PlanSummary, RetimeSummary};
use planner::trajectory::to_csv;

use crate::outdir::{StagedDir, read_plan};
use crate::output::time_scaling_lines;

/// Run the command.
pub(crate) fn run(
    plan_dir: &Path,
    task: &Path,
    out: &Path,
    rate: Option<f64>,
    grid: usize,
    smooth: Option<f64>,
    jerk: Option<f64>,
) -> Result<ExitCode> {
    let problem = planner::load(task).with_context(|| format!("in task {}", task.display()))?;
    let summary_path = plan_dir.join(planner::SUMMARY_FILE);
    // The plan's trajectory.csv must be the one its summary records (a damaged plan
    // directory is refused before anything is written).
    let summary = read_plan(plan_dir)?.summary;
    let plan = PlanSummary::from_json(&problem, &summary)
        .with_context(|| format!("in {}", summary_path.display()))?;
    if let Some(r) = rate {
        ensure!(
            r > 0.0 && r.is_finite(),
            "--rate must be positive and finite, got {r}"
        );
    }
    ensure!(grid >= 2, "--grid must be at least 2, got {grid}");
    // Before the solve: an --out that cannot be written fails now.
    let staged = StagedDir::prepare(out)?;
    // Default rate: the row spacing of the plan's own trajectory.csv.
    let mut options = plan.options(grid, rate, smooth);
    options.jerk = jerk;
    let rate_hz = options.rate_hz;
    let retimed = planner::retime::retime(&problem, &plan.decision, &options)?;
    let s = RetimeSummary::new(
        Some(plan_dir.display().to_string()),
        &plan,
        &options,
        &retimed,
    );
    let json = serde_json::to_string_pretty(&s)? + "\n";
    // Both files change together or not at all (see outdir.rs).
    staged.write("trajectory.csv", to_csv(&retimed.rows).as_bytes())?;
    staged.write("summary.json", json.as_bytes())?;
    let t = &s.timing;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "retime: t_f {:.4} s -> {:.4} s ({:.3}x), grid {} -> {} points, solve {:.3} ms",
        t.t_f_before,
        t.t_f_after,
        t.t_f_before / t.t_f_after,
        t.grid + 1,
        t.grid_points,
        1e3 * t.solve_time_s
    );
    if let Some(sm) = &t.smooth {
        let _ = writeln!(
            text,
            "  smooth (window {}): optimum {:.4} s, slowed by {:.4} -> {:.4} s; largest sddot step {:.3} -> {:.3} 1/s^2",
            sm.window,
            sm.t_optimal,
            sm.kappa,
            sm.t_smooth,
            sm.max_sddot_step_optimal,
            sm.max_sddot_step_smooth
        );
    }
    if let Some(j) = &t.jerk {
        let _ = writeln!(
            text,
            "  jerk limit {} m/s^3: bang-bang {:.4} s -> {:.4} s ({:+.1} %), {} convex steps in {:.3} s; largest leg jerk {:.3} m/s^3 on the rows, largest lddot step {:.4} m/s^2",
            j.limit,
            j.t_f_before,
            j.t_f_after,
            100.0 * (j.t_f_after / j.t_f_before - 1.0),
            j.iterations,
            j.solve_time_s,
            j.max_leg_jerk_rows,
            j.max_lddot_step
        );
    }
    let _ = writeln!(
        text,
        "  max |ldot| {:.4} m/s, max |lddot| {:.4} m/s^2, max |f| {:.1} N; {} rows at {:.1} Hz",
        s.check.max_ldot.value,
        s.check.max_lddot.value,
        s.check.max_force.value,
        retimed.rows.len(),
        rate_hz
    );
    text += &time_scaling_lines(&s.check);
    let _ = writeln!(
        text,
        "  {}: wrote {}/trajectory.csv and summary.json",
        if s.feasible { "FEASIBLE" } else { "INFEASIBLE" },
        out.display()
    );
    staged.finish(&text, "re-timed trajectory", s.feasible, &s.violations)
}
