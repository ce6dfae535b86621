//! `search.extra_sigmas`: every basin refined once per initial step, the lowest kept.

use super::*;
use crate::search::refine::tests::problem;
use crate::search::refine::tests::starts_at;
use crate::search::refine::tests::task;
use task::{SizeEstimate, Task, TaskError};

/// Two starts inside the box: its centre and a point a quarter of the way in.
fn starts(p: &Problem) -> Vec<Vec<f64>> {
    starts_at(p, &[0.5, 0.25])
}

#[test]
fn every_basin_is_refined_once_per_step_and_the_lowest_is_kept() {
    let time = r#", "cost": "time", "time": {"free": {"min": 1.0, "max": 30.0}}"#;
    let small_step = r#", "refine": {"evaluations": 200, "sigma": 0.02}"#;
    let small = problem(&format!("{time}{small_step}"));
    let wide = problem(&format!(
        r#"{time}, "refine": {{"evaluations": 200, "sigma": 0.3}}"#
    ));
    let both = problem(&format!(
        r#"{time}{small_step}, "search": {{"extra_sigmas": [0.3]}}"#
    ));
    let x0 = starts(&small);
    let (_, rs) = refine(&small, &x0).unwrap().unwrap();
    let (_, rw) = refine(&wide, &x0).unwrap().unwrap();
    let (x, rb) = refine(&both, &x0).unwrap().unwrap();
    // Construction: the two steps end apart, so a step left out changes the result.
    assert_ne!(rs.cost_after, rw.cost_after);
    // Each start once per step, in order, and each run is the single-step run, bit for
    // bit (the same seed, start and budget).
    let sigmas: Vec<f64> = rb.basins.iter().map(|b| b.sigma).collect();
    assert_eq!(sigmas, [0.02, 0.3, 0.02, 0.3]);
    for (i, b) in rb.basins.iter().enumerate() {
        let single = if i % 2 == 0 { &rs } else { &rw };
        assert_eq!(b.cost_after, single.basins[i / 2].cost_after, "run {i}");
    }
    assert_eq!(rb.evaluations, rs.evaluations + rw.evaluations);
    // The kept point is the lowest of all four runs (every one passes the dense check
    // here: no refinement was rejected).
    assert!(!rs.rejected_infeasible && !rw.rejected_infeasible && !rb.rejected_infeasible);
    assert_eq!(rb.cost_after, rs.cost_after.min(rw.cost_after));
    assert_eq!(both.evaluate(&x).pseudo_cost, rb.cost_after);
    let kept = rb.basin.expect("several runs");
    assert_eq!(rb.basins[kept].cost_after, rb.cost_after);
    // The summary names each run's step.
    let json = serde_json::to_value(&rb).unwrap();
    assert_eq!(json["basins"][1]["sigma"], 0.3);
}

#[test]
fn the_extra_steps_are_validated_by_name_and_priced_in_the_work_estimate() {
    let with = |s: &str| task(&format!(r#", "search": {{"extra_sigmas": {s}}}"#));
    for (bad, field) in [
        ("[0]", "search.extra_sigmas[0]"),
        ("[1.5]", "search.extra_sigmas[0]"),
        ("[0.1, -0.2]", "search.extra_sigmas[1]"),
        (
            "[0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]",
            "search.extra_sigmas",
        ),
    ] {
        match with(bad) {
            Err(TaskError::Invalid { field: f, .. }) => assert_eq!(f, field, "{bad}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    // Not a list: the loader's parse error names the key (as the CLI reports it).
    let text = crate::search::refine::tests::task_json(r#", "search": {"extra_sigmas": "wide"}"#);
    let e = Task::parse(&text).unwrap_err().to_string();
    assert!(e.contains("extra_sigmas"), "{e}");
    // Steps of a refinement that is off.
    match task(r#", "refine": false, "search": {"extra_sigmas": [0.1]}"#) {
        Err(TaskError::Invalid { field, problem }) => {
            assert_eq!(field, "search.extra_sigmas");
            assert!(problem.contains("off"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
    // Each step is one more refinement of every basin in the estimate.
    let e = |s: &str| SizeEstimate::of(&with(s).unwrap(), 1).evaluations;
    let (e0, e1, e2) = (e("[]"), e("[0.1]"), e("[0.1, 1]"));
    assert!(e1 > e0);
    // Relative: the estimate is a sum of products of f64.
    assert!(((e2 - e1) - (e1 - e0)).abs() <= 1e-9 * e2, "{e0} {e1} {e2}");
    // Written back only when set.
    let plain = serde_json::to_value(with("[]").unwrap()).unwrap();
    assert!(plain["search"].get("extra_sigmas").is_none());
    let set = serde_json::to_value(with("[0.1]").unwrap()).unwrap();
    assert_eq!(set["search"]["extra_sigmas"], serde_json::json!([0.1]));
}
