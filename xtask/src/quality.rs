//! `cargo xtask quality`: how good the plans are, and what a larger budget or a richer
//! discretisation would buy (issue 9, items 3 and 5).
//!
//! Plans every shipped task (`data/tasks/*.json`, or `--tasks a,b`) for seeds `1..=N`
//! with the planner library in-process, at the task's own budget and at `--factor` times
//! it, and prints per task (and per `--control-points` / `--simpson` variant): feasible
//! count on the dense check, median / best / worst pseudo-cost, the swarm's median before
//! the local refinement, the gap of the default median (and of its worst seed) to the
//! best cost found at either budget, and median wall times. `--out` writes one CSV row
//! per plan.
//!
//! Runs are sequential (each plan evaluates its swarm on all rayon threads), so wall
//! times are those of one plan on the whole machine; results are seed-deterministic.
//!
//! `--reference FILE` measures the gaps against the stored best of each task instead
//! (see [`mod@reference`]), `--update-reference FILE` lowers that file's rows with this
//! invocation's feasible runs.

mod generate;
mod outcome;
mod reference;
mod totals;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail, ensure};
use dynamics::Robot;
use planner::{Problem, RefineSpec, Task};

use crate::paths::workspace_root;
use outcome::Run;

/// Options of the command (see `main.rs` for their help).
#[derive(Debug, Clone)]
pub(crate) struct Options {
    pub(crate) tasks: Option<Vec<String>>,
    pub(crate) seeds: u64,
    pub(crate) factor: u32,
    pub(crate) control_points: Option<Vec<usize>>,
    pub(crate) simpson: Option<Vec<usize>>,
    pub(crate) out: Option<PathBuf>,
    pub(crate) quick: bool,
    pub(crate) reference: Option<PathBuf>,
    pub(crate) update_reference: Option<PathBuf>,
    /// Tabulate the runs of this `--out` CSV instead of planning.
    pub(crate) from_csv: Option<PathBuf>,
    /// Plan this many generated tasks per shipped robot instead of the shipped tasks.
    pub(crate) random: Option<usize>,
    /// The generator's seed (`--random`).
    pub(crate) generator_seed: u64,
    /// Write the generated tasks here as task files (`--random`).
    pub(crate) write_tasks: Option<PathBuf>,
}

/// `--quick`: 2 tasks, 2 seeds, a budget of 10 particles × 10 iterations and a
/// 100-evaluation refinement, for a CI-size smoke run.
const QUICK_TASKS: [&str; 2] = ["force-constant", "time"];
const QUICK_SEEDS: u64 = 2;
const QUICK_PARTICLES: usize = 10;
const QUICK_ITERATIONS: usize = 10;
const QUICK_REFINE: u64 = 100;

