//! Each stopping rule fires when, and only when, it should.

mod common;
use common::{rastrigin, sphere};
use pso::{
    Bounds, Control, ControlFn, IterationInfo, Settings, Solver, Stall, StopReason, Variant,
    VelocityClamp,
};

fn bounds() -> Bounds {
    Bounds::uniform(4, -5.12, 5.12).unwrap()
}

#[test]
fn max_iterations_default() {
    let r = Solver::new(&Settings::default(), &bounds())
        .run_sequential(&sphere)
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxIterations);
    assert_eq!(r.iterations, 350);
    assert_eq!(r.evaluations, 40 * 351);
    assert!(r.history.is_none());
}

#[test]
fn zero_iterations_evaluates_only_the_initial_swarm() {
    let s = Settings {
        max_iterations: 0,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds()).run_sequential(&sphere).unwrap();
    assert_eq!((r.iterations, r.evaluations), (0, 40));
    assert_eq!(r.stop_reason, StopReason::MaxIterations);
}

#[test]
fn max_evaluations_is_exact() {
    // 1000 = 40 (initial) + 24 × 40 = 1000: exactly full iterations.
    // 1013 = 40 + 24 × 40 + 13: the 25th iteration moves only 13 particles.
    for (budget, iterations) in [(1000u64, 24usize), (1013, 25), (40, 0)] {
        let count = std::sync::atomic::AtomicU64::new(0);
        let f = |x: &[f64]| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            sphere(x)
        };
        let s = Settings {
            max_evaluations: Some(budget),
            record_history: true,
            ..Settings::default()
        };
        let r = Solver::new(&s, &bounds()).run(&f).unwrap();
        assert_eq!(r.stop_reason, StopReason::MaxEvaluations, "{budget}");
        assert_eq!(r.evaluations, budget);
        assert_eq!(count.into_inner(), budget);
        assert_eq!(r.iterations, iterations);
        let h = r.history.unwrap();
        assert_eq!(h.last().unwrap().evaluations, budget);
    }
}

#[test]
fn target_cost_stops_early() {
    let s = Settings {
        target_cost: Some(1e-3),
        record_history: true,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds()).run_sequential(&sphere).unwrap();
    assert_eq!(r.stop_reason, StopReason::TargetCost);
    assert!(r.best_cost <= 1e-3);
    assert!(r.iterations < 350);
    // It stopped at the first iteration that reached the target, not later.
    let h = r.history.unwrap();
    assert!(h[..h.len() - 1].iter().all(|e| e.best_cost > 1e-3));
    // A target already met by the initial swarm stops before any iteration.
    let s = Settings {
        target_cost: Some(f64::INFINITY),
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds()).run_sequential(&sphere).unwrap();
    assert_eq!((r.stop_reason, r.iterations), (StopReason::TargetCost, 0));
}

#[test]
fn stall_fires_after_k_stagnant_iterations() {
    let k = 15;
    let tol = 1e-3;
    let s = Settings {
        stall: Some(Stall {
            iterations: k,
            tolerance: tol,
        }),
        max_iterations: 5_000,
        record_history: true,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds())
        .run_sequential(&rastrigin)
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::Stall);
    let h = r.history.unwrap();
    let rel = |a: f64, b: f64| if a == b { 0.0 } else { (a - b).abs() / a.abs() };
    let stagnant: Vec<bool> = h
        .windows(2)
        .map(|w| rel(w[0].best_cost, w[1].best_cost) < tol)
        .collect();
    // The last k iterations were stagnant...
    assert!(stagnant[stagnant.len() - k..].iter().all(|&b| b));
    // ...and there was no earlier run of k stagnant ones.
    let earlier = &stagnant[..stagnant.len() - 1];
    assert!(!earlier.windows(k).any(|w| w.iter().all(|&b| b)));
}

#[test]
fn chapter_rule_fires_at_first_iteration_without_improvement() {
    // The trap, demonstrated: with the chapter's tolerance 0.01, the run ends
    // at the first iteration whose global best changes by less than 1 %
    // (typically one where nothing improved at all).
    let s = Settings {
        chapter_stop: Some(0.01),
        record_history: true,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds())
        .run_sequential(&rastrigin)
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::ChapterRule);
    let h = r.history.unwrap();
    let rel = |a: f64, b: f64| if a == b { 0.0 } else { (a - b).abs() / a.abs() };
    let changes: Vec<f64> = h
        .windows(2)
        .map(|w| rel(w[0].best_cost, w[1].best_cost))
        .collect();
    assert!(*changes.last().unwrap() < 0.01);
    assert!(changes[..changes.len() - 1].iter().all(|&c| c >= 0.01));
    assert!(r.iterations < 50, "stopped after {}", r.iterations);
}

#[test]
fn observer_sees_every_iteration_and_can_stop() {
    let mut seen: Vec<(usize, u64, f64)> = Vec::new();
    let s = Settings {
        max_iterations: 30,
        ..Settings::default()
    };
    let bounds = bounds();
    let r = Solver::new(&s, &bounds)
        .observer(|i: &IterationInfo<'_>| {
            assert!(bounds.contains(i.best_position));
            seen.push((i.iteration, i.evaluations, i.best_cost));
        })
        .run_sequential(&sphere)
        .unwrap();
    assert_eq!(seen.len(), 31);
    for (t, &(it, ev, _)) in seen.iter().enumerate() {
        assert_eq!((it, ev), (t, 40 * (t as u64 + 1)));
    }
    assert!(
        seen.windows(2).all(|w| w[1].2 <= w[0].2),
        "best is monotone"
    );
    assert_eq!(seen.last().unwrap().2, r.best_cost);

    let r = Solver::new(&s, &bounds)
        .observer(ControlFn(|i: &IterationInfo<'_>| {
            if i.iteration == 7 {
                Control::Stop
            } else {
                Control::Continue
            }
        }))
        .run_sequential(&sphere)
        .unwrap();
    assert_eq!((r.stop_reason, r.iterations), (StopReason::Observer, 7));
}

#[test]
fn history_matches_result() {
    let s = Settings {
        max_iterations: 25,
        record_history: true,
        variant: Variant::Spso2011,
        velocity_clamp: VelocityClamp::None,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds()).run_sequential(&sphere).unwrap();
    let h = r.history.unwrap();
    assert_eq!(h.len(), 26);
    assert_eq!(h[0].evaluations, 40);
    assert_eq!(h.last().unwrap().best_cost, r.best_cost);
    assert_eq!(sphere(&r.best_position), r.best_cost);
}
