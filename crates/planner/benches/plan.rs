//! One full plan of the shipped minimum-force task (`data/tasks/force-constant.json`:
//! constant orientation, `t_f = 20 s`) with the planner's defaults (80 particles × 174
//! iterations with the stagnation stop, multi-basin refinement, constraint-point rounds,
//! dense check), and how its wall time grows with the number of control points and the
//! Simpson resolution; one evaluation of the default problem, and one of the shipped
//! time-optimal task.
//!
//! ```text
//! cargo bench -p stewart-planner --bench plan
//! ```
//! (The group was named `plan_force_constant_40x350` while the default swarm was the
//! chapter's 40 × 350; docs/log/planner.md's older rows use that name.)
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use planner::{Problem, Task};

/// The problem of the shipped task `data/tasks/NAME.json`, after `edit`.
fn shipped(name: &str, edit: impl FnOnce(&mut Task)) -> Problem {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/tasks/{name}.json"));
    let mut task = Task::from_file(&path).expect("shipped task");
    edit(&mut task);
    let robot = dynamics::Robot::from_file(&task.robot).expect("shipped robot");
    Problem::new(task, robot).expect("valid task")
}

fn problem(control_points: usize, simpson_intervals: usize) -> Problem {
    shipped("force-constant", |task| {
        task.control_points = control_points;
        task.resolution.simpson_intervals = simpson_intervals;
    })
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
    // The shipped time-optimal task (10 control points, the swarm's timing grid of 150
    // intervals: a path point's three inverse dynamics at each grid point, then TOPP-RA)
    // at the free control points of its seed-3 plan (`stewart plan
    // data/tasks/time-optimal.json --seed 3`, summary.json), a feasible path.
    let p = shipped("time-optimal", |_| {});
    let x = [
        1.3491509536982953,
        0.38270793390554136,
        0.6322439635341426,
        1.204897755735221,
        0.32575321562205495,
        0.6483637730022304,
        0.9839353253209492,
        0.2475548597666103,
        0.7279388728923891,
        0.8620485433683918,
        0.22091882369972127,
        0.48056617721791905,
        2.129365916134905,
    ];
    assert_eq!(
        p.evaluate(&x).penalty,
        0.0,
        "the fixture is a feasible path"
    );
    c.bench_function("evaluate_one_decision_time_optimal", |b| {
        b.iter(|| black_box(p.evaluate(black_box(&x))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
