//! The physical sanity checks of a robot file's [`RobotSpec`], on top of the structural
//! ones in `robot.rs`: magnitudes a real machine can have and inertias a rigid body can
//! have.
//!
//! Bounds (documented in the README): masses in `[MIN_MASS, MAX_MASS]`, coordinates and
//! lengths within `MAX_ABS_COORDINATE` m, principal moments of inertia at most
//! `MAX_INERTIA` and satisfying the triangle inequality, `|g| <= MAX_GRAVITY`. Within
//! them no product the model forms comes near `f64` overflow.
//!
//! Architecture Invariant: validation checks a spec and knows nothing of the resolved
//! robot; it imports only `error` and `spec` (`robot.rs` calls it).

use nalgebra::Vector3;

use crate::error::RobotError;
use crate::spec::{InertiaSpec, RobotSpec};

/// Smallest mass accepted, kg (a milligram: a body lighter than that is a typo).
pub const MIN_MASS: f64 = 1e-6;
/// Largest mass accepted, kg (a thousand tonnes; motion platforms carry tens).
pub const MAX_MASS: f64 = 1e6;
/// Largest coordinate, offset or length accepted, m.
pub const MAX_ABS_COORDINATE: f64 = 1e3;
/// Largest principal moment of inertia accepted, kg·m².
pub const MAX_INERTIA: f64 = 1e8;
/// Largest gravity accepted, m/s² (about 100 g).
pub const MAX_GRAVITY: f64 = 1e3;

fn out_of_range(field: &str, problem: String) -> RobotError {
    RobotError::OutOfRange {
        field: field.to_string(),
        problem,
    }
}

fn check_mass(field: &str, m: f64) -> Result<(), RobotError> {
    if !(MIN_MASS..=MAX_MASS).contains(&m) {
        return Err(out_of_range(
            field,
            format!("{m:e} kg is outside the accepted [{MIN_MASS:e}, {MAX_MASS:e}] kg"),
        ));
    }
    Ok(())
}

fn check_coordinates(field: &str, values: &[f64]) -> Result<(), RobotError> {
    for (k, v) in values.iter().enumerate() {
        if v.abs() > MAX_ABS_COORDINATE {
            let field = if values.len() > 1 {
                format!("{field}[{k}]")
            } else {
                field.to_string()
            };
            return Err(out_of_range(
                &field,
                format!("{v:e} m is beyond the accepted ±{MAX_ABS_COORDINATE:e} m"),
            ));
        }
    }
    Ok(())
}

/// Principal moments of a (symmetric positive definite, already checked) inertia: at
/// most [`MAX_INERTIA`] and each at most the sum of the other two, which every rigid body
/// satisfies (`I_z = ∫(x² + y²) dm <= ∫(y² + z²) dm + ∫(x² + z²) dm`).
fn check_inertia(field: &str, spec: &InertiaSpec) -> Result<(), RobotError> {
    let mut e: Vec<f64> = spec
        .matrix()
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    e.sort_by(f64::total_cmp);
    if e[2] > MAX_INERTIA {
        return Err(out_of_range(
            field,
            format!(
                "principal moment {:e} kg·m² is beyond the accepted {MAX_INERTIA:e}",
                e[2]
            ),
        ));
    }
    // Relative 1e-9: round-off of the eigenvalues and of printed values, so that a flat
    // plate (I1 + I2 = I3 exactly, like the chapter's platform [2, 2, 4]) passes.
    if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
        return Err(RobotError::Inertia {
            field: field.to_string(),
            reason: format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality \
                 I1 + I2 >= I3 that every rigid body satisfies",
                e[0], e[1], e[2]
            ),
        });
    }
    Ok(())
}

