//! The task file's JSON Schema (`data/schema/task.schema.json`): it is the one the types
//! generate, every shipped task satisfies it, and it refuses what the reader refuses.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn validator() -> jsonschema::Validator {
    jsonschema::validator_for(&task::schema()).expect("the generated task schema compiles")
}

fn shipped_tasks() -> Vec<(PathBuf, Value)> {
    let dir = repo().join("data/tasks");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let v = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            (p, v)
        })
        .collect()
}

/// Whether serde reads `v` as a task (the types only; values are checked later).
fn serde_accepts(v: &Value) -> bool {
    serde_json::from_value::<task::Task>(v.clone()).is_ok()
}

fn errors(validator: &jsonschema::Validator, v: &Value) -> Vec<String> {
    validator.iter_errors(v).map(|e| e.to_string()).collect()
}

#[test]
fn committed_task_schema_is_the_generated_one() {
    let file = repo().join("data/schema/task.schema.json");
    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string(&file).expect("data/schema/task.schema.json exists"),
    )
    .unwrap();
    assert!(
        committed == task::schema(),
        "data/schema/task.schema.json is stale: run `cargo xtask schema` and commit it"
    );
}

#[test]
fn every_shipped_task_satisfies_the_schema() {
    let v = validator();
    let tasks = shipped_tasks();
    assert!(
        tasks.len() >= 10,
        "expected the shipped tasks in data/tasks"
    );
    for (path, task) in &tasks {
        let e = errors(&v, task);
        assert!(e.is_empty(), "{}: {e:?}", path.display());
    }
}

/// A shipped task with `edit` applied to its JSON.
fn edited(edit: impl FnOnce(&mut serde_json::Map<String, Value>)) -> Value {
    let (_, mut t) = shipped_tasks()
        .into_iter()
        .find(|(p, _)| p.ends_with("force-constant.json"))
        .unwrap();
    edit(t.as_object_mut().unwrap());
    t
}

#[test]
fn schema_refuses_what_serde_refuses() {
    let v = validator();
    let cases = [
        (
            "a string for a count",
            edited(|t| {
                t.insert("optimizer".into(), json!({"particles": "many"}));
            }),
        ),
        (
            "an unknown top-level key",
            edited(|t| {
                t.insert("partciles".into(), json!(40));
            }),
        ),
        (
            "an unknown key in a section",
            edited(|t| {
                t.insert("limits".into(), json!({"l_mni": 0.2}));
            }),
        ),
        (
            "`$schema` (unknown, like any other key)",
            edited(|t| {
                t.insert("$schema".into(), json!("../schema/task.schema.json"));
            }),
        ),
        (
            "a pose of five numbers",
            edited(|t| {
                t.insert("start".into(), json!([1.6, 0.2, 0.6, 0.0, 0.0]));
            }),
        ),
        (
            "four penalty weights",
            edited(|t| {
                t.insert("penalty".into(), json!({"weights": [1.0, 1.0, 1.0, 1.0]}));
            }),
        ),
        (
            "a string for refine",
            edited(|t| {
                t.insert("refine".into(), json!("yes"));
            }),
        ),
        (
            "an unknown refine key",
            edited(|t| {
                t.insert("refine".into(), json!({"evaluation": 10}));
            }),
        ),
        (
            "an unknown timing",
            edited(|t| {
                t.insert("timing".into(), json!("fast"));
            }),
        ),
        (
            "a time-optimal object with a second key",
            edited(|t| {
                t.insert("timing".into(), json!({"time-optimal": {}, "uniform": {}}));
            }),
        ),
        (
            "an unknown time-optimal key",
            edited(|t| {
                t.insert("timing".into(), json!({"time-optimal": {"grids": 10}}));
            }),
        ),
        (
            "an unknown swarm_rms",
            edited(|t| {
                t.insert(
                    "timing".into(),
                    json!({"time-optimal": {"swarm_rms": "cap"}}),
                );
            }),
        ),
        (
            "no goal",
            edited(|t| {
                t.remove("goal");
            }),
        ),
    ];
    for (what, task) in &cases {
        assert!(!serde_accepts(task), "serde should refuse {what}");
        assert!(!v.is_valid(task), "the schema accepts {what}: {task}");
    }
}

#[test]
fn schema_accepts_every_form_serde_accepts() {
    let v = validator();
    let cases = [
        (
            "refine: false",
            edited(|t| {
                t.insert("refine".into(), json!(false));
            }),
        ),
        (
            "refine: true",
            edited(|t| {
                t.insert("refine".into(), json!(true));
            }),
        ),
        (
            "refine: an object",
            edited(|t| {
                t.insert(
                    "refine".into(),
                    json!({"evaluations": 10, "population": null}),
                );
            }),
        ),
        (
            "timing: uniform",
            edited(|t| {
                t.insert("timing".into(), json!("uniform"));
            }),
        ),
        (
            "timing: time-optimal",
            edited(|t| {
                t.insert("timing".into(), json!("time-optimal"));
            }),
        ),
        (
            "timing: an object",
            edited(|t| {
                t.insert(
                    "timing".into(),
                    json!({"time-optimal": {"grid": 50, "swarm_rms": "force-cap", "jerk": 100.0}}),
                );
            }),
        ),
        (
            "the old energy name",
            edited(|t| {
                t.insert("energy".into(), json!("actuator"));
            }),
        ),
        (
            "a mixed cost without lambda",
            edited(|t| {
                t.insert("cost".into(), json!({"mixed": {"mu": 0.5}}));
            }),
        ),
        (
            "a free time",
            edited(|t| {
                t.insert("time".into(), json!({"free": {"min": 1.0, "max": 2.0}}));
            }),
        ),
        (
            "optimizer keys over the defaults",
            edited(|t| {
                t.insert("optimizer".into(), json!({"particles": 3, "stall": null}));
            }),
        ),
    ];
    for (what, task) in &cases {
        assert!(serde_accepts(task), "serde should accept {what}");
        let e = errors(&v, task);
        assert!(e.is_empty(), "the schema refuses {what}: {e:?}");
    }
}
