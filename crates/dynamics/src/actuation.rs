//! The robot file's actuator data: the shared top-level `actuator` and the per-leg
//! `legs[i].actuator` overrides (field by field), validated into one
//! [`actuator::Actuator`] per leg. Absent everywhere = the ideal force source of the
//! chapter (no actuator model).
//!
//! Architecture Invariant: actuation resolves a spec and knows nothing of the resolved
//! robot; it imports only `error` and `spec` (`robot.rs` calls it).

use actuator::{Actuator, ActuatorSpec};

use crate::error::RobotError;
use crate::spec::RobotSpec;

/// One validated actuator per leg, or `None` when the file gives no actuator data.
///
/// # Errors
/// [`RobotError::OutOfRange`] naming the field (`legs[2].actuator.resistance`), or
/// `legs[i].actuator` when only some legs have data and there is no shared `actuator`.
pub(crate) fn resolve(spec: &RobotSpec) -> Result<Option<Box<[Actuator; 6]>>, RobotError> {
    let any_leg = spec.legs.iter().any(|l| l.actuator.is_some());
    if spec.actuator.is_none() && !any_leg {
        return Ok(None);
    }
    let shared = spec.actuator.clone().unwrap_or_default();
    let mut out = Vec::with_capacity(6);
    for (i, leg) in spec.legs.iter().enumerate() {
        let (merged, prefix) = match &leg.actuator {
            Some(own) => (own.over(&shared), format!("legs[{i}].actuator")),
            None if spec.actuator.is_some() => (shared.clone(), "actuator".to_string()),
            None => {
                return Err(RobotError::OutOfRange {
                    field: format!("legs[{i}].actuator"),
                    problem: "missing: other legs have actuator data and there is no shared \
                              top-level `actuator`; give every leg one, or a shared one"
                        .into(),
                });
            }
        };
        let a = Actuator::from_spec(&merged, &prefix).map_err(|e| {
            // A value the leg does not give itself came from (or is missing from) the
            // shared object: name that one.
            let name = e.field[prefix.len() + 1..].to_string();
            let key = name.split('[').next().unwrap_or(&name).to_string();
            let own = leg
                .actuator
                .as_ref()
                .and_then(|o| serde_json::to_value(o).ok())
                .is_some_and(|v| v.get(&key).is_some());
            let field = if own || spec.actuator.is_none() {
                e.field
            } else {
                format!("actuator.{name}")
            };
            RobotError::OutOfRange {
                field,
                problem: e.problem,
            }
        })?;
        out.push(a);
    }
    let legs: [Actuator; 6] = out.try_into().expect("six legs checked before");
    Ok(Some(Box::new(legs)))
}

/// Build an [`ActuatorSpec`] naming every field (for tests and tools).
pub fn full_spec(a: &Actuator) -> ActuatorSpec {
    ActuatorSpec {
        force_constant: Some(a.force_constant),
        resistance: Some(a.resistance),
        supply_voltage: Some(a.supply_voltage),
        back_emf_constant: Some(a.back_emf_constant),
        coulomb_friction: Some(a.coulomb_friction),
        viscous_friction: Some(a.viscous_friction),
        efficiency: Some(a.efficiency),
        regeneration: Some(a.regeneration),
        max_regen_power: a.max_regen_power.is_finite().then_some(a.max_regen_power),
        continuous_force: Some(a.continuous_force),
        force_speed: a.force_speed.clone(),
    }
}

#[cfg(test)]
mod tests {
    use crate::Robot;

    const CHAPTER: &str = include_str!("../../../data/robots/chapter-no-spin.json");

    fn with(shared: Option<serde_json::Value>, legs: &[(usize, serde_json::Value)]) -> String {
        let mut v: serde_json::Value = serde_json::from_str(CHAPTER).unwrap();
        if let Some(s) = shared {
            v["actuator"] = s;
        }
        for (i, l) in legs {
            v["legs"][*i]["actuator"] = l.clone();
        }
        v.to_string()
    }

    fn shared() -> serde_json::Value {
        serde_json::json!({
            "force_constant": 380.0, "resistance": 2.4, "supply_voltage": 560.0,
            "back_emf_constant": 380.0, "continuous_force": 1200.0
        })
    }

    #[test]
    fn absent_data_is_the_ideal_force_source() {
        assert!(Robot::from_json_str(CHAPTER).unwrap().actuators().is_none());
    }

    #[test]
    fn a_leg_overrides_the_shared_actuator_field_by_field() {
        let r = Robot::from_json_str(&with(
            Some(shared()),
            &[(2, serde_json::json!({"resistance": 3.0, "efficiency": 0.8}))],
        ))
        .unwrap();
        let a = r.actuators().unwrap();
        assert_eq!(a[2].resistance, 3.0);
        assert_eq!(a[2].efficiency, 0.8);
        assert_eq!(a[2].force_constant, 380.0);
        assert_eq!(a[1].resistance, 2.4);
        assert_eq!(a[1].efficiency, 1.0);
    }

    #[test]
    fn invalid_actuator_fields_are_named() {
        let cases = [
            (
                with(
                    Some(shared()),
                    &[(2, serde_json::json!({"resistance": -1.0}))],
                ),
                "legs[2].actuator.resistance: must be > 0",
            ),
            (
                with(
                    Some(serde_json::json!({"resistance": 2.0, "supply_voltage": -5.0})),
                    &[(0, serde_json::json!({"force_constant": 300.0}))],
                ),
                "actuator.supply_voltage: must be > 0",
            ),
            (with(None, &[(4, shared())]), "legs[0].actuator: missing"),
            (
                with(Some(serde_json::json!({"resistance": 2.0})), &[]),
                "actuator.force_constant: missing",
            ),
            (
                with(
                    Some(shared()),
                    &[(5, serde_json::json!({"efficiency": 0.0}))],
                ),
                "legs[5].actuator.efficiency: must be in (0, 1]",
            ),
            (
                with(
                    Some(shared()),
                    &[(
                        1,
                        serde_json::json!({"force_speed": [[0.0, 100.0], [0.5, 200.0]]}),
                    )],
                ),
                "legs[1].actuator.force_speed[1]",
            ),
            (
                with(Some(serde_json::json!({"resistanse": 2.0})), &[]),
                "resistanse",
            ),
        ];
        for (json, expected) in cases {
            let e = Robot::from_json_str(&json).expect_err(expected).to_string();
            assert!(e.contains(expected), "`{e}` should contain `{expected}`");
        }
    }
}
