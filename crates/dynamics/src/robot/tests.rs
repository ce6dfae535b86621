use super::*;

const PRINTED: &str = include_str!("../../../../data/robots/chapter-as-printed.json");

fn spec() -> RobotSpec {
    serde_json::from_str(PRINTED).unwrap()
}

#[test]
fn printed_robot_loads_with_parallel_axis_inertias() {
    let r = Robot::from_json_str(PRINTED).unwrap();
    assert_eq!(r.platform_mass(), 32.0);
    assert_eq!(r.gravity(), &Vector3::new(0.0, 0.0, -9.81));
    // I = cI + m (|d|² 1 − d dᵀ): Ixx = 0.001 + 2·(0.001² + 0.001²).
    let i = &r.legs()[0].lower.inertia_origin;
    assert!((i[(0, 0)] - (0.001 + 2.0 * 2e-6)).abs() < 1e-15);
    assert!((i[(0, 1)] - (-2.0 * 0.05 * 0.001)).abs() < 1e-15);
}

#[test]
fn each_validation_rule_names_its_field() {
    type Mutation = Box<dyn Fn(&mut RobotSpec)>;
    let cases: Vec<(Mutation, &str)> = vec![
        (Box::new(|s| s.platform.mass = 0.0), "platform.mass"),
        (
            Box::new(|s| s.legs[3].upper.mass = -1.0),
            "legs[3].upper.mass",
        ),
        (
            Box::new(|s| s.legs[2].lower.com[1] = f64::NAN),
            "legs[2].lower.com[1]",
        ),
        (
            Box::new(|s| s.base_points[4][2] = f64::INFINITY),
            "base_points[4][2]",
        ),
        (
            Box::new(|s| s.platform_points[5] = s.platform_points[0]),
            "platform_points: points 1 and 6",
        ),
        (
            Box::new(|s| {
                s.base_points.pop();
            }),
            "base_points: expected 6",
        ),
        (
            Box::new(|s| {
                s.legs.pop();
            }),
            "legs: expected 6",
        ),
        (
            Box::new(|s| s.legs[0].upper.length = 0.0),
            "legs[0].upper.length",
        ),
        (
            Box::new(|s| s.platform.inertia = InertiaSpec::Diagonal([2.0, -1.0, 4.0])),
            "platform.inertia",
        ),
        (
            Box::new(|s| {
                s.legs[1].lower.inertia =
                    InertiaSpec::Full([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
            }),
            "legs[1].lower.inertia: inertia must be symmetric positive definite (not symmetric)",
        ),
        (Box::new(|s| s.gravity[0] = f64::NAN), "gravity[0]"),
    ];
    for (mutate, expected) in cases {
        let mut s = spec();
        mutate(&mut s);
        let err = Robot::new(s).expect_err(expected).to_string();
        assert!(
            err.contains(expected),
            "error `{err}` should mention `{expected}`"
        );
    }
}

#[test]
fn unknown_and_missing_keys_are_rejected() {
    let with_typo = PRINTED.replacen("\"gravity\"", "\"gravty\"", 1);
    let err = Robot::from_json_str(&with_typo).unwrap_err().to_string();
    assert!(err.contains("gravty"), "{err}");
    let v: serde_json::Value = serde_json::from_str(PRINTED).unwrap();
    let mut obj = v.as_object().unwrap().clone();
    obj.remove("platform");
    let err = Robot::from_json_str(&serde_json::to_string(&obj).unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing field `platform`"), "{err}");
    let err = Robot::from_file("/nonexistent/robot.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("/nonexistent/robot.json"), "{err}");
}
