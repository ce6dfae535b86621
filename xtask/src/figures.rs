//! `cargo xtask figures [--out DIR] [--quick] [--seeds N]`: plan the chapter's examples
//! (Section 4) with the shipped task files and draw its Figs. 3–9 and the optimiser's
//! convergence, one SVG per figure with the CSV behind it.
//!
//! - Fig. 3: `det(Jacob)` along the straight constant-orientation path from `x_0` to `x_f`
//!   (no planning; the end poses of `data/tasks/force-constant.json`).
//!
//! Every figure uses [`REPRODUCTION_ROBOT`](common::REPRODUCTION_ROBOT) (the chapter's no-spin model) in place of the
//! task files' robot.
//! - Figs. 4–8: the minimum-force plans at `t_f = 20 s`, constant and varied orientation
//!   (`force-constant`, `force-varied`): positions, angles, `det(Jacob)`, forces, lengths.
//! - Fig. 9: the energy (μ = 0), mixed (μ = 0.3, 0.6, 0.8) and time (μ = 1) plans.
//! - `convergence`: best pseudo-cost per iteration of every plan.
//!
//! `summary.csv` holds one line per plan (feasible, cost, `t_f`, worst force, smallest
//! `|det|`, wall time); `comparison.csv` sets what the chapter reports beside ours
//! ([`compare`]); `--seeds N` reruns every plan with seeds `1..=N` and writes the
//! spread to `seeds.csv`. `--quick` cuts the optimiser budget for CI. The task always
//! checks that every file was written and fails otherwise. Plans run one after the other
//! (each one's swarm is evaluated in parallel by `pso`), so the wall times do not disturb
//! each other; every plan is deterministic for its seed.

mod charts;
mod columns;
mod common;
mod compare;
mod energy_time;
pub(crate) mod jerk;
mod plot;
mod straight;
mod table;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};

use crate::paths::workspace_root;
use charts::{convergence, fig4, fig5, fig6, fig7, fig8, fig9};
use common::{PLANS, PLOT_SAMPLES, Run, load};
use straight::fig3;
use table::{Line, spread, spread_table, table, write_summary};

/// Options of the `figures` task.
#[derive(Debug, Clone)]
pub(crate) struct Options {
    /// Output directory; `None` = `out/figures` under the workspace root.
    pub(crate) out: Option<PathBuf>,
    /// Small optimiser budget ([`QUICK_PARTICLES`](common::QUICK_PARTICLES) × [`QUICK_ITERATIONS`](common::QUICK_ITERATIONS)).
    pub(crate) quick: bool,
    /// Also rerun every plan with seeds `1..=seeds` (0 = don't).
    pub(crate) seeds: u64,
}

/// Default output directory, workspace-relative.
pub(crate) const DEFAULT_OUT: &str = "out/figures";

/// Every figure: `<stem>.svg` and `<stem>.csv` are written.
pub(crate) const FIGURES: [&str; 10] = [
    "fig3",
    "fig4",
    "fig5",
    "fig6",
    "fig7a",
    "fig7b",
    "fig8a",
    "fig8b",
    "fig9",
    "convergence",
];

