//! The energy–time trade-off with the actuator model (issue 13): minimum-energy plans at
//! fixed travel times (the best feasible of seeds 1–3 at each) for the chapter's energy task on its machine (`chapter.json`,
//! with its actuator data) and for the hexapod's twist (`hexapod-twist.json` with the
//! energy cost), the energy being the task's default, the electrical one. Writes
//! `energy_time.svg` and `energy_time.csv` and prints a Markdown table.
//!
//! Unlike the chapter's figures, these plans use the task files' own robots: the
//! reproduction robot has no actuator data.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use dynamics::Robot;
use planner::{CostSpec, Problem, Task, TimeSpec};

use super::common::{QUICK_ITERATIONS, QUICK_PARTICLES, TASK_DIR};
use super::plot::{LegendAt, Panel, Series, render};

/// The sweeps: task stem, label, fixed travel times (s), and those with `--quick`.
const SWEEPS: [(&str, &str, &[f64], &[f64]); 2] = [
    (
        "energy",
        "chapter energy task (chapter.json)",
        &[3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0, 30.0],
        &[4.0, 8.0, 20.0],
    ),
    (
        "hexapod-twist",
        "hexapod twist (hexapod.json)",
        &[0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0],
        &[1.0, 2.0, 6.0],
    ),
];

/// Seeds per sweep point (full budget).
const SEEDS: u64 = 3;

/// One plan of a sweep.
struct Point {
    t_f: f64,
    feasible: bool,
    electrical: f64,
    mechanical: f64,
    copper: f64,
}

fn problem(root: &Path, stem: &str, t_f: f64, quick: bool) -> Result<Problem> {
    let path = root.join(TASK_DIR).join(format!("{stem}.json"));
    let mut task =
        Task::from_file(&path).with_context(|| format!("task file {}", path.display()))?;
    task.cost = CostSpec::Energy;
    task.time = TimeSpec::Fixed(t_f);
    task.timing = planner::TimingSpec::Uniform;
    if quick {
        task.optimizer.particles = QUICK_PARTICLES;
        task.optimizer.max_iterations = QUICK_ITERATIONS;
    }
    let robot = Robot::from_file(&task.robot)
        .with_context(|| format!("robot file {}", task.robot.display()))?;
    Problem::new(task, robot).with_context(|| format!("task file {}", path.display()))
}

fn reseed(p: Problem, seed: u64) -> Result<Problem> {
    let mut task = p.task().clone();
    task.seed = seed;
    Problem::new(task, p.robot().clone()).context("reseeding")
}

/// Run the sweeps, write the figure and its CSV into `out`; returns the files written.
pub(super) fn run(root: &Path, out: &Path, quick: bool) -> Result<Vec<PathBuf>> {
    let mut sweeps = Vec::new();
    for (stem, label, full, short) in SWEEPS {
        let times = if quick { short } else { full };
        let mut points = Vec::new();
        for &t_f in times {
            // The swarm at a fixed time is not certain to find the optimum: the best
            // feasible plan over a few seeds (one with --quick) is the sweep's point.
            let mut best: Option<Point> = None;
            for seed in 1..=if quick { 1 } else { SEEDS } {
                let mut p = problem(root, stem, t_f, quick)?;
                p = reseed(p, seed)?;
                eprintln!("energy-time: planning {stem} at t_f = {t_f} s, seed {seed}");
                let plan = planner::plan(&p, |_: &planner::Progress| {})
                    .with_context(|| format!("planning {stem} at t_f = {t_f} s"))?;
                let s = plan.summary(&p);
                let a = s.check.actuator.as_ref().with_context(|| {
                    format!("{stem}: the robot has no actuator data, the sweep needs it")
                })?;
                let pt = Point {
                    t_f,
                    feasible: s.feasible,
                    electrical: s.cost.electrical_energy_j.unwrap_or(f64::NAN),
                    mechanical: s.cost.actuator_energy_j,
                    copper: a.copper_loss_j,
                };
                let better = best.as_ref().is_none_or(|b| {
                    (pt.feasible && !b.feasible)
                        || (pt.feasible == b.feasible && pt.electrical < b.electrical)
                });
                if better {
                    best = Some(pt);
                }
            }
            points.extend(best);
        }
        sweeps.push((stem, label, points));
    }
    let csv = out.join("energy_time.csv");
    let mut text =
        String::from("task,t_f_s,feasible,electrical_energy_J,mechanical_energy_J,copper_loss_J\n");
    for (stem, _, pts) in &sweeps {
        for p in pts {
            let _ = writeln!(
                text,
                "{stem},{},{},{},{},{}",
                p.t_f, p.feasible, p.electrical, p.mechanical, p.copper
            );
        }
    }
    std::fs::write(&csv, text).with_context(|| format!("writing {}", csv.display()))?;
    let panels: Vec<Panel> = sweeps
        .iter()
        .map(|(_, label, pts)| {
            let best = optimum(pts);
            // Lines through every point (an infeasible one is the best penalised path),
            // circles on the feasible ones.
            let pick = |f: fn(&Point) -> f64, feasible_only: bool| -> Vec<(f64, f64)> {
                pts.iter()
                    .filter(|p| p.feasible || !feasible_only)
                    .map(|p| (p.t_f, f(p)))
                    .collect()
            };
            Panel::new(
                format!(
                    "{label}: electrical minimum at t_f = {}",
                    best.map_or("none feasible".into(), |b| format!("{b} s"))
                ),
                "fixed travel time t_f (s)",
                "energy (J)",
            )
            .with(Series::line(
                "electrical (cost)",
                0,
                pick(|p| p.electrical, false),
            ))
            .with(Series::line(
                "mechanical ∫Σ|f l̇|dt",
                1,
                pick(|p| p.mechanical, false),
            ))
            .with(Series::line("copper loss", 2, pick(|p| p.copper, false)))
            .with(Series::markers(
                "feasible plans (electrical)",
                pick(|p| p.electrical, true),
            ))
            .legend(LegendAt::UpperRight)
        })
        .collect();
    let svg = out.join("energy_time.svg");
    render(
        &svg,
        "Fig. energy–time — minimum electrical energy at fixed t_f (actuator model)",
        &panels,
        (1, 2),
        (1400, 600),
    )?;
    println!("{}", table(&sweeps));
    Ok(vec![svg, csv])
}

/// The feasible sweep point of least electrical energy.
fn optimum(pts: &[Point]) -> Option<f64> {
    pts.iter()
        .filter(|p| p.feasible && p.electrical.is_finite())
        .min_by(|a, b| a.electrical.total_cmp(&b.electrical))
        .map(|p| p.t_f)
}

fn table(sweeps: &[(&str, &str, Vec<Point>)]) -> String {
    let mut s = String::from(
        "| task | t_f (s) | feasible | electrical (J) | mechanical (J) | copper loss (J) |\n|---|---|---|---|---|---|\n",
    );
    for (stem, _, pts) in sweeps {
        for p in pts {
            let _ = writeln!(
                s,
                "| {stem} | {} | {} | {:.1} | {:.1} | {:.1} |",
                p.t_f,
                if p.feasible { "yes" } else { "no" },
                p.electrical,
                p.mechanical,
                p.copper
            );
        }
        let _ = writeln!(
            s,
            "| {stem} | energy-optimal t_f of the sweep: {} | | | | |",
            optimum(pts).map_or("none".into(), |t| format!("{t} s"))
        );
    }
    s
}
