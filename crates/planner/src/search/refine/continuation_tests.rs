//! `search.continuation`: the basins refined on a relaxed force limit, the lowest of them
//! refined again on the task itself, the lowest of all kept.

use super::*;
use crate::search::refine::tests::problem;
use crate::search::refine::tests::starts_at;
use crate::search::refine::tests::task;
use task::{
    DEFAULT_CONTINUATION_RUNS, DEFAULT_CONTINUATION_SIGMA, DEFAULT_REFINE_EVALUATIONS,
    SizeEstimate, Task, TaskError,
};

/// Three starts inside the box.
fn starts(p: &Problem) -> Vec<Vec<f64>> {
    starts_at(p, &[0.5, 0.25, 0.7])
}

/// The time cost with `f_max` 1600 N (the ends need 1503 N at rest): the force limit
/// binds the travel time, so relaxing it changes what the refinement finds.
const TIME: &str = r#", "cost": "time", "time": {"free": {"min": 1.0, "max": 30.0}},
    "limits": {"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0, "f_max": 1600.0},
    "refine": {"evaluations": 200, "sigma": 0.05}, "search": {"extra_sigmas": [0.2]"#;

#[test]
fn the_first_runs_price_the_relaxed_limit_and_the_lowest_are_refined_again() {
    let plain = problem(&format!("{TIME}}}"));
    let cont = problem(&format!(
        r#"{TIME}, "continuation": {{"f_max_factor": 2.0, "runs": 2, "evaluations": 150}}}}"#
    ));
    let relaxed = problem(&format!("{TIME}}}").replace("1600.0", "3200.0"));
    let x0 = starts(&plain);
    let (_, rp) = refine(&plain, &x0).unwrap().unwrap();
    let (_, rr) = refine(&relaxed, &x0).unwrap().unwrap();
    let (x, rc) = refine(&cont, &x0).unwrap().unwrap();
    // 3 starts × 2 steps first, then 2 second runs.
    assert_eq!(rc.basins.len(), 8);
    let (first, second) = rc.basins.split_at(6);
    for (i, b) in first.iter().enumerate() {
        // Each first run is the run of the task with f_max doubled, bit for bit.
        assert_eq!(b.relaxed_cost, Some(rr.basins[i].cost_after), "run {i}");
        assert_eq!(b.continued_from, None);
        // Priced again on the task itself: never below the relaxed price (a looser
        // limit only lowers penalties and times).
        assert!(b.cost_after >= rr.basins[i].cost_after, "run {i}");
    }
    // Construction: the relaxed limit changes what the runs find.
    assert!(
        (0..6).any(|i| rr.basins[i].cost_after != rp.basins[i].cost_after),
        "f_max does not bind"
    );
    // The second runs start from the two lowest relaxed points, lowest first.
    let relaxed_costs: Vec<f64> = first.iter().map(|b| b.relaxed_cost.unwrap()).collect();
    let want = continuation::lowest(&relaxed_costs, 2);
    let from: Vec<usize> = second.iter().map(|b| b.continued_from.unwrap()).collect();
    assert_eq!(from, want);
    for b in second {
        assert_eq!(b.sigma, DEFAULT_CONTINUATION_SIGMA);
        assert_eq!(b.relaxed_cost, None);
        // A run starts from its point priced on the task itself, and never ends above it.
        let start = &first[b.continued_from.unwrap()];
        assert_eq!(b.cost_before, start.cost_after);
        assert!(b.cost_after <= b.cost_before);
        assert!(b.evaluations <= 150);
    }
    // The kept point is the lowest of all eight on the task itself (none is rejected
    // here), and its price is the task's.
    assert!(!rc.rejected_infeasible);
    let lowest = rc
        .basins
        .iter()
        .map(|b| b.cost_after)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(rc.cost_after, lowest);
    assert_eq!(cont.evaluate(&x).pseudo_cost, rc.cost_after);
    assert_eq!(rc.basins[rc.basin.unwrap()].cost_after, rc.cost_after);
    // The evaluations: every run, plus the three starts and six end points priced again.
    let runs: u64 = rc.basins.iter().map(|b| b.evaluations).sum();
    assert_eq!(rc.evaluations, runs + 3 + 6);
    // The summary names both kinds of run.
    let json = serde_json::to_value(&rc).unwrap();
    assert_eq!(json["basins"][0]["relaxed_cost"], rr.basins[0].cost_after);
    assert!(json["basins"][7]["continued_from"].is_u64());
    assert!(json["basins"][0].get("continued_from").is_none());
    // Without the option the summary has neither field.
    let json = serde_json::to_value(&rp).unwrap();
    assert!(json["basins"][0].get("relaxed_cost").is_none());
}

#[test]
fn the_continuation_is_validated_by_name_and_priced_in_the_work_estimate() {
    let with = |c: &str| task(&format!(r#", "search": {{"continuation": {c}}}"#));
    for (bad, field) in [
        (
            r#"{"f_max_factor": 1.0}"#,
            "search.continuation.f_max_factor",
        ),
        (
            r#"{"f_max_factor": 11}"#,
            "search.continuation.f_max_factor",
        ),
        (
            r#"{"f_max_factor": 1.2, "runs": 0}"#,
            "search.continuation.runs",
        ),
        (
            r#"{"f_max_factor": 1.2, "runs": 65}"#,
            "search.continuation.runs",
        ),
        (
            r#"{"f_max_factor": 1.2, "evaluations": 0}"#,
            "search.continuation.evaluations",
        ),
        (
            r#"{"f_max_factor": 1.2, "sigma": 0}"#,
            "search.continuation.sigma",
        ),
        (
            r#"{"f_max_factor": 1.2, "sigma": 1.5}"#,
            "search.continuation.sigma",
        ),
        (
            r#"{"f_max_factor": 1.2, "swarm_f_max_factor": 1}"#,
            "search.continuation.swarm_f_max_factor",
        ),
        (
            r#"{"f_max_factor": 1.2, "swarm_f_max_factor": 10.5}"#,
            "search.continuation.swarm_f_max_factor",
        ),
    ] {
        match with(bad) {
            Err(TaskError::Invalid { field: f, .. }) => assert_eq!(f, field, "{bad}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    // A missing factor or an unknown key: the loader's parse error names it.
    for (bad, key) in [
        (r#"{"runs": 2}"#, "f_max_factor"),
        (r#"{"f_max_factor": 1.2, "step": 1}"#, "step"),
    ] {
        let text = crate::search::refine::tests::task_json(&format!(
            r#", "search": {{"continuation": {bad}}}"#
        ));
        let e = Task::parse(&text).unwrap_err().to_string();
        assert!(e.contains(key), "{bad}: {e}");
    }
    // A stage of a refinement that is off.
    match task(r#", "refine": false, "search": {"continuation": {"f_max_factor": 1.2}}"#) {
        Err(TaskError::Invalid { field, problem }) => {
            assert_eq!(field, "search.continuation");
            assert!(problem.contains("off"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
    // Defaults, and written back only when set.
    let t = with(r#"{"f_max_factor": 1.2}"#).unwrap();
    let c = t.search.continuation.clone().unwrap();
    assert_eq!(
        (c.runs, c.evaluations, c.sigma, c.swarm_f_max_factor),
        (
            DEFAULT_CONTINUATION_RUNS,
            None,
            DEFAULT_CONTINUATION_SIGMA,
            None
        )
    );
    let json = serde_json::to_value(&t).unwrap();
    assert_eq!(json["search"]["continuation"]["f_max_factor"], 1.2);
    assert!(
        json["search"]["continuation"]
            .get("swarm_f_max_factor")
            .is_none()
    );
    let swarms = with(r#"{"f_max_factor": 1.2, "swarm_f_max_factor": 1.6}"#).unwrap();
    let json = serde_json::to_value(&swarms).unwrap();
    assert_eq!(json["search"]["continuation"]["swarm_f_max_factor"], 1.6);
    let plain = task("").unwrap();
    assert!(
        serde_json::to_value(&plain).unwrap()["search"]
            .get("continuation")
            .is_none()
    );
    // The second runs are in the estimate, as node evaluations: `runs` × their
    // evaluations (the refinement's by default) more than without, so 3 × 1000 is a
    // quarter of the default's 4 × 3000.
    let e = |t: &Task| SizeEstimate::of(t, 1).evaluations;
    let runs3 = with(r#"{"f_max_factor": 1.2, "runs": 3, "evaluations": 1000}"#).unwrap();
    let (d3, d) = (e(&runs3) - e(&plain), e(&t) - e(&plain));
    let per_run = DEFAULT_REFINE_EVALUATIONS as f64 * DEFAULT_CONTINUATION_RUNS as f64;
    assert!(d > 0.0);
    // Relative: the estimate is a sum of products of f64.
    assert!((d3 / d - 3000.0 / per_run).abs() <= 1e-9, "{d3} {d}");
}