/// Run the task; the exit code is non-zero when a file is missing.
pub(crate) fn run(opts: &Options) -> Result<ExitCode> {
    let started = Instant::now();
    let root = workspace_root();
    let out = opts.out.clone().unwrap_or_else(|| root.join(DEFAULT_OUT));
    prepare_out(&out)?;

    let straight = fig3(&root, &out)?;

    let mut runs = Vec::with_capacity(PLANS.len());
    for (name, label) in PLANS {
        let problem = load(&root, name, opts.quick, None)?;
        let o = &problem.task().optimizer;
        eprintln!(
            "planning {name} (seed {}, {} particles x {} iterations)",
            problem.task().seed,
            o.particles,
            o.max_iterations
        );
        let plan = planner::plan(&problem, |_: &planner::Progress| {})
            .with_context(|| format!("planning {name}"))?;
        let summary = plan.summary(&problem);
        let (rows, _) = planner::sample(&problem, &plan.decision, PLOT_SAMPLES);
        runs.push(Run {
            name,
            label,
            problem,
            plan,
            summary,
            rows,
        });
    }
    let plan_time: f64 = runs.iter().map(|r| r.plan.optimizer.wall_time_s).sum();

    fig4(&out, &runs[0], &runs[1], &straight)?;
    fig5(&out, &runs[1])?;
    fig6(&out, &runs[0], &runs[1])?;
    for (stem, r) in [("fig7a", &runs[0]), ("fig7b", &runs[1])] {
        fig7(&out, stem, r)?;
    }
    for (stem, r) in [("fig8a", &runs[0]), ("fig8b", &runs[1])] {
        fig8(&out, stem, r)?;
    }
    fig9(&out, &runs[2..], &straight)?;
    convergence(&out, &runs)?;
    let energy_time_files = energy_time::run(&root, &out, opts.quick)?;

    let lines: Vec<Line> = runs.iter().map(|r| Line::of(r.name, &r.summary)).collect();
    write_summary(&out.join("summary.csv"), &lines)?;
    println!("{}", table(&lines));
    for r in runs.iter().filter(|r| !r.summary.feasible) {
        println!(
            "{} is NOT feasible: {}",
            r.name,
            r.summary.violations.join("; ")
        );
    }
    println!(
        "fig3: det(Jacob) changes sign {} times along the straight path, at s = {}",
        straight.crossings.len(),
        straight
            .crossings
            .iter()
            .map(|s| format!("{s:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );

    let mut expected: Vec<PathBuf> = FIGURES
        .iter()
        .flat_map(|s| [out.join(format!("{s}.svg")), out.join(format!("{s}.csv"))])
        .collect();
    expected.push(out.join("summary.csv"));
    expected.extend(energy_time_files);

    let mut seeds = Vec::new();
    if opts.seeds > 0 {
        seeds = spread(&root, opts.quick, opts.seeds)?;
        write_summary(&out.join("seeds.csv"), &seeds)?;
        println!("{}", spread_table(&seeds));
        expected.push(out.join("seeds.csv"));
    }

    let items = compare::items(&straight, &runs, &seeds)?;
    compare::write(&out.join("comparison.csv"), &items)?;
    println!(
        "What the chapter reports, and ours:\n{}",
        compare::markdown(&items)
    );
    expected.push(out.join("comparison.csv"));

    println!(
        "{} plans in {plan_time:.1} s of planning; total wall time {:.1} s; files in {}",
        runs.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    let missing = missing_files(&expected);
    if missing.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for m in &missing {
            eprintln!("missing or empty: {}", m.display());
        }
        Ok(ExitCode::FAILURE)
    }
}

/// Create the output directory and make sure it is writable, before any planning.
fn prepare_out(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output directory {}", out.display()))?;
    let probe = out.join(".write-probe");
    std::fs::write(&probe, b"")
        .with_context(|| format!("the output directory {} is not writable", out.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

fn missing_files(paths: &[PathBuf]) -> Vec<PathBuf> {
    paths
        .iter()
        .filter(|p| std::fs::metadata(p).map(|m| m.len() == 0).unwrap_or(true))
        .cloned()
        .collect()
}

// ---------------------------------------------------------------------------------------
// Fig. 3: the straight path.

#[cfg(test)]
mod tests {
    use super::*;
    use charts::steps;
    use common::{
        CHAPTER_ITERATIONS, CHAPTER_PARTICLES, FIG3_SAMPLES, REPRODUCTION_REFINE_EVALUATIONS,
        TASK_DIR,
    };
    use planner::Task;
    use straight::straight_path_of;
    use table::median;

    #[test]
    fn straight_path_crosses_the_singularity_twice() {
        let (sp, _) = straight_path_of(&workspace_root()).unwrap();
        assert_eq!(sp.crossings.len(), 2, "crossings {:?}", sp.crossings);
        assert!((sp.crossings[0] - 0.62).abs() < 0.02, "{:?}", sp.crossings);
        assert!((sp.crossings[1] - 0.82).abs() < 0.02, "{:?}", sp.crossings);
        // Same sign at both ends, opposite in between.
        let d = |s: f64| {
            sp.det
                .iter()
                .min_by(|a, b| (a.0 - s).abs().total_cmp(&(b.0 - s).abs()))
                .unwrap()
                .1
        };
        assert_eq!(d(0.0).signum(), d(1.0).signum());
        assert_eq!(d(0.72).signum(), -d(0.0).signum());
    }

    #[test]
    fn steps_keep_the_changes_and_the_ends() {
        let h = [5.0, 5.0, 5.0, 3.0, 3.0, 3.0, 3.0, 1.0, 1.0];
        assert_eq!(
            steps(&h),
            vec![
                (0.0, 5.0),
                (2.0, 5.0),
                (3.0, 3.0),
                (6.0, 3.0),
                (7.0, 1.0),
                (8.0, 1.0)
            ]
        );
        assert!(steps(&[]).is_empty());
        assert_eq!(steps(&[2.0]), vec![(0.0, 2.0)]);
    }

    #[test]
    fn the_reproduction_keeps_its_budget_whatever_the_planner_defaults() {
        // A task on the defaults gets the chapter's swarm, no subdivided refinement and
        // the refinement budget the documented numbers were measured with.
        let root = workspace_root();
        let p = load(&root, "force-constant", false, None).unwrap();
        let t = p.task();
        assert_eq!(
            (t.optimizer.particles, t.optimizer.max_iterations),
            (CHAPTER_PARTICLES, CHAPTER_ITERATIONS)
        );
        assert_eq!(t.resolution.refine_subdivision, 1);
        let time = load(&root, "time", false, None).unwrap();
        assert!(!time.task().search.closed_form_time);
        // A task that keeps the swarm's archive gets the chapter's swarm without it.
        let shipped = Task::from_file(root.join(TASK_DIR).join("force-varied.json")).unwrap();
        assert!(
            shipped.optimizer.archive.is_some(),
            "the shipped task sets it"
        );
        let varied = load(&root, "force-varied", false, None).unwrap();
        let o = &varied.task().optimizer;
        assert_eq!(o.archive, None);
        assert_ne!(shipped.search.polish, 0, "the shipped task polishes");
        assert_eq!(varied.task().search.polish, 0);
        // ... and refines the default number of basins at the budget of then, where the
        // shipped task refines more, longer.
        assert_ne!(shipped.search.basins, planner::DEFAULT_BASINS);
        assert_eq!(varied.task().search.basins, planner::DEFAULT_BASINS);
        assert_eq!(varied.task().search.starts, 1);
        match (&shipped.refine, &varied.task().refine) {
            (planner::RefineSpec::On(s), planner::RefineSpec::On(v)) => {
                assert_ne!(s.evaluations, REPRODUCTION_REFINE_EVALUATIONS);
                assert_eq!(v.evaluations, REPRODUCTION_REFINE_EVALUATIONS);
            }
            other => panic!("the refinement is on in both: {other:?}"),
        }
        assert_eq!(
            (o.particles, o.max_iterations),
            (CHAPTER_PARTICLES, CHAPTER_ITERATIONS)
        );
        match &t.refine {
            planner::RefineSpec::On(r) => {
                assert_eq!(r.evaluations, REPRODUCTION_REFINE_EVALUATIONS);
                assert_ne!(r.evaluations, planner::DEFAULT_REFINE_EVALUATIONS);
            }
            planner::RefineSpec::Off => panic!("the shipped task refines"),
        }
    }

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn unwritable_output_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a-file");
        std::fs::write(&file, "x").unwrap();
        let out = file.join("figures");
        let err = run(&Options {
            out: Some(out.clone()),
            quick: true,
            seeds: 0,
        })
        .unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains("cannot create the output directory") && msg.contains("a-file"),
            "{msg}"
        );
    }

    #[test]
    fn quick_run_writes_every_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("figs");
        let code = run(&Options {
            out: Some(out.clone()),
            quick: true,
            seeds: 0,
        })
        .unwrap();
        assert_eq!(code, ExitCode::SUCCESS);
        for stem in FIGURES {
            for ext in ["svg", "csv"] {
                let p = out.join(format!("{stem}.{ext}"));
                let text = std::fs::read_to_string(&p).unwrap();
                assert!(text.len() > 100, "{} is too short", p.display());
                if ext == "svg" {
                    assert!(text.contains("Fig.") || stem == "convergence", "{stem}");
                    assert!(text.trim_end().ends_with("</svg>"), "{stem}");
                }
            }
        }
        let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
        assert_eq!(summary.lines().count(), 1 + PLANS.len());
        assert!(summary.starts_with("plan,seed,feasible,"));
        let comparison = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
        assert!(comparison.starts_with("figure,quantity,chapter,ours\n"));
        assert!(comparison.contains("5.85 s"), "{comparison}");
        let fig3 = std::fs::read_to_string(out.join("fig3.csv")).unwrap();
        assert!(fig3.starts_with("s,px_m,py_m,pz_m,det_jacob_m3\n"));
        assert_eq!(fig3.lines().count(), 1 + FIG3_SAMPLES);
    }
}
