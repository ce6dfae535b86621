//! One full plan of the shipped minimum-force task (`data/tasks/force-constant.json`:
//! constant orientation, `t_f = 20 s`) with the planner's defaults (80 particles × 174
//! iterations with the stagnation stop, multi-basin refinement, constraint-point rounds,
//! dense check), and how its wall time grows with the number of control points and the
//! Simpson resolution.
//!
//! ```text
//! cargo bench -p stewart-planner --bench plan
//! ```
//! (The group was named `plan_force_constant_40x350` while the default swarm was the
//! chapter's 40 × 350; docs/planner.md's older rows use that name.)
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::{Problem, Task};

fn problem(control_points: usize, simpson_intervals: usize) -> Problem {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/tasks/force-constant.json");
    let mut task = Task::from_file(&path).expect("shipped task");
    task.control_points = control_points;
    task.resolution.simpson_intervals = simpson_intervals;
    let robot = dynamics::Robot::from_file(&task.robot).expect("shipped robot");
    Problem::new(task, robot).expect("valid task")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan_force_constant_default");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for (cp, si) in [(8, 8), (10, 8), (14, 8), (8, 4), (8, 16)] {
        let p = problem(cp, si);
        g.bench_function(format!("control_points_{cp}_simpson_{si}"), |b| {
            b.iter(|| black_box(planner::plan(&p, |_| {}).expect("plan")))
        });
    }
    g.finish();
    let p = problem(8, 8);
    let x = p.straight_line_guess();
    c.bench_function("evaluate_one_decision_8cp_simpson8", |b| {
        b.iter(|| black_box(p.evaluate(black_box(&x))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
