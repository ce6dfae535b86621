//! The optimiser actually optimises. Budgets and tolerances were chosen with
//! a wide margin over what the seeds used here reach (noted per test), so
//! they test convergence, not one lucky seed.

mod common;
use common::{rosenbrock, sphere};
use pso::{
    BoundHandling, Bounds, InitialVelocity, Settings, Solver, Topology, Variant, VelocityClamp,
};

fn spso(topology: Topology) -> Settings {
    Settings {
        variant: Variant::Spso2011,
        topology,
        velocity_clamp: VelocityClamp::None,
        initial_velocity: InitialVelocity::HalfDifference,
        ..Settings::default()
    }
}

/// (name, settings, sphere-5D tolerance, Rosenbrock-2D tolerance). Each
/// tolerance is at least ~20× above the worst of seeds 0..6 measured when
/// the test was written (noted), so it tests convergence, not a lucky seed.
fn cases() -> Vec<(&'static str, Settings, f64, f64)> {
    vec![
        // The chapter as written (40 × 350, v_max = 0.8, no inertia). Without
        // inertia nothing damps the velocity except the clamp, so the swarm
        // keeps jittering: sphere reaches only 2e-6 … 4e-4 (Rosenbrock-2D,
        // whose valley floor is reached early, 3e-12 at worst).
        ("chapter", Settings::default(), 1e-2, 1e-6),
        // The same update with an lbest ring converges much tighter
        // (sphere ≤ 2e-7, Rosenbrock ≤ 9e-7).
        (
            "chapter ring",
            Settings {
                topology: Topology::Ring { neighbours: 1 },
                ..Settings::default()
            },
            1e-5,
            2e-5,
        ),
        // SPSO-2011 coefficients: sphere ≤ 2e-34, Rosenbrock ≤ 3e-17.
        ("spso global", spso(Topology::Global), 1e-6, 1e-6),
        (
            "spso ring",
            spso(Topology::Ring { neighbours: 1 }),
            1e-6,
            1e-6,
        ),
        // The comparison's best configuration: sphere ≤ 4e-34, Rosenbrock ≤ 6e-16.
        (
            "spso growing ring reflect",
            Settings {
                bound_handling: BoundHandling::Reflect,
                velocity_clamp: VelocityClamp::RangeFraction(0.1),
                ..spso(Topology::GrowingRing { neighbours: 3 })
            },
            1e-6,
            1e-6,
        ),
        // Hypersphere sampling, radius uniform along the radius: sphere
        // ≤ 1e-36, Rosenbrock ≤ 3e-24.
        (
            "hypersphere",
            Settings {
                variant: Variant::Spso2011Hypersphere,
                ..spso(Topology::Global)
            },
            1e-6,
            1e-6,
        ),
        (
            "linear inertia",
            Settings {
                variant: Variant::LinearInertia {
                    start: 0.9,
                    end: 0.4,
                    cognitive: 1.5,
                    social: 1.5,
                },
                velocity_clamp: VelocityClamp::RangeFraction(0.2),
                ..Settings::default()
            },
            1e-6,
            1e-6,
        ),
    ]
}

#[test]
fn sphere_5d_all_variants() {
    let bounds = Bounds::uniform(5, -5.12, 5.12).unwrap();
    for (name, s, tol, _) in cases() {
        for seed in 0..3 {
            let s = Settings { seed, ..s.clone() };
            let r = Solver::new(&s, &bounds).run_sequential(&sphere).unwrap();
            assert!(r.best_cost < tol, "{name} seed {seed}: {}", r.best_cost);
            // |x_j| ≤ √cost
            assert!(r.best_position.iter().all(|v| v.abs() <= tol.sqrt()));
        }
    }
}

#[test]
fn rosenbrock_2d_all_variants() {
    // 2-D Rosenbrock on [-5, 5]^2: only minimum 0 at (1, 1).
    let bounds = Bounds::uniform(2, -5.0, 5.0).unwrap();
    for (name, s, _, tol) in cases() {
        for seed in 0..3 {
            let s = Settings { seed, ..s.clone() };
            let r = Solver::new(&s, &bounds)
                .run_sequential(&rosenbrock)
                .unwrap();
            assert!(r.best_cost < tol, "{name} seed {seed}: {}", r.best_cost);
            // Along the flat valley a cost of 2e-5 still allows |x − 1| ≈ 1e-2.
            assert!(
                r.best_position.iter().all(|v| (v - 1.0).abs() < 3e-2),
                "{name}: {:?}",
                r.best_position
            );
        }
    }
}

#[test]
fn hypersphere_contracts_in_12d() {
    // Sampling uniformly in the ball's volume (radius · U^(1/d)) instead of
    // along its radius keeps the 12-D swarm as wide as the box: sphere-12
    // then ends at 1.5 … 7 after 40 × 350. Uniform along the radius reaches
    // ≤ 5.5e-31 on seeds 0..6.
    let bounds = Bounds::uniform(12, -5.12, 5.12).unwrap();
    for seed in 0..3 {
        let s = Settings {
            seed,
            variant: Variant::Spso2011Hypersphere,
            ..spso(Topology::Global)
        };
        let r = Solver::new(&s, &bounds).run_sequential(&sphere).unwrap();
        assert!(r.best_cost < 1e-6, "seed {seed}: {}", r.best_cost);
    }
}

