//! Errors: from the objective, from settings, bounds and guesses.

mod common;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::sphere;
use pso::{Bounds, PsoError, Settings, Solver, Stall, Topology, TryFn, Variant, VelocityClamp};

#[derive(Debug, PartialEq, thiserror::Error)]
#[error("model blew up at call {0}")]
struct Boom(usize);

#[test]
fn objective_error_aborts_and_surfaces() {
    let calls = AtomicUsize::new(0);
    let f = TryFn(|x: &[f64]| {
        let k = calls.fetch_add(1, Ordering::SeqCst);
        if k == 100 {
            Err(Boom(k))
        } else {
            Ok(sphere(x))
        }
    });
    let bounds = Bounds::uniform(3, -1.0, 1.0).unwrap();
    let s = Settings::default();
    let err = Solver::new(&s, &bounds).run_sequential(&f).unwrap_err();
    assert!(matches!(err, PsoError::Objective(Boom(100))), "{err:?}");
    // Aborted at the failing call: initial swarm + iteration 1 (80 calls),
    // then 21 calls of iteration 2, the last one failing.
    assert_eq!(calls.load(Ordering::SeqCst), 101);
    assert!(std::error::Error::source(&err).is_some());

    // Parallel: surfaces too, and nothing after the failing iteration runs.
    calls.store(0, Ordering::SeqCst);
    let err = Solver::new(&s, &bounds).run(&f).unwrap_err();
    assert!(matches!(err, PsoError::Objective(Boom(_))), "{err:?}");
    assert!(calls.load(Ordering::SeqCst) <= 120);
}

fn setting_error(s: Settings) -> &'static str {
    let bounds = Bounds::uniform(2, -1.0, 1.0).unwrap();
    match Solver::new(&s, &bounds).run_sequential(&sphere) {
        Err(PsoError::InvalidSetting { setting, problem }) => {
            assert!(!problem.is_empty());
            setting
        }
        other => panic!("expected InvalidSetting, got {other:?}"),
    }
}

#[test]
fn invalid_settings_name_the_setting() {
    let d = Settings::default;
    assert_eq!(
        setting_error(Settings {
            particles: 0,
            ..d()
        }),
        "particles"
    );
    assert_eq!(
        setting_error(Settings {
            max_evaluations: Some(39),
            ..d()
        }),
        "max_evaluations"
    );
    assert_eq!(
        setting_error(Settings {
            target_cost: Some(f64::NAN),
            ..d()
        }),
        "target_cost"
    );
    assert_eq!(
        setting_error(Settings {
            stall: Some(Stall {
                iterations: 0,
                tolerance: 0.1
            }),
            ..d()
        }),
        "stall.iterations"
    );
    assert_eq!(
        setting_error(Settings {
            stall: Some(Stall {
                iterations: 5,
                tolerance: -1.0
            }),
            ..d()
        }),
        "stall.tolerance"
    );
    assert_eq!(
        setting_error(Settings {
            chapter_stop: Some(f64::INFINITY),
            ..d()
        }),
        "chapter_stop"
    );
    assert_eq!(
        setting_error(Settings {
            variant: Variant::Custom {
                inertia: 0.7,
                cognitive: f64::NAN,
                social: 1.0
            },
            ..d()
        }),
        "variant.cognitive"
    );
    assert_eq!(
        setting_error(Settings {
            topology: Topology::Ring { neighbours: 0 },
            ..d()
        }),
        "topology.neighbours"
    );
    assert_eq!(
        setting_error(Settings {
            velocity_clamp: VelocityClamp::RangeFraction(0.0),
            ..d()
        }),
        "velocity_clamp"
    );
    assert_eq!(
        setting_error(Settings {
            velocity_clamp: VelocityClamp::Absolute(-0.8),
            ..d()
        }),
        "velocity_clamp"
    );
    for (capacity, separation, field) in [
        (0, 0.1, "archive.capacity"),
        (4, 0.0, "archive.separation"),
        (4, 1.5, "archive.separation"),
        (4, f64::NAN, "archive.separation"),
    ] {
        assert_eq!(
            setting_error(Settings {
                archive: Some(pso::Archive {
                    capacity,
                    separation
                }),
                ..d()
            }),
            field
        );
    }
    assert!(d().validate().is_ok());
}

#[test]
fn invalid_bounds_are_rejected() {
    let dim = |r: Result<Bounds, PsoError>| match r {
        Err(PsoError::InvalidBounds { dimension, .. }) => dimension,
        other => panic!("expected InvalidBounds, got {other:?}"),
    };
    assert_eq!(dim(Bounds::new(vec![0.0], vec![1.0, 2.0])), None);
    assert_eq!(dim(Bounds::new(vec![], vec![])), None);
    assert_eq!(dim(Bounds::new(vec![0.0, 1.0], vec![1.0, 1.0])), Some(1));
    assert_eq!(dim(Bounds::new(vec![0.0, 2.0], vec![1.0, 1.0])), Some(1));
    assert_eq!(dim(Bounds::new(vec![f64::NAN], vec![1.0])), Some(0));
    assert_eq!(dim(Bounds::new(vec![0.0], vec![f64::INFINITY])), Some(0));
    assert_eq!(dim(Bounds::new(vec![-f64::MAX], vec![f64::MAX])), Some(0));
    assert!(Bounds::new(vec![-1.0, 0.0], vec![1.0, 1e-12]).is_ok());
}

#[test]
fn invalid_guesses_are_rejected() {
    let bounds = Bounds::uniform(2, -1.0, 1.0).unwrap();
    let s = Settings {
        particles: 2,
        ..Settings::default()
    };
    let guess_err = |guesses: Vec<Vec<f64>>| {
        let mut solver = Solver::new(&s, &bounds);
        for g in guesses {
            solver = solver.initial_guess(g);
        }
        match solver.run_sequential(&sphere) {
            Err(PsoError::InvalidGuess { index, .. }) => index,
            other => panic!("expected InvalidGuess, got {other:?}"),
        }
    };
    assert_eq!(guess_err(vec![vec![0.0, 0.0], vec![0.0]]), 1);
    assert_eq!(guess_err(vec![vec![0.0, 1.5]]), 0);
    assert_eq!(guess_err(vec![vec![f64::NAN, 0.0]]), 0);
    assert_eq!(guess_err(vec![vec![0.0; 2]; 3]), 2);
}

#[test]
fn error_messages_are_readable() {
    let e = Bounds::new(vec![0.0, 1.0], vec![1.0, 1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid bounds (dimension 1): need lower < upper with a finite width, got [1, 1]"
    );
    let e = Settings {
        particles: 0,
        ..Settings::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid setting `particles`: need at least 1 particle"
    );
    let widened: PsoError<Boom> = e.with_objective_error();
    assert!(matches!(
        widened,
        PsoError::InvalidSetting {
            setting: "particles",
            ..
        }
    ));
}
