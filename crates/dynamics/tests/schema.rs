//! The robot file's JSON Schema (`data/schema/robot.schema.json`): it is the one the
//! types generate, every shipped robot satisfies it, and it refuses what the reader
//! refuses.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn validator() -> jsonschema::Validator {
    jsonschema::validator_for(&dynamics::robot_schema()).expect("the robot schema compiles")
}

fn shipped_robots() -> Vec<(PathBuf, Value)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join("data/robots"))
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

fn serde_accepts(v: &Value) -> bool {
    serde_json::from_value::<dynamics::RobotSpec>(v.clone()).is_ok()
}

#[test]
fn committed_robot_schema_is_the_generated_one() {
    let file = repo().join("data/schema/robot.schema.json");
    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string(&file).expect("data/schema/robot.schema.json exists"),
    )
    .unwrap();
    assert!(
        committed == dynamics::robot_schema(),
        "data/schema/robot.schema.json is stale: run `cargo xtask schema` and commit it"
    );
}

#[test]
fn every_shipped_robot_satisfies_the_schema() {
    let v = validator();
    let robots = shipped_robots();
    assert!(
        robots.len() >= 3,
        "expected the shipped robots in data/robots"
    );
    for (path, robot) in &robots {
        let e: Vec<String> = v.iter_errors(robot).map(|e| e.to_string()).collect();
        assert!(e.is_empty(), "{}: {e:?}", path.display());
    }
}

/// The hexapod with `edit` applied to its JSON.
fn edited(edit: impl FnOnce(&mut Value)) -> Value {
    let (_, mut r) = shipped_robots()
        .into_iter()
        .find(|(p, _)| p.ends_with("hexapod.json"))
        .unwrap();
    edit(&mut r);
    r
}

#[test]
fn schema_refuses_what_serde_refuses() {
    let v = validator();
    let cases = [
        (
            "an unknown top-level key",
            edited(|r| r["gravitation"] = json!([0, 0, -9.81])),
        ),
        (
            "a string mass",
            edited(|r| r["platform"]["mass"] = json!("heavy")),
        ),
        (
            "gravity of two numbers",
            edited(|r| r["gravity"] = json!([0.0, -9.81])),
        ),
        (
            "a point of two numbers",
            edited(|r| r["base_points"][0] = json!([1.0, 2.0])),
        ),
        (
            "an inertia of two numbers",
            edited(|r| r["platform"]["inertia"] = json!([1.0, 2.0])),
        ),
        (
            "a 2×3 inertia",
            edited(|r| {
                r["platform"]["inertia"] = json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
            }),
        ),
        (
            "an unknown leg key",
            edited(|r| r["legs"][0]["lower"]["mas"] = json!(1.0)),
        ),
        (
            "an unknown actuator key",
            edited(|r| r["actuator"] = json!({"gear": 3.0})),
        ),
        (
            "an unknown leg spin",
            edited(|r| r["leg_spin"] = json!("free")),
        ),
    ];
    for (what, robot) in &cases {
        assert!(!serde_accepts(robot), "serde should refuse {what}");
        assert!(!v.is_valid(robot), "the schema accepts {what}");
    }
}

#[test]
fn schema_accepts_both_inertia_shapes() {
    let v = validator();
    for inertia in [
        json!([1.0, 2.0, 3.0]),
        json!([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3]]),
    ] {
        let robot = edited(|r| r["platform"]["inertia"] = inertia.clone());
        assert!(serde_accepts(&robot), "serde should accept {inertia}");
        assert!(
            v.is_valid(&robot),
            "the schema refuses the inertia {inertia}"
        );
    }
}
