//! Tests of `cargo xtask quality` (its own file: quality.rs passed 600 lines).

use super::*;

/// `--quick --factor 2`, every other option at its command-line default.
fn quick_options() -> Options {
    Options {
        tasks: None,
        seeds: 10,
        factor: 2,
        control_points: None,
        simpson: None,
        out: None,
        quick: true,
        reference: None,
        update_reference: None,
        from_csv: None,
        random: None,
        generator_seed: 1,
        write_tasks: None,
    }
}

/// The quick mode plans its two tasks for two seeds at two budgets and every number
/// it reports is consistent with the runs.
#[test]
fn quick_mode_measures_two_tasks_two_seeds_two_budgets() {
    let o = Options {
        seeds: 10,
        ..quick_options()
    };
    let runs = measure(&o).unwrap();
    assert_eq!(runs.len(), 2 * 2 * 2);
    for r in &runs {
        assert!(r.cost.is_finite() && r.cost <= r.swarm_cost, "{r:?}");
    }
    let rows_own = rows(&runs, None);
    assert_eq!(rows_own.len(), 4);
    for r in &rows_own {
        assert!(r.best <= r.median && r.median <= r.worst, "{r:?}");
        assert!(r.gap_pct >= 0.0 && r.worst_gap_pct >= r.gap_pct, "{r:?}");
        assert!(r.refine_median <= r.swarm_median, "{r:?}");
    }
    // Against a reference made of these runs the gaps are the same; against one a
    // tenth lower (a better optimum known) they are larger.
    let mut refr = reference::Reference::new();
    reference::update(&mut refr, &runs, "test");
    for (a, b) in rows(&runs, Some(&refr)).iter().zip(&rows_own) {
        assert!((a.gap_pct - b.gap_pct).abs() < 1e-9, "{a:?} vs {b:?}");
    }
    for b in refr.values_mut() {
        b.cost *= 0.9;
    }
    for (a, b) in rows(&runs, Some(&refr)).iter().zip(&rows_own) {
        assert!(a.gap_pct > b.gap_pct + 1.0, "{a:?} vs {b:?}");
    }
    let t = table(&runs, 2, None);
    assert!(t.contains("| force-constant | 8 | 8 | ×1 | "), "{t}");
    let c = csv(&runs).unwrap();
    assert_eq!(c.lines().count(), 1 + runs.len());
    // `--from-csv` reads the same runs back (costs in full precision, walls to 0.1 ms).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    std::fs::write(&path, &c).unwrap();
    let back = read_csv(&path).unwrap();
    assert_eq!(back.len(), runs.len());
    for (a, b) in back.iter().zip(&runs) {
        assert_eq!(
            (a.cost, a.swarm_cost, a.refine_cost),
            (b.cost, b.swarm_cost, b.refine_cost)
        );
        assert_eq!(
            (&a.task, a.seed, a.factor, a.feasible),
            (&b.task, b.seed, b.factor, b.feasible)
        );
    }
    for (a, b) in rows(&back, None).iter().zip(&rows_own) {
        assert_eq!(
            (a.median, a.worst, a.gap_pct),
            (b.median, b.worst, b.gap_pct)
        );
    }
}

/// `--random`: one generated task per robot, its default runs for every seed and the
/// larger budget once; the tasks are written as files that load as the same tasks,
/// and the new columns come back from the CSV.
#[test]
fn random_mode_plans_generated_tasks_and_runs_the_larger_budget_once() {
    let dir = tempfile::tempdir().unwrap();
    let o = Options {
        seeds: 2,
        random: Some(1),
        generator_seed: 3,
        write_tasks: Some(dir.path().to_path_buf()),
        ..quick_options()
    };
    let runs = measure(&o).unwrap();
    let names: Vec<(&str, u32, u64)> = runs
        .iter()
        .map(|r| (r.task.as_str(), r.factor, r.seed))
        .collect();
    assert_eq!(
        names,
        [
            ("chapter-01", 1, 1),
            ("chapter-01", 1, 2),
            ("chapter-01", 2, 1),
            ("hexapod-01", 1, 1),
            ("hexapod-01", 1, 2),
            ("hexapod-01", 2, 1),
        ]
    );
    let generated = generate::tasks(&workspace_root(), 1, 3).unwrap();
    for g in &generated {
        let written = Task::from_file(dir.path().join(format!("{}.json", g.name))).unwrap();
        assert_eq!(written, g.task, "{}", g.name);
    }
    // The first kind is a force cost on the uniform clock.
    assert!(runs.iter().all(|r| !r.time_optimal));
    let path = dir.path().join("runs.csv");
    std::fs::write(&path, csv(&runs).unwrap()).unwrap();
    for (a, b) in read_csv(&path).unwrap().iter().zip(&runs) {
        assert_eq!(
            (a.time_optimal, &a.violations),
            (b.time_optimal, &b.violations)
        );
    }
    let text = totals::summary(&runs, None);
    assert!(text.contains("totals over 2 tasks"), "{text}");
    // `--tasks` names shipped tasks: refused with `--random`.
    let both = Options {
        tasks: Some(vec!["time".into()]),
        ..o
    };
    let e = measure(&both).unwrap_err().to_string();
    assert!(e.contains("--random"), "{e}");
}

#[test]
fn budget_scaling_is_two_particles_half_factor_iterations() {
    let root = workspace_root();
    let mut t = Task::from_file(root.join("data/tasks/force-constant.json")).unwrap();
    let (p, i) = (t.optimizer.particles, t.optimizer.max_iterations);
    let e = match &t.refine {
        RefineSpec::On(r) => r.evaluations,
        RefineSpec::Off => panic!("refine is on by default"),
    };
    scale_budget(&mut t, 10);
    assert_eq!(t.optimizer.particles, 2 * p);
    assert_eq!(t.optimizer.max_iterations, 5 * i);
    assert!(matches!(&t.refine, RefineSpec::On(r) if r.evaluations == 10 * e));
}
