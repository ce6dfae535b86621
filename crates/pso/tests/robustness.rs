//! NaN / infinite costs and bounds: never a NaN best, never a point outside.

mod common;
use std::sync::Mutex;

use common::sphere;
use proptest::prelude::*;
use pso::{
    BoundHandling, Bounds, InitialVelocity, Settings, Solver, StopReason, Topology, Variant,
    VelocityClamp,
};

#[test]
fn nan_on_part_of_the_domain_is_never_best() {
    // NaN wherever x0 < 0.5 — including around the true minimum of the
    // sphere at the origin. A NaN-as-best bug would report NaN; treating NaN
    // as worst makes the best the constrained optimum near x0 = 0.5 (cost 0.25).
    let f = |x: &[f64]| if x[0] < 0.5 { f64::NAN } else { sphere(x) };
    let bounds = Bounds::uniform(3, -2.0, 2.0).unwrap();
    let s = Settings {
        record_history: true,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds).run_sequential(&f).unwrap();
    assert!(!r.best_cost.is_nan());
    assert!(r.best_position[0] >= 0.5);
    // 0.25 is the exact constrained optimum; 1e-3 covers 350 iterations of
    // the chapter's update (it reaches ~1e-6 above it here).
    assert!(
        r.best_cost >= 0.25 && r.best_cost < 0.25 + 1e-3,
        "{}",
        r.best_cost
    );
    assert!(r.history.unwrap().iter().all(|h| !h.best_cost.is_nan()));
}

#[test]
fn all_nan_gives_infinite_best_not_nan() {
    let f = |_: &[f64]| f64::NAN;
    let bounds = Bounds::uniform(2, -1.0, 1.0).unwrap();
    let s = Settings {
        max_iterations: 10,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds).run_sequential(&f).unwrap();
    assert_eq!(r.best_cost, f64::INFINITY);
    assert!(bounds.contains(&r.best_position));
    assert_eq!(r.stop_reason, StopReason::MaxIterations);
}

#[test]
fn infinities_count_as_worst() {
    // −∞ would be "better than everything" if taken at face value.
    let f = |x: &[f64]| {
        if x[0] < -0.5 {
            f64::NEG_INFINITY
        } else if x[0] > 0.5 {
            f64::INFINITY
        } else {
            sphere(x)
        }
    };
    let bounds = Bounds::uniform(2, -1.0, 1.0).unwrap();
    let r = Solver::new(&Settings::default(), &bounds)
        .run_sequential(&f)
        .unwrap();
    assert!(r.best_cost.is_finite() && r.best_cost >= 0.0);
    assert!(r.best_position[0].abs() <= 0.5);
}

#[test]
fn all_nan_with_stall_stops_on_stall() {
    // Relative change of +∞ → +∞ counts as "no improvement".
    let f = |_: &[f64]| f64::NAN;
    let bounds = Bounds::uniform(2, -1.0, 1.0).unwrap();
    let s = Settings {
        stall: Some(pso::Stall {
            iterations: 3,
            tolerance: 1e-9,
        }),
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds).run_sequential(&f).unwrap();
    assert_eq!((r.stop_reason, r.iterations), (StopReason::Stall, 3));
}

/// Runs `s` on an objective whose minimum lies far outside the box (so
/// particles hammer the walls) and asserts every evaluated point is inside.
fn assert_all_inside(s: &Settings, bounds: &Bounds) {
    let seen = Mutex::new(Vec::new());
    let far: Vec<f64> = bounds.upper().iter().map(|u| u + 100.0).collect();
    let f = |x: &[f64]| {
        seen.lock().unwrap().push(x.to_vec());
        // Pull towards a point outside the box in some dimensions and
        // oscillate in others, to exercise both walls.
        x.iter()
            .zip(&far)
            .enumerate()
            .map(|(j, (v, t))| {
                if j % 2 == 0 {
                    (v - t).powi(2)
                } else {
                    (3.0 * v).sin()
                }
            })
            .sum::<f64>()
    };
    let r = Solver::new(s, bounds).run(&f).unwrap();
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.len() as u64, r.evaluations);
    for x in &seen {
        assert!(bounds.contains(x), "{x:?} outside {bounds:?} with {s:?}");
    }
    assert!(bounds.contains(&r.best_position));
}

