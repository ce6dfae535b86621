//! `stewart plan`: optimise a task, dense-check the plan, write trajectory and summary.

use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use planner::trajectory::to_csv;

use crate::outdir::StagedDir;
use crate::output::{EXIT_INTERRUPTED, time_scaling_lines};

/// Run the command.
pub(crate) fn run(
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
    // Ctrl-C (or SIGTERM) from here on stops the plan and writes nothing: the staging
    // directory is removed on the way out and --out stays as it was. A second one exits
    // at once.
    let interrupted = interrupt_flag();
    // Before the optimisation: an --out that cannot be written fails now, not after it.
    let staged = StagedDir::prepare(out)?;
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
    let plan = planner::plan_with_stop(
        &problem,
        |p| {
            bar.set_position(p.iteration as u64);
            bar.set_message(format!(
                "{}  best {:.6e}  {}  {} evals",
                p.stage,
                p.best,
                if p.feasible { "feasible" } else { "infeasible" },
                p.evaluations
            ));
        },
        interrupted,
    )?;
    bar.finish_and_clear();
    let Some(plan) = plan.filter(|_| !interrupted.load(Ordering::SeqCst)) else {
        drop(staged);
        eprintln!(
            "stewart: interrupted; no plan written ({} is unchanged)",
            out.display()
        );
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    };
    let summary = plan.summary(&problem);
    let summary_json = serde_json::to_string_pretty(&summary)? + "\n";
    staged.write("trajectory.csv", to_csv(&plan.rows).as_bytes())?;
    staged.write("summary.json", summary_json.as_bytes())?;
    let text = if json {
        summary_json
    } else if quiet {
        String::new()
    } else {
        summary_text(&summary, out)
    };
    staged.finish(
        &text,
        "planned trajectory",
        summary.feasible,
        &summary.violations,
    )
}

/// The flag the Ctrl-C/SIGTERM handler sets; installed once per process. The first signal
/// asks the planner to stop (it ends after the current swarm iteration); a second one
/// exits at once with [`EXIT_INTERRUPTED`]. If no handler can be installed, the signals keep
/// their default action (the process ends, the staging directory stays behind) and
/// planning goes on.
fn interrupt_flag() -> &'static AtomicBool {
    static FLAG: AtomicBool = AtomicBool::new(false);
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let installed = ctrlc::set_handler(|| {
            if FLAG.swap(true, Ordering::SeqCst) {
                std::process::exit(i32::from(EXIT_INTERRUPTED));
            }
        });
        if let Err(e) = installed {
            eprintln!("stewart: warning: Ctrl-C will not stop the plan cleanly: {e}");
        }
    });
    &FLAG
}

fn summary_text(s: &planner::Summary, out: &Path) -> String {
    use std::fmt::Write;
    let c = &s.check;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "plan: {} cost = {:.6e} (penalty {:.3e}), t_f = {:.3} s, seed {}",
        s.cost.kind, s.cost.value, s.cost.penalty, s.t_f, s.seed
    );
    // The electrical energy exists only for robots with actuator data; it is the energy
    // the `energy` and `mixed` costs use by default there, so it leads the line.
    let electrical = s
        .cost
        .electrical_energy_j
        .map(|e| format!("electrical energy {e:.1} J, "))
        .unwrap_or_default();
    let _ = writeln!(
        t,
        "  force integral {:.1} N s, {electrical}mechanical energy {:.1} J, literal energy {:.3} J",
        s.cost.force_integral_ns, s.cost.actuator_energy_j, s.cost.literal_energy_j
    );
    let _ = writeln!(
        t,
        "  max |f| = {:.1} N (leg {}, t = {:.2} s); margin to f_max {:.1} N",
        c.max_force.value, c.max_force.leg, c.max_force.t, c.margins.f_max
    );
    let _ = writeln!(
        t,
        "  leg lengths {:.4}..{:.4} m; max |ldot| {:.4} m/s; max |lddot| {:.4} m/s^2",
        c.min_length.value, c.max_length.value, c.max_ldot.value, c.max_lddot.value
    );
    let _ = writeln!(
        t,
        "  min |det J| = {:.3e} at t = {:.2} s (start {:.3e}); sign changes {}",
        c.min_abs_det.value, c.min_abs_det.t, c.det_start, c.det_sign_changes
    );
    t += &time_scaling_lines(c);
    if let Some(j) = &c.joints {
        let kinds = [
            ("base bend", j.base_bend),
            ("base angle 1", j.base_angle_first),
            ("base angle 2", j.base_angle_second),
            ("platform cone", j.platform_cone),
        ];
        for (name, w) in kinds {
            if let Some(w) = w {
                let _ = writeln!(
                    t,
                    "  max {name} {:.1} deg (leg {}, t = {:.2} s); margin {:.1} deg to {:.1} deg",
                    w.value.to_degrees(),
                    w.leg,
                    w.t,
                    w.margin.to_degrees(),
                    w.limit.to_degrees()
                );
            }
        }
    }
    if let Some(i) = &c.interference {
        let _ = writeln!(
            t,
            "  min leg clearance {:.1} mm (legs {} and {}, t = {:.2} s)",
            i.value * 1e3,
            i.pair[0],
            i.pair[1],
            i.t
        );
    }
    let _ = writeln!(
        t,
        "  {} evaluations, {} iterations ({:?}), {:.2} s",
        s.optimizer.evaluations,
        s.optimizer.iterations,
        s.optimizer.stop_reason,
        s.optimizer.wall_time_s
    );
    let _ = writeln!(
        t,
        "  {}: {}/trajectory.csv and summary.json",
        if s.feasible { "FEASIBLE" } else { "INFEASIBLE" },
        out.display()
    );
    t
}
