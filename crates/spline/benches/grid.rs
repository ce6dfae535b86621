//! One Simpson-grid evaluation (position, velocity, acceleration at every
//! node) of a 6-D spline with n = 5 segments and 8 intervals per segment —
//! the planner's inner-loop workload.

// `criterion_group!` expands to an undocumented `pub fn benches()`.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spline::{GridSamples, RestToRestSpline, SampleGrid, free_len};
use std::hint::black_box;

fn grid_eval(c: &mut Criterion) {
    const DIM: usize = 6;
    const N: usize = 5;
    const M: usize = 8;
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    let mut point =
        |len: usize| -> Vec<f64> { (0..len).map(|_| rng.random_range(-1.0..1.0)).collect() };
    let start = point(DIM);
    let goal = point(DIM);
    let free = point(free_len(N, DIM));
    let spline = RestToRestSpline::new(&start, &goal, &free, N, 0.0, 2.5).expect("valid spline");
    let grid = SampleGrid::simpson(N, M).expect("valid grid");
    let mut out = GridSamples::for_grid(&grid, DIM);

    c.bench_function("grid_eval_n5_dim6_simpson8", |b| {
        b.iter(|| {
            grid.evaluate(black_box(&spline), &mut out)
                .expect("evaluate");
            black_box(out.positions());
        })
    });

    // The optimiser's pattern: new free points and new tf, then re-evaluate.
    let mut s = spline.clone();
    let mut x = free.clone();
    c.bench_function("set_free_set_time_grid_eval_n5_dim6_simpson8", |b| {
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            x[0] = f64::from(k % 7) * 0.1;
            s.set_free(black_box(&x)).expect("set_free");
            s.set_time(0.0, 2.0 + f64::from(k % 5) * 0.1)
                .expect("set_time");
            grid.evaluate(&s, &mut out).expect("evaluate");
            black_box(out.accelerations());
        })
    });
}

criterion_group!(benches, grid_eval);
criterion_main!(benches);
