//! Criterion benches of the dynamics hot paths on seeded random states of the chapter's
//! robot (as printed): one inverse-dynamics call, the three a time parametrisation needs
//! at one path point (three calls, and `path_point_dynamics`), and `M_p`/`D_p`/`G_p`
//! assembly.
// `criterion_group!` expands to an undocumented `pub fn benches()`.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::{Robot, nalgebra::Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn states(n: usize) -> Vec<(Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut v = |s: f64| Vector6::from_fn(|_, _| rng.random_range(-s..s));
    let x0 = Vector6::new(1.2, 0.15, 0.5, 0.0, 0.0, 0.0);
    (0..n).map(|_| (x0 + v(0.1), v(0.5), v(1.0))).collect()
}

fn bench(c: &mut Criterion) {
    let robot = Robot::from_json_str(include_str!("../../../data/robots/chapter-as-printed.json"))
        .expect("shipped robot");
    let s = states(64);
    let mut k = 0;
    c.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            k = (k + 1) % s.len();
            let (x, xd, xdd) = &s[k];
            black_box(robot.inverse_dynamics(black_box(x), black_box(xd), black_box(xdd)))
        })
    });
    // One path point: at rest, at (0, x'), at (x', x''), with (x, xd, xdd) read as
    // (x, x', x'').
    let zero = Vector6::zeros();
    c.bench_function("path point: three inverse_dynamics calls", |b| {
        b.iter(|| {
            k = (k + 1) % s.len();
            let (x, dx, ddx) = &s[k];
            let x = black_box(x);
            (
                black_box(robot.inverse_dynamics(x, &zero, &zero)),
                black_box(robot.inverse_dynamics(x, &zero, black_box(dx))),
                black_box(robot.inverse_dynamics(x, black_box(dx), black_box(ddx))),
            )
        })
    });
    c.bench_function("path point: path_point_dynamics", |b| {
        b.iter(|| {
            k = (k + 1) % s.len();
            let (x, dx, ddx) = &s[k];
            black_box(robot.path_point_dynamics(black_box(x), black_box(dx), black_box(ddx)))
        })
    });
    c.bench_function("task_space_dynamics (M_p, D_p, G_p)", |b| {
        b.iter(|| {
            k = (k + 1) % s.len();
            let (x, xd, _) = &s[k];
            black_box(robot.task_space_dynamics(black_box(x), black_box(xd)))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
