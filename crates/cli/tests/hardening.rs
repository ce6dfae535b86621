//! The task, robot and trajectory readers fed mutated and random input: every outcome is
//! a value or a clean error, never a panic or an abort (a huge allocation would abort
//! the test process). Case counts are modest to keep the suite fast.

use std::path::Path;

use dynamics::Robot;
use proptest::prelude::*;
use serde_json::{Value, json};

mod common;
use common::root;

fn shipped(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap()
}

/// Values that break things: huge, tiny, negative, wrong type, wrong shape, "NaN".
fn nasty() -> Vec<Value> {
    vec![
        json!(1e308),
        json!(-1e308),
        json!(1e-300),
        json!(-1.0),
        json!(0),
        json!(2_000_000_000u64),
        json!(1_000_000_000_000u64),
        json!(u64::MAX),
        json!("NaN"),
        json!("inf"),
        json!(null),
        json!(true),
        json!([]),
        json!([1, 2, 3, 4, 5, 6, 7]),
        json!([[1, 0], [0, 1]]),
        json!({"fixed": 1e-300}),
        json!({}),
    ]
}

/// Every place in a JSON document, as a path of keys and indices.
fn places(v: &Value, here: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, child) in m {
                here.push(json!(k));
                places(child, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                here.push(json!(i));
                places(child, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

/// Replace (or, when `delete`, remove) the value at `path`.
fn mutate(doc: &mut Value, path: &[Value], new: Value, delete: bool) {
    let Some((last, parents)) = path.split_last() else {
        *doc = new;
        return;
    };
    let mut v = doc;
    for p in parents {
        v = match p {
            Value::String(k) => &mut v[k.as_str()],
            _ => &mut v[p.as_u64().unwrap() as usize],
        };
    }
    match (v, last) {
        (Value::Object(m), Value::String(k)) if delete => {
            m.remove(k);
        }
        (Value::Array(a), Value::Number(i)) if delete => {
            a.remove(i.as_u64().unwrap() as usize);
        }
        (v, Value::String(k)) => v[k.as_str()] = new,
        (v, i) => v[i.as_u64().unwrap() as usize] = new,
    }
}

/// A mutated document: a value replaced or deleted at a random place.
fn mutated(text: &str) -> impl Strategy<Value = String> {
    let doc: Value = serde_json::from_str(text).unwrap();
    let mut all = Vec::new();
    places(&doc, &mut Vec::new(), &mut all);
    let n_values = nasty().len();
    (0..all.len(), 0..n_values, any::<bool>()).prop_map(move |(p, k, delete)| {
        let mut d = doc.clone();
        mutate(&mut d, &all[p], nasty()[k].clone(), delete);
        d.to_string()
    })
}

/// Text damaged at the byte level: truncated, or random bytes spliced in.
fn damaged(text: &str) -> impl Strategy<Value = Vec<u8>> {
    let bytes = text.as_bytes().to_vec();
    let n = bytes.len();
    (
        0..n,
        prop::collection::vec(any::<u8>(), 0..16),
        any::<bool>(),
    )
        .prop_map(move |(at, junk, truncate)| {
            let mut b = bytes.clone();
            if truncate {
                b.truncate(at);
            } else {
                b.splice(at..at, junk);
            }
            b
        })
}

/// A task with one size field set to a large value (the shipped task leaves most of
/// them at their defaults, so plain mutation would not reach them).
fn oversized(text: &str) -> impl Strategy<Value = String> {
    let doc: Value = serde_json::from_str(text).unwrap();
    let fields: [&[&str]; 5] = [
        &["control_points"],
        &["resolution", "simpson_intervals"],
        &["resolution", "check_samples"],
        &["optimizer", "particles"],
        &["optimizer", "max_iterations"],
    ];
    (0..fields.len(), 1u32..13).prop_map(move |(f, exponent)| {
        let mut d = doc.clone();
        let path = fields[f];
        let mut v = &mut d;
        for k in &path[..path.len() - 1] {
            if v.get(*k).is_none() {
                v[*k] = json!({});
            }
            v = &mut v[*k];
        }
        // Even Simpson intervals so that only the size can be wrong.
        v[path[path.len() - 1]] = json!(2 * 10u64.pow(exponent));
        d.to_string()
    })
}

fn robot_outcome(text: &str) {
    if let Err(e) = Robot::from_json_str(text) {
        assert!(!e.to_string().is_empty());
    }
}

/// Load a task through the planner as `stewart plan` does, and evaluate one path.
fn task_outcome(dir: &Path, text: &[u8]) {
    let path = dir.join("task.json");
    std::fs::write(&path, text).unwrap();
    match planner::load(&path) {
        Ok(problem) => {
            let e = problem.evaluate(&problem.straight_line_guess());
            assert!(!e.pseudo_cost.is_nan());
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

fn task_text() -> String {
    let mut t: Value = serde_json::from_str(&shipped("data/tasks/force-constant.json")).unwrap();
    t["robot"] = json!(
        root()
            .join("data/robots/chapter.json")
            .display()
            .to_string()
    );
    t.to_string()
}

fn csv_text() -> String {
    let mut text = planner::trajectory::INPUT_COLUMNS.join(",") + "\n";
    for k in 0..4 {
        text += &format!(
            "{},1.2,0.15,0.5,0.05,-0.05,0.1,0.01,0,0,0,0,0,0,0.02,0,0,0,0\n",
            k as f64 * 0.1
        );
    }
    text
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn mutated_robot_files_load_or_fail_cleanly(text in mutated(&shipped("data/robots/chapter.json"))) {
        robot_outcome(&text);
    }

    #[test]
    fn damaged_robot_files_load_or_fail_cleanly(bytes in damaged(&shipped("data/robots/chapter-as-printed.json"))) {
        robot_outcome(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_task_files_load_or_fail_cleanly(text in mutated(&task_text())) {
        let dir = tempfile::tempdir().unwrap();
        task_outcome(dir.path(), text.as_bytes());
    }

    #[test]
    fn oversized_tasks_are_refused_or_fit(text in oversized(&task_text())) {
        let dir = tempfile::tempdir().unwrap();
        task_outcome(dir.path(), text.as_bytes());
    }

    #[test]
    fn damaged_task_files_load_or_fail_cleanly(bytes in damaged(&task_text())) {
        let dir = tempfile::tempdir().unwrap();
        task_outcome(dir.path(), &bytes);
    }

    #[test]
    fn damaged_and_random_csv_reads_or_fails_cleanly(
        bytes in damaged(&csv_text()),
        random in prop::collection::vec(any::<u8>(), 0..200),
        cell in prop::sample::select(vec!["1e308", "-1e308", "1e-320", "NaN", "inf", "", "x", "1e400"]),
        at in 0usize..19,
    ) {
        let robot = Robot::from_json_str(&shipped("data/robots/chapter.json")).unwrap();
        // A cell of row 2 replaced by a nasty value.
        let text = csv_text();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<&str> = lines[2].split(',').collect();
        cells[at] = cell;
        lines[2] = cells.join(",");
        let nasty_cell = lines.join("\n");
        for input in [bytes, random, nasty_cell.into_bytes()] {
            let mut out = Vec::new();
            if let Err(e) = planner::trajectory::evaluate_stream(&robot, input.as_slice(), &mut out) {
                prop_assert!(!e.to_string().is_empty());
            }
            if let Err(e) = planner::trajectory::read_trajectory(input.as_slice()) {
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }
}