/// Run the command; the table goes to stdout.
pub(crate) fn run(o: &Options) -> Result<ExitCode> {
    // Read the reference first: a bad file fails before an hour of planning.
    let given = match &o.reference {
        Some(p) => Some(reference::read(p, false)?),
        None => None,
    };
    let mut to_update = match &o.update_reference {
        Some(p) => Some(reference::read(p, true)?),
        None => None,
    };
    // The commit that made the plans (before an hour of planning, not after it).
    let commit = reference::commit(&workspace_root());
    let runs = match &o.from_csv {
        Some(p) => read_csv(p)?,
        None => measure(o)?,
    };
    print!("{}", table(&runs, o.factor, given.as_ref()));
    print!("{}", totals::summary(&runs, given.as_ref()));
    if let Some(out) = &o.out {
        planner::write_atomic(out, csv(&runs)?.as_bytes())
            .with_context(|| format!("writing {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    if let (Some(path), Some(r)) = (&o.update_reference, &mut to_update) {
        let changed = reference::update(r, &runs, &commit);
        planner::write_atomic(path, reference::to_csv(r)?.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!(
            "{changed} reference rows lowered or added in {}",
            path.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Plan every (task, variant, budget, seed) combination.
pub(crate) fn measure(o: &Options) -> Result<Vec<Run>> {
    ensure!(o.seeds >= 1, "--seeds must be at least 1");
    ensure!(o.factor >= 1, "--factor must be at least 1");
    let root = workspace_root();
    let bases = match o.random {
        Some(n) => generated(o, &root, n)?,
        None => shipped_tasks(o, &root)?,
    };
    let seeds = if o.quick {
        QUICK_SEEDS.min(o.seeds)
    } else {
        o.seeds
    };
    let factors: Vec<u32> = if o.factor > 1 {
        vec![1, o.factor]
    } else {
        vec![1]
    };
    let mut runs = Vec::new();
    for (name, base) in &bases {
        let robot = Robot::from_file(&base.robot)
            .with_context(|| format!("robot file {} of {name}", base.robot.display()))?;
        let cps = o
            .control_points
            .clone()
            .unwrap_or(vec![base.control_points]);
        let sis = o
            .simpson
            .clone()
            .unwrap_or(vec![base.resolution.simpson_intervals]);
        for &cp in &cps {
            for &si in &sis {
                for &factor in &factors {
                    // Generated tasks: the larger budget once (seed 1), the judge's
                    // "best any run found", not a second distribution.
                    let last = if o.random.is_some() && factor > 1 {
                        1
                    } else {
                        seeds
                    };
                    for seed in 1..=last {
                        let mut t = base.clone();
                        t.seed = seed;
                        t.control_points = cp;
                        t.resolution.simpson_intervals = si;
                        if o.quick {
                            t.optimizer.particles = QUICK_PARTICLES;
                            t.optimizer.max_iterations = QUICK_ITERATIONS;
                            if let RefineSpec::On(r) = &mut t.refine {
                                r.evaluations = QUICK_REFINE;
                            }
                        }
                        scale_budget(&mut t, factor);
                        t.validate()
                            .with_context(|| format!("{name} with {cp} control points"))?;
                        runs.push(plan_one(name, t, &robot, factor)?);
                        eprint!(".");
                    }
                }
            }
        }
        eprintln!(" {name}");
    }
    Ok(runs)
}

/// The shipped tasks `--tasks` names (all, or the quick pair), by name.
fn shipped_tasks(o: &Options, root: &Path) -> Result<Vec<(String, Task)>> {
    let dir = root.join("data/tasks");
    let names = match (&o.tasks, o.quick) {
        (Some(t), _) => t.clone(),
        (None, true) => QUICK_TASKS.iter().map(|s| s.to_string()).collect(),
        (None, false) => shipped(&dir)?,
    };
    names
        .into_iter()
        .map(|name| {
            let path = dir.join(format!("{name}.json"));
            let task =
                Task::from_file(&path).with_context(|| format!("task file {}", path.display()))?;
            Ok((name, task))
        })
        .collect()
}

/// `n` generated tasks per shipped robot (`quality/generate.rs`), written to
/// `--write-tasks` when given.
fn generated(o: &Options, root: &Path, n: usize) -> Result<Vec<(String, Task)>> {
    ensure!(n >= 1, "--random must be at least 1");
    ensure!(
        o.tasks.is_none(),
        "--tasks names shipped tasks; it does not go with --random"
    );
    let tasks = generate::tasks(root, n, o.generator_seed)?;
    for g in &tasks {
        eprintln!("{}: {}", g.name, g.kind.describe());
    }
    if let Some(dir) = &o.write_tasks {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for g in &tasks {
            let path = dir.join(format!("{}.json", g.name));
            planner::write_atomic(&path, format!("{}\n", g.json).as_bytes())
                .with_context(|| format!("writing {}", path.display()))?;
        }
        eprintln!("wrote {} task files to {}", tasks.len(), dir.display());
    }
    Ok(tasks.into_iter().map(|g| (g.name, g.task)).collect())
}

/// `factor` × the budget: twice the particles, `factor / 2` × the iterations (the issue's
/// measurement: particles helped more than iterations; ×10 = 2 × 5) and `factor` × the
/// refinement's evaluations. A task's `max_evaluations`, if set, scales by `factor` too.
pub(crate) fn scale_budget(t: &mut Task, factor: u32) {
    if factor <= 1 {
        return;
    }
    let f = factor as usize;
    t.optimizer.particles *= 2;
    t.optimizer.max_iterations = (t.optimizer.max_iterations * f).div_ceil(2);
    if let Some(m) = &mut t.optimizer.max_evaluations {
        *m = m.saturating_mul(factor as u64);
    }
    if let RefineSpec::On(r) = &mut t.refine {
        r.evaluations = r.evaluations.saturating_mul(factor as u64);
    }
}

fn plan_one(name: &str, t: Task, robot: &Robot, factor: u32) -> Result<Run> {
    let (cp, si, seed) = (t.control_points, t.resolution.simpson_intervals, t.seed);
    let problem = Problem::new(t, robot.clone()).with_context(|| format!("task {name}"))?;
    let clock = Instant::now();
    let plan = planner::plan(&problem, |_| {}).with_context(|| format!("planning {name}"))?;
    let wall_s = clock.elapsed().as_secs_f64();
    // Under `"timing": "time-optimal"` the time cost's pseudo-cost is the swarm's
    // coarse-grid estimate of the optimal time; the plan's time is the final re-timing's
    // (refined grid, RMS rating), which is what the reference holds.
    let cost = match (&plan.timing, &problem.task().cost) {
        (Some(r), planner::CostSpec::Time) => {
            r.t_f_after + plan.evaluation.pseudo_cost - plan.evaluation.cost
        }
        _ => plan.evaluation.pseudo_cost,
    };
    let (swarm_cost, refine_cost, refine_wall_s) =
        plan.refine.as_ref().map_or((cost, cost, 0.0), |r| {
            (r.cost_before, r.cost_after, r.wall_time_s)
        });
    Ok(Run {
        task: name.to_string(),
        control_points: cp,
        simpson: si,
        factor,
        seed,
        feasible: plan.check.feasible,
        cost,
        swarm_cost,
        refine_cost,
        wall_s,
        refine_wall_s,
        time_optimal: matches!(problem.task().timing, planner::TimingSpec::TimeOptimal(_)),
        violations: plan.check.violations.join("; "),
    })
}

/// Stems of `data/tasks/*.json`, sorted.
fn shipped(dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let p = e?.path();
        if p.extension().is_some_and(|x| x == "json")
            && let Some(s) = p.file_stem().and_then(|s| s.to_str())
        {
            names.push(s.to_string());
        }
    }
    if names.is_empty() {
        bail!("no task files in {}", dir.display());
    }
    names.sort();
    Ok(names)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Per (task, control points, Simpson) group and budget, one row of statistics.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    pub(crate) task: String,
    pub(crate) control_points: usize,
    pub(crate) simpson: usize,
    pub(crate) factor: u32,
    pub(crate) seeds: usize,
    pub(crate) feasible: usize,
    pub(crate) median: f64,
    pub(crate) best: f64,
    pub(crate) worst: f64,
    pub(crate) swarm_median: f64,
    /// Median after the refinement (before the constraint-point rounds).
    pub(crate) refine_median: f64,
    /// `(median − best at any budget) / |best|`, per cent (best: the reference's when
    /// one is given).
    pub(crate) gap_pct: f64,
    /// `(worst − best at any budget) / |best|`, per cent.
    pub(crate) worst_gap_pct: f64,
    pub(crate) wall_median_s: f64,
    pub(crate) refine_wall_median_s: f64,
}

pub(crate) fn rows(runs: &[Run], reference: Option<&reference::Reference>) -> Vec<Row> {
    let mut keys: Vec<(String, usize, usize)> = Vec::new();
    for r in runs {
        let k = (r.task.clone(), r.control_points, r.simpson);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut out = Vec::new();
    for (task, cp, si) in keys {
        let group: Vec<&Run> = runs
            .iter()
            .filter(|r| r.task == task && r.control_points == cp && r.simpson == si)
            .collect();
        let best_any = match reference {
            Some(r) => r.get(&(task.clone(), cp, si)).map_or(f64::NAN, |b| b.cost),
            None => group.iter().map(|r| r.cost).fold(f64::INFINITY, f64::min),
        };
        let mut factors: Vec<u32> = group.iter().map(|r| r.factor).collect();
        factors.dedup();
        for f in factors {
            let g: Vec<&&Run> = group.iter().filter(|r| r.factor == f).collect();
            let mut costs: Vec<f64> = g.iter().map(|r| r.cost).collect();
            let mut swarm: Vec<f64> = g.iter().map(|r| r.swarm_cost).collect();
            let mut refined: Vec<f64> = g.iter().map(|r| r.refine_cost).collect();
            let mut wall: Vec<f64> = g.iter().map(|r| r.wall_s).collect();
            let mut rwall: Vec<f64> = g.iter().map(|r| r.refine_wall_s).collect();
            let med = median(&mut costs);
            let worst = costs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let gap = |v: f64| 100.0 * (v - best_any) / best_any.abs().max(f64::MIN_POSITIVE);
            out.push(Row {
                task: task.clone(),
                control_points: cp,
                simpson: si,
                factor: f,
                seeds: g.len(),
                feasible: g.iter().filter(|r| r.feasible).count(),
                median: med,
                best: costs[0],
                worst,
                swarm_median: median(&mut swarm),
                refine_median: median(&mut refined),
                gap_pct: gap(med),
                worst_gap_pct: gap(worst),
                wall_median_s: median(&mut wall),
                refine_wall_median_s: median(&mut rwall),
            });
        }
    }
    out
}

/// The Markdown table printed to stdout.
pub(crate) fn table(runs: &[Run], factor: u32, reference: Option<&reference::Reference>) -> String {
    let mut s = String::new();
    if factor > 1 {
        let _ = writeln!(
            s,
            "budget ×{factor} = 2 × particles, {factor}/2 × iterations, {factor} × refine evaluations"
        );
    }
    let _ = writeln!(
        s,
        "{}",
        if reference.is_some() {
            "gaps relative to the reference best of the row's group (task, cp, simpson); NaN: no reference row"
        } else {
            "gaps relative to the best cost of the row's group (task, cp, simpson) at any budget"
        }
    );
    let _ = writeln!(
        s,
        "| task | cp | simpson | budget | feasible | median | best | worst | swarm median | refined median | gap median % | gap worst % | wall s | refine s |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows(runs, reference) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | ×{} | {}/{} | {:.6} | {:.6} | {:.6} | {:.6} | {:.6} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.task,
            r.control_points,
            r.simpson,
            r.factor,
            r.feasible,
            r.seeds,
            r.median,
            r.best,
            r.worst,
            r.swarm_median,
            r.refine_median,
            r.gap_pct,
            r.worst_gap_pct,
            r.wall_median_s,
            r.refine_wall_median_s
        );
    }
    s
}

/// One CSV row per plan.
pub(crate) fn csv(runs: &[Run]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "task",
        "control_points",
        "simpson_intervals",
        "budget_factor",
        "seed",
        "feasible",
        "pseudo_cost",
        "swarm_pseudo_cost",
        "refined_pseudo_cost",
        "wall_s",
        "refine_wall_s",
        "time_optimal",
        "violations",
    ])?;
    for r in runs {
        w.write_record([
            r.task.clone(),
            r.control_points.to_string(),
            r.simpson.to_string(),
            r.factor.to_string(),
            r.seed.to_string(),
            r.feasible.to_string(),
            format!("{:e}", r.cost),
            format!("{:e}", r.swarm_cost),
            format!("{:e}", r.refine_cost),
            format!("{:.4}", r.wall_s),
            format!("{:.4}", r.refine_wall_s),
            r.time_optimal.to_string(),
            r.violations.clone(),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// Read the runs back from a CSV written by [`csv()`] (`--from-csv`).
pub(crate) fn read_csv(path: &Path) -> Result<Vec<Run>> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let mut runs = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("{} row {}", path.display(), line + 1))?;
        let get = |k: usize| rec.get(k).unwrap_or_default();
        let bad = |k: usize| {
            format!(
                "{} row {} column {}: {:?}",
                path.display(),
                line + 1,
                k + 1,
                get(k)
            )
        };
        let f = |k: usize| get(k).parse::<f64>().with_context(|| bad(k));
        let u = |k: usize| get(k).parse::<u64>().with_context(|| bad(k));
        runs.push(Run {
            task: get(0).to_string(),
            control_points: u(1)? as usize,
            simpson: u(2)? as usize,
            factor: u(3)? as u32,
            seed: u(4)?,
            feasible: get(5).parse::<bool>().with_context(|| bad(5))?,
            cost: f(6)?,
            swarm_cost: f(7)?,
            refine_cost: f(8)?,
            wall_s: f(9)?,
            refine_wall_s: f(10)?,
            // Files written before these columns: the uniform clock, no violations named.
            time_optimal: rec.get(11).is_some_and(|v| v == "true"),
            violations: get(12).to_string(),
        });
    }
    Ok(runs)
}

#[cfg(test)]
mod tests;
