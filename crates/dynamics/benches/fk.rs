//! Criterion bench of one forward-kinematics solve ([`Robot::forward_kinematics`]) from a
//! nearby seed, on seeded random poses of the chapter's machine (`data/robots/chapter.json`)
//! and the motion hexapod (`data/robots/hexapod.json`): the pose is the seed moved by up
//! to 1 cm and 0.01 rad per coordinate, as a controller's previous cycle would give it,
//! or by up to 5 cm and 0.05 rad.
// `criterion_group!` expands to an undocumented `pub fn benches()`.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::{Robot, nalgebra::Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `(lengths, seed)` pairs: a random pose around `centre` (±0.1 m, ±0.1 rad), its leg
/// lengths, and a seed `step` m and rad away per coordinate at most.
fn cases(
    robot: &Robot,
    centre: Vector6<f64>,
    step: f64,
    n: usize,
) -> Vec<([f64; 6], Vector6<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    let mut v = |s: f64| Vector6::from_fn(|_, _| rng.random_range(-s..s));
    (0..n)
        .map(|_| {
            let x = centre + v(0.1);
            let l = robot
                .kinematics(&x)
                .expect("pose in the workspace")
                .lengths();
            (l.into(), x + v(step))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/robots/");
    let machines = [
        ("chapter", Vector6::new(1.2, 0.15, 0.5, 0.0, 0.0, 0.0)),
        ("hexapod", Vector6::new(0.0, 0.0, 0.97, 0.0, 0.0, 0.0)),
    ];
    for (name, centre) in machines {
        let robot = Robot::from_file(format!("{root}{name}.json")).expect("shipped robot");
        for step in [0.01, 0.05] {
            let s = cases(&robot, centre, step, 64);
            let mut k = 0;
            c.bench_function(
                &format!("forward_kinematics {name}, seed within {step}"),
                |b| {
                    b.iter(|| {
                        k = (k + 1) % s.len();
                        let (l, seed) = &s[k];
                        black_box(robot.forward_kinematics(black_box(l), black_box(seed)))
                    })
                },
            );
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
