//! Settings and bounds as the planner's task file will carry them.

use pso::{Bounds, Settings, Topology, Variant, VelocityClamp};

#[test]
fn default_matches_the_chapter() {
    let s = Settings::default();
    assert_eq!(s.particles, 40);
    assert_eq!(s.max_iterations, 350);
    assert_eq!(s.variant, Variant::Chapter);
    assert_eq!(s.variant.coefficients(), (0.0, 1.5, 1.5));
    assert_eq!(s.velocity_clamp, VelocityClamp::Absolute(0.8));
    assert_eq!(s.topology, Topology::Global);
    assert_eq!(s.chapter_stop, None);
}

#[test]
fn round_trip_and_partial_files() {
    let s = Settings {
        variant: Variant::Spso2011,
        topology: Topology::Ring { neighbours: 2 },
        velocity_clamp: VelocityClamp::RangeFraction(0.1),
        seed: 9,
        ..Settings::default()
    };
    let json = serde_json::to_string(&s).unwrap();
    assert_eq!(serde_json::from_str::<Settings>(&json).unwrap(), s);

    let partial: Settings = serde_json::from_str(
        r#"{"particles": 12, "variant": "spso2011", "topology": {"ring": {"neighbours": 1}}}"#,
    )
    .unwrap();
    assert_eq!(partial.particles, 12);
    assert_eq!(partial.variant, Variant::Spso2011);
    assert_eq!(partial.max_iterations, 350);
    assert_eq!(
        serde_json::from_str::<Settings>("{}").unwrap(),
        Settings::default()
    );
}

#[test]
fn unknown_fields_are_errors() {
    let e = serde_json::from_str::<Settings>(r#"{"particels": 12}"#).unwrap_err();
    assert!(e.to_string().contains("particels"), "{e}");
    let e = serde_json::from_str::<Settings>(
        r#"{"stall": {"iterations": 3, "tolerance": 0.1, "x": 1}}"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains('x'), "{e}");
}

#[test]
fn bounds_deserialisation_validates() {
    let b: Bounds = serde_json::from_str(r#"{"lower": [0, -1], "upper": [1, 1]}"#).unwrap();
    assert_eq!(b.dim(), 2);
    assert_eq!(
        serde_json::from_str::<Bounds>(&serde_json::to_string(&b).unwrap()).unwrap(),
        b
    );
    let e = serde_json::from_str::<Bounds>(r#"{"lower": [2], "upper": [1]}"#).unwrap_err();
    assert!(e.to_string().contains("lower < upper"), "{e}");
}