/// Magnitudes and inertias of a robot whose numbers are already finite and positive
/// where they must be.
pub(crate) fn check_physical(spec: &RobotSpec) -> Result<(), RobotError> {
    for (name, pts) in [
        ("base_points", &spec.base_points),
        ("platform_points", &spec.platform_points),
    ] {
        for (i, p) in pts.iter().enumerate() {
            check_coordinates(&format!("{name}[{i}]"), p)?;
        }
    }
    check_mass("platform.mass", spec.platform.mass)?;
    check_inertia("platform.inertia", &spec.platform.inertia)?;
    for (i, leg) in spec.legs.iter().enumerate() {
        let f = |s: &str| format!("legs[{i}].{s}");
        check_mass(&f("lower.mass"), leg.lower.mass)?;
        check_coordinates(&f("lower.com"), &leg.lower.com)?;
        check_inertia(&f("lower.inertia"), &leg.lower.inertia)?;
        check_mass(&f("upper.mass"), leg.upper.mass)?;
        check_coordinates(&f("upper.com"), &leg.upper.com)?;
        check_inertia(&f("upper.inertia"), &leg.upper.inertia)?;
        check_coordinates(&f("upper.length"), &[leg.upper.length])?;
    }
    // Scaled so that the norm of a huge vector does not itself overflow.
    let g = Vector3::from(spec.gravity);
    let scale = g.amax().max(f64::MIN_POSITIVE);
    let g = (g / scale).norm() * scale;
    if g > MAX_GRAVITY {
        return Err(out_of_range(
            "gravity",
            format!("|g| = {g:e} m/s² is beyond the accepted {MAX_GRAVITY:e} m/s²"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector6;

    use crate::Robot;
    use crate::error::DynamicsError;

    const PRINTED: &str = include_str!("../../../data/robots/chapter-as-printed.json");

    fn with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
        let mut v: serde_json::Value = serde_json::from_str(PRINTED).unwrap();
        edit(&mut v);
        v.to_string()
    }

    fn err(text: &str) -> String {
        Robot::from_json_str(text).unwrap_err().to_string()
    }

    #[test]
    fn impossible_inertias_are_refused() {
        let e = err(&with(|v| {
            v["platform"]["inertia"] = serde_json::json!([1, 1, 3])
        }));
        assert!(
            e.contains("platform.inertia") && e.contains("triangle inequality"),
            "{e}"
        );
        // The same moments written as a full matrix.
        let m = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
        let e = err(&with(|v| {
            v["legs"][2]["upper"]["inertia"] = serde_json::json!(m)
        }));
        assert!(
            e.contains("legs[2].upper.inertia") && e.contains("triangle"),
            "{e}"
        );
        // A full matrix is judged by its eigenvalues: 0.5, 1.5, 2.9, and 0.5 + 1.5 < 2.9
        // although every diagonal entry pair (1 + 1 < 2.9 fails too; 1 + 2.9 > 1) mixes.
        let rotated = [[1.0, 0.5, 0.0], [0.5, 1.0, 0.0], [0.0, 0.0, 2.9]];
        let e = err(&with(|v| {
            v["legs"][0]["lower"]["inertia"] = serde_json::json!(rotated)
        }));
        assert!(
            e.contains("legs[0].lower.inertia") && e.contains("triangle"),
            "{e}"
        );
        // The chapter's flat platform [2, 2, 4] meets the inequality with equality.
        Robot::from_json_str(PRINTED).unwrap();
    }

    #[test]
    fn absurd_magnitudes_are_refused_with_the_bound() {
        let cases: Vec<(String, &str)> = vec![
            (
                with(|v| v["platform"]["mass"] = 1e300.into()),
                "platform.mass: 1e300 kg is outside",
            ),
            (
                with(|v| v["platform"]["mass"] = 1e-9.into()),
                "platform.mass",
            ),
            (
                with(|v| v["legs"][1]["lower"]["mass"] = 2e6.into()),
                "legs[1].lower.mass",
            ),
            (
                with(|v| v["gravity"] = serde_json::json!([0, 0, -1e308])),
                "gravity: |g| = 1e308",
            ),
            (
                with(|v| v["base_points"][3][0] = 5e3.into()),
                "base_points[3][0]: 5e3 m",
            ),
            (
                with(|v| v["legs"][4]["upper"]["length"] = 1e9.into()),
                "legs[4].upper.length",
            ),
            (
                with(|v| v["platform"]["inertia"] = serde_json::json!([1e9, 1e9, 1e9])),
                "platform.inertia: principal moment 1e9",
            ),
        ];
        for (text, expected) in cases {
            let e = err(&text);
            assert!(e.contains(expected), "`{e}` should contain `{expected}`");
        }
    }

    #[test]
    fn wrong_shapes_say_what_was_expected_and_where() {
        let e = err(&with(|v| {
            v["platform"]["inertia"] = serde_json::json!([[1, 0], [0, 1]])
        }));
        assert!(
            e.contains("`platform.inertia`") && e.contains("got a 2×2 matrix"),
            "{e}"
        );
        assert!(!e.contains("untagged"), "{e}");
        let e = err(&with(|v| {
            v["gravity"] = serde_json::json!([0, 0, -9.81, 0])
        }));
        assert!(
            e.contains("`gravity`") && e.contains("expected 3 numbers, got 4"),
            "{e}"
        );
        let e = err(&with(|v| v["base_points"][2] = serde_json::json!([1, 2])));
        assert!(
            e.contains("`base_points`") && e.contains("point [2]"),
            "{e}"
        );
        let e = err(&with(|v| {
            v["legs"][5]["lower"]["com"] = serde_json::json!([1, 2, 3, 4])
        }));
        assert!(e.contains("`legs[5].lower.com`"), "{e}");
        // A byte-order mark is skipped.
        Robot::from_json_str(&format!("\u{feff}{PRINTED}")).unwrap();
        // Trailing garbage after the document is still an error.
        assert!(err(&format!("{PRINTED} x")).contains("trailing characters"));
    }

    #[test]
    fn overflowing_motions_are_reported_as_out_of_range_not_singular() {
        let robot = Robot::from_json_str(PRINTED).unwrap();
        let x = Vector6::new(1.2, 0.15, 0.5, 0.05, -0.05, 0.1);
        let huge = Vector6::repeat(1e306);
        let e = robot
            .inverse_dynamics(&x, &Vector6::zeros(), &huge)
            .unwrap_err();
        assert!(matches!(e, DynamicsError::OutOfRange { .. }), "{e}");
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = robot
            .inverse_dynamics(&x, &huge, &Vector6::zeros())
            .unwrap_err();
        assert!(matches!(e, DynamicsError::OutOfRange { .. }), "{e}");
    }
}
