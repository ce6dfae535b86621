//! Bit-identical results for a given seed, whatever the execution mode.

mod common;
use common::{fingerprint, rastrigin};
use pso::{
    Archive, BoundHandling, Bounds, InitialVelocity, RandomDistribution, Settings, Solver,
    Topology, Variant, VelocityClamp,
};

fn configs() -> Vec<Settings> {
    let base = Settings {
        max_iterations: 60,
        record_history: true,
        seed: 42,
        ..Settings::default()
    };
    vec![
        base.clone(),
        Settings {
            variant: Variant::Spso2011,
            topology: Topology::Ring { neighbours: 2 },
            bound_handling: BoundHandling::Reflect,
            initial_velocity: InitialVelocity::HalfDifference,
            velocity_clamp: VelocityClamp::RangeFraction(0.2),
            ..base.clone()
        },
        Settings {
            variant: Variant::Spso2011Hypersphere,
            topology: Topology::GrowingRing { neighbours: 1 },
            random: RandomDistribution::HalfNormal,
            ..base.clone()
        },
        Settings {
            random: RandomDistribution::Normal,
            max_evaluations: Some(1_000),
            archive: Some(Archive {
                capacity: 8,
                separation: 0.1,
            }),
            ..base
        },
    ]
}

#[test]
fn same_seed_same_bits() {
    let bounds = Bounds::uniform(8, -5.12, 5.12).unwrap();
    for s in configs() {
        let a = Solver::new(&s, &bounds).run_sequential(&rastrigin).unwrap();
        let b = Solver::new(&s, &bounds).run_sequential(&rastrigin).unwrap();
        assert_eq!(fingerprint(&a), fingerprint(&b), "{s:?}");
    }
}

#[test]
fn solver_is_reusable() {
    let bounds = Bounds::uniform(4, -5.12, 5.12).unwrap();
    let s = &configs()[1];
    let mut solver = Solver::new(s, &bounds);
    let a = solver.run_sequential(&rastrigin).unwrap();
    let b = solver.run_sequential(&rastrigin).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
}

#[test]
fn different_seeds_differ() {
    // Guards against the seed being ignored.
    let bounds = Bounds::uniform(8, -5.12, 5.12).unwrap();
    let s = &configs()[0];
    let a = Solver::new(s, &bounds).run_sequential(&rastrigin).unwrap();
    let t = Settings {
        seed: 43,
        ..s.clone()
    };
    let b = Solver::new(&t, &bounds).run_sequential(&rastrigin).unwrap();
    assert_ne!(fingerprint(&a), fingerprint(&b));
}

#[test]
fn parallel_equals_sequential_and_ignores_thread_count() {
    let bounds = Bounds::uniform(8, -5.12, 5.12).unwrap();
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    for s in configs() {
        let seq = Solver::new(&s, &bounds).run_sequential(&rastrigin).unwrap();
        let p1 = one.install(|| Solver::new(&s, &bounds).run(&rastrigin).unwrap());
        let p2 = two.install(|| Solver::new(&s, &bounds).run(&rastrigin).unwrap());
        assert_eq!(fingerprint(&seq), fingerprint(&p1), "{s:?}");
        assert_eq!(fingerprint(&p1), fingerprint(&p2), "{s:?}");
    }
}