#[test]
fn rosenbrock_4d_spso() {
    // 4-D Rosenbrock has a local minimum (≈3.7 near x0 = −1) besides the
    // global 0 at (1,1,1,1). With 40 × 350 the valley is not yet descended
    // (≈1e-2); with 40 × 1000 the growing ring reached ≤ 5.1e-5 on seeds
    // 0..8, so 1e-3 keeps a 20× margin and still excludes the local minimum.
    let bounds = Bounds::uniform(4, -5.0, 5.0).unwrap();
    for seed in 0..3 {
        let s = Settings {
            seed,
            max_iterations: 1000,
            bound_handling: BoundHandling::Reflect,
            velocity_clamp: VelocityClamp::RangeFraction(0.1),
            ..spso(Topology::GrowingRing { neighbours: 3 })
        };
        let r = Solver::new(&s, &bounds)
            .run_sequential(&rosenbrock)
            .unwrap();
        assert!(r.best_cost < 1e-3, "seed {seed}: {}", r.best_cost);
    }
}

#[test]
fn optimum_on_the_wall_is_found() {
    // Minimum of Σ(x−10)² over [-1, 1]^4 is the corner (1, …, 1): the bound
    // handling has to let particles sit on the wall.
    let bounds = Bounds::uniform(4, -1.0, 1.0).unwrap();
    let f = |x: &[f64]| x.iter().map(|v| (v - 10.0).powi(2)).sum::<f64>();
    for (bh, variant) in [
        (BoundHandling::Clamp, Variant::Spso2011),
        (BoundHandling::Reflect, Variant::Spso2011),
        (BoundHandling::Clamp, Variant::Spso2011Hypersphere),
        (BoundHandling::Reflect, Variant::Spso2011Hypersphere),
    ] {
        let s = Settings {
            bound_handling: bh,
            max_iterations: 100,
            variant,
            ..spso(Topology::Global)
        };
        let r = Solver::new(&s, &bounds).run_sequential(&f).unwrap();
        // Exact optimum 4 · 81 = 324. Clamp lands exactly on the wall
        // (measured: 0 excess); reflect approaches it from inside (measured
        // excess ≤ 2e-3, hypersphere 2e-5); 1e-3 of slack per dimension costs ≈ 4·18·1e-3 = 0.072.
        assert!(r.best_cost <= 324.0 + 0.08, "{bh:?}: {}", r.best_cost);
    }
}

#[test]
fn initial_guess_is_used() {
    // The guess is the optimum: the best after the initial swarm must be it.
    let bounds = Bounds::uniform(6, -5.0, 5.0).unwrap();
    let s = Settings {
        max_iterations: 0,
        ..Settings::default()
    };
    let r = Solver::new(&s, &bounds)
        .initial_guess(vec![1.0; 6])
        .run_sequential(&rosenbrock)
        .unwrap();
    assert_eq!(r.best_cost, 0.0);
    assert_eq!(r.best_position, vec![1.0; 6]);
    assert_eq!(r.evaluations, 40);
}

#[test]
fn the_archive_keeps_the_best_and_a_second_well_the_swarm_left() {
    // Two wells: the global one at a = (−3, −3), a local one 0.5 higher at b = (3, 3).
    let f = |x: &[f64]| {
        let d = |c: f64| x.iter().map(|v| (v - c).powi(2)).sum::<f64>();
        d(-3.0).min(d(3.0) + 0.5)
    };
    let bounds = Bounds::uniform(2, -5.0, 5.0).unwrap();
    let s = Settings {
        max_iterations: 200,
        archive: Some(pso::Archive {
            capacity: 6,
            separation: 0.2,
        }),
        ..spso(Topology::Global)
    };
    let r = Solver::new(&s, &bounds).run_sequential(&f).unwrap();
    let near = |p: &[f64], c: f64| p.iter().all(|v| (v - c).abs() < 0.5);
    // The swarm converged onto a: every final personal best lies in its well's half.
    assert!(near(&r.best_position, -3.0), "{:?}", r.best_position);
    assert!(
        r.personal_bests
            .iter()
            .all(|p| p.position[0] + p.position[1] < 0.0),
        "a particle still holds the second well"
    );
    // The archive's first point is the run's best, and it kept the second well.
    assert_eq!(r.archive[0].position, r.best_position);
    assert_eq!(r.archive[0].cost, r.best_cost);
    let second = r
        .archive
        .iter()
        .find(|p| near(&p.position, 3.0))
        .expect("the archive kept a point in the second well");
    assert!(second.cost < 0.5 + 0.5, "{second:?}");
    // Members are pairwise at least the separation apart (2 of the width 10).
    for (i, a) in r.archive.iter().enumerate() {
        for b in &r.archive[i + 1..] {
            let d = a
                .position
                .iter()
                .zip(&b.position)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(d >= 2.0, "{a:?} {b:?}");
        }
    }
    // Without the option there is no archive.
    let off = Settings { archive: None, ..s };
    assert!(
        Solver::new(&off, &bounds)
            .run_sequential(&f)
            .unwrap()
            .archive
            .is_empty()
    );
}