#[test]
fn every_evaluated_point_is_inside_bounds() {
    let bounds = Bounds::new(vec![-1.0, 0.0, 10.0, -1e-3], vec![1.0, 1e-3, 20.0, 0.0]).unwrap();
    for bh in [BoundHandling::Clamp, BoundHandling::Reflect] {
        for (variant, clamp) in [
            // No clamp: steps of many box widths exercise the folding of Reflect.
            (Variant::Spso2011, VelocityClamp::None),
            (Variant::Chapter, VelocityClamp::Absolute(0.8)),
            (Variant::Spso2011Hypersphere, VelocityClamp::None),
            // Inertia > 1 diverges: velocities overflow to ±∞.
            (
                Variant::Custom {
                    inertia: 3.0,
                    cognitive: 2.0,
                    social: 2.0,
                },
                VelocityClamp::None,
            ),
        ] {
            let s = Settings {
                variant,
                velocity_clamp: clamp,
                bound_handling: bh,
                initial_velocity: InitialVelocity::Uniform,
                max_iterations: 200,
                particles: 10,
                ..Settings::default()
            };
            assert_all_inside(&s, &bounds);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_boxes_are_respected(
        lows in prop::collection::vec(-1e3f64..1e3, 1..5),
        widths in prop::collection::vec(1e-6f64..1e3, 5),
        seed in any::<u64>(),
        reflect in any::<bool>(),
        ring in any::<bool>(),
    ) {
        let ups: Vec<f64> = lows.iter().zip(&widths).map(|(l, w)| l + w).collect();
        let bounds = Bounds::new(lows, ups).unwrap();
        let s = Settings {
            seed,
            particles: 8,
            max_iterations: 30,
            variant: Variant::Spso2011,
            velocity_clamp: VelocityClamp::None,
            topology: if ring { Topology::Ring { neighbours: 1 } } else { Topology::Global },
            bound_handling: if reflect { BoundHandling::Reflect } else { BoundHandling::Clamp },
            ..Settings::default()
        };
        assert_all_inside(&s, &bounds);
    }
}

/// The personal bests are each particle's best visited point: one per particle, inside the
/// box, costing what the objective says, none below the global best, which is one of them;
/// with an evaluation budget that ends in a partial iteration as well.
#[test]
fn personal_bests_are_each_particles_best() {
    use pso::{Bounds, Settings, Solver};
    let rastrigin = |x: &[f64]| {
        10.0 * x.len() as f64
            + x.iter()
                .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
                .sum::<f64>()
    };
    let bounds = Bounds::uniform(4, -5.12, 5.12).unwrap();
    for max_evaluations in [None, Some(40 * 7 + 13)] {
        let s = Settings {
            max_iterations: 30,
            max_evaluations,
            seed: 5,
            ..Settings::default()
        };
        let r = Solver::new(&s, &bounds).run_sequential(&rastrigin).unwrap();
        assert_eq!(r.personal_bests.len(), s.particles);
        for p in &r.personal_bests {
            assert!(bounds.contains(&p.position));
            // Bit for bit: the cost is the objective's value at the stored position.
            assert_eq!(p.cost, rastrigin(&p.position));
            assert!(p.cost >= r.best_cost);
        }
        assert!(
            r.personal_bests
                .iter()
                .any(|p| p.position == r.best_position && p.cost == r.best_cost)
        );
        // The run moved particles: not every personal best is the same point.
        assert!(
            r.personal_bests
                .iter()
                .any(|p| p.position != r.best_position)
        );
    }
}
