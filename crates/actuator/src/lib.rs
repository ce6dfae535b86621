//! A model of an electric linear actuator (servo motor + screw) as a leg of a parallel
//! robot sees it: the current a leg force needs, the copper and friction losses, the
//! back-EMF voltage, the electrical power drawn from the supply (with the drive's
//! regeneration rule) and the force–speed envelope the supply voltage allows.
//!
//! Everything is expressed *at the leg*, i.e. after the screw: forces in N, speeds in
//! m/s, the force constant `k_f` in N/A and the back-EMF constant `k_e` in V·s/m. The
//! crate knows no robots: [`ActuatorSpec`] is the serde form (every field optional, so a
//! per-leg override can give only some), [`Actuator`] the validated model, and the
//! functions on it are pure.
//!
//! The model, per leg, for a leg force `f` (positive extends) at leg speed `v = l̇`:
//! - friction in the guide and nut: `f_load = f + F_c sgn(v) + b v` (no friction at
//!   `v = 0`: holding at rest is stiction, which costs nothing);
//! - screw and drive efficiency `η`: the motor force is `f_m = f_load / η` when the motor
//!   drives the load (`f_load v > 0`) and `f_m = η f_load` when the load back-drives the
//!   motor (`f_load v < 0`); at rest `f_m = f_load`;
//! - current `i = f_m / k_f`, copper loss `P_cu = R i²`, back-EMF `k_e v`, terminal voltage
//!   `k_e v + R i`;
//! - electrical power `P_el = f_m v + R i² = P_mech + P_friction + P_copper` with
//!   `P_mech = f v` and `P_friction = (f_m − f) v ≥ 0` (guide friction and screw losses);
//! - drawn from the supply ([`Actuator::supply_power`]): `P_el` when positive; when
//!   negative, only the fraction `regeneration` of it, and at most `max_regen_power`, is
//!   taken back (the rest is burnt in the brake resistor);
//! - envelope ([`Actuator::max_force`]): `|f_m| ≤ k_f (V − k_e |v|) / R`, the current the
//!   supply can push through the winding against the back-EMF (the four-quadrant bound,
//!   symmetric in the sign of `f v`), or a tabulated force–speed curve instead;
//! - thermal rating: the RMS of `f` over a motion within `continuous_force`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Actuator data as written in a robot file: every field optional, so that
/// `legs[i].actuator` can override the shared `actuator` field by field
/// ([`ActuatorSpec::over`]). SI units at the leg.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// `k_f`, N/A: leg force per ampere of winding current (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_constant: Option<f64>,
    /// `R`, Ω: winding resistance as the DC model sees it (phase-to-phase; required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resistance: Option<f64>,
    /// `V`, V: supply (DC bus) voltage (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_voltage: Option<f64>,
    /// `k_e`, V·s/m: back-EMF per m/s of leg speed (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_emf_constant: Option<f64>,
    /// `F_c`, N: Coulomb friction (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_friction: Option<f64>,
    /// `b`, N·s/m: viscous friction (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_friction: Option<f64>,
    /// `η`, in (0, 1]: screw and drive efficiency (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub efficiency: Option<f64>,
    /// In [0, 1]: the fraction of negative electrical power the drive takes back
    /// (default 0, no regeneration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regeneration: Option<f64>,
    /// W, > 0: the most power the drive can take back (default unlimited).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_regen_power: Option<f64>,
    /// N, > 0: continuous (thermal, RMS) force rating (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuous_force: Option<f64>,
    /// `[[speed m/s, force N], ...]`: a tabulated force–speed envelope replacing the DC
    /// formula (speeds strictly increasing from 0, forces positive and non-increasing;
    /// linear in between, no force beyond the last speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_speed: Option<Vec<[f64; 2]>>,
}

impl ActuatorSpec {
    /// This spec laid field by field over `base`: each field given here wins, the others
    /// are `base`'s.
    pub fn over(&self, base: &ActuatorSpec) -> ActuatorSpec {
        ActuatorSpec {
            force_constant: self.force_constant.or(base.force_constant),
            resistance: self.resistance.or(base.resistance),
            supply_voltage: self.supply_voltage.or(base.supply_voltage),
            back_emf_constant: self.back_emf_constant.or(base.back_emf_constant),
            coulomb_friction: self.coulomb_friction.or(base.coulomb_friction),
            viscous_friction: self.viscous_friction.or(base.viscous_friction),
            efficiency: self.efficiency.or(base.efficiency),
            regeneration: self.regeneration.or(base.regeneration),
            max_regen_power: self.max_regen_power.or(base.max_regen_power),
            continuous_force: self.continuous_force.or(base.continuous_force),
            force_speed: self
                .force_speed
                .clone()
                .or_else(|| base.force_speed.clone()),
        }
    }
}

/// An invalid or missing actuator field, named with its full path
/// (`legs[2].actuator.resistance`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// Field path.
    pub field: String,
    /// What is wrong.
    pub problem: String,
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.problem)
    }
}

impl std::error::Error for FieldError {}

/// A validated actuator (see the crate docs for the model).
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// `k_f`, N/A.
    pub force_constant: f64,
    /// `R`, Ω.
    pub resistance: f64,
    /// `V`, V.
    pub supply_voltage: f64,
    /// `k_e`, V·s/m.
    pub back_emf_constant: f64,
    /// `F_c`, N.
    pub coulomb_friction: f64,
    /// `b`, N·s/m.
    pub viscous_friction: f64,
    /// `η`.
    pub efficiency: f64,
    /// Fraction of negative electrical power taken back.
    pub regeneration: f64,
    /// Largest power taken back, W (`INFINITY` = unlimited).
    pub max_regen_power: f64,
    /// Continuous (RMS) force rating, N.
    pub continuous_force: f64,
    /// Tabulated envelope `[speed, force]`, if given.
    pub force_speed: Option<Vec<[f64; 2]>>,
}

/// The power terms of one leg at one instant, W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Power {
    /// `P_mech = f v`, delivered to the leg.
    pub mechanical: f64,
    /// `P_friction = (f_m − f) v ≥ 0`: guide friction and screw losses.
    pub friction: f64,
    /// `P_copper = R i² ≥ 0`.
    pub copper: f64,
    /// `P_el = P_mech + P_friction + P_copper` at the drive's output.
    pub electrical: f64,
}

impl Actuator {
    /// Validate a spec; `prefix` is the field path of the actuator object
    /// (`actuator` or `legs[2].actuator`), used in the errors.
    ///
    /// # Errors
    /// A [`FieldError`] naming the first missing or invalid field.
    pub fn from_spec(spec: &ActuatorSpec, prefix: &str) -> Result<Actuator, FieldError> {
        let err = |name: &str, problem: String| FieldError {
            field: format!("{prefix}.{name}"),
            problem,
        };
        let required = |name: &str, v: Option<f64>| {
            v.ok_or_else(|| err(name, "missing (needed when actuator data are given)".into()))
        };
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(name, format!("must be > 0 and finite, got {v}")))
            }
        };
        let non_negative = |name: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(name, format!("must be >= 0 and finite, got {v}")))
            }
        };
        let force_constant = positive(
            "force_constant",
            required("force_constant", spec.force_constant)?,
        )?;
        let resistance = positive("resistance", required("resistance", spec.resistance)?)?;
        let supply_voltage = positive(
            "supply_voltage",
            required("supply_voltage", spec.supply_voltage)?,
        )?;
        let back_emf_constant = positive(
            "back_emf_constant",
            required("back_emf_constant", spec.back_emf_constant)?,
        )?;
        let continuous_force = positive(
            "continuous_force",
            required("continuous_force", spec.continuous_force)?,
        )?;
        let coulomb_friction =
            non_negative("coulomb_friction", spec.coulomb_friction.unwrap_or(0.0))?;
        let viscous_friction =
            non_negative("viscous_friction", spec.viscous_friction.unwrap_or(0.0))?;
        let efficiency = spec.efficiency.unwrap_or(1.0);
        if !(efficiency > 0.0 && efficiency <= 1.0) {
            return Err(err(
                "efficiency",
                format!("must be in (0, 1], got {efficiency}"),
            ));
        }
        let regeneration = spec.regeneration.unwrap_or(0.0);
        if !(0.0..=1.0).contains(&regeneration) {
            return Err(err(
                "regeneration",
                format!("must be in [0, 1], got {regeneration}"),
            ));
        }
        let max_regen_power = match spec.max_regen_power {
            Some(p) => positive("max_regen_power", p)?,
            None => f64::INFINITY,
        };
        if let Some(table) = &spec.force_speed {
            check_table(table).map_err(|(k, problem)| match k {
                Some(k) => err(&format!("force_speed[{k}]"), problem),
                None => err("force_speed", problem),
            })?;
        }
        Ok(Actuator {
            force_constant,
            resistance,
            supply_voltage,
            back_emf_constant,
            coulomb_friction,
            viscous_friction,
            efficiency,
            regeneration,
            max_regen_power,
            continuous_force,
            force_speed: spec.force_speed.clone(),
        })
    }

    /// The motor force `f_m` (at the leg) that delivers leg force `f` at leg speed `v`,
    /// after friction and efficiency (see the crate docs).
    pub fn motor_force(&self, f: f64, v: f64) -> f64 {
        let sgn = if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        };
        let load = f + self.coulomb_friction * sgn + self.viscous_friction * v;
        let p = load * v;
        if p > 0.0 {
            load / self.efficiency
        } else if p < 0.0 {
            load * self.efficiency
        } else {
            load
        }
    }

    /// Winding current `i = f_m / k_f`, A.
    pub fn current(&self, f: f64, v: f64) -> f64 {
        self.motor_force(f, v) / self.force_constant
    }

    /// Terminal voltage `k_e v + R i` the drive must apply, V.
    pub fn voltage(&self, f: f64, v: f64) -> f64 {
        self.back_emf_constant * v + self.resistance * self.current(f, v)
    }

    /// The power terms at leg force `f` and leg speed `v`.
    pub fn power(&self, f: f64, v: f64) -> Power {
        let fm = self.motor_force(f, v);
        let i = fm / self.force_constant;
        let mechanical = f * v;
        let friction = (fm - f) * v;
        let copper = self.resistance * i * i;
        Power {
            mechanical,
            friction,
            copper,
            electrical: fm * v + copper,
        }
    }

    /// Power drawn from the supply for an electrical power `p` at the drive's output:
    /// `p` when `p ≥ 0`, else `−min(regeneration·|p|, max_regen_power)`.
    pub fn supply_power(&self, p: f64) -> f64 {
        if p >= 0.0 {
            p
        } else {
            -(self.regeneration * -p).min(self.max_regen_power)
        }
    }

    /// [`Actuator::supply_power`] of [`Actuator::power`]: what the leg draws, W.
    pub fn drawn(&self, f: f64, v: f64) -> f64 {
        self.supply_power(self.power(f, v).electrical)
    }

    /// The largest `|f_m|` available at leg speed `|v|`, N: the DC formula
    /// `k_f (V − k_e |v|) / R` (negative beyond the no-load speed `V / k_e`), or the
    /// tabulated curve (linear between points, the first force below the first speed,
    /// `0` beyond the last speed).
    pub fn max_force(&self, v: f64) -> f64 {
        let s = v.abs();
        match &self.force_speed {
            None => {
                self.force_constant * (self.supply_voltage - self.back_emf_constant * s)
                    / self.resistance
            }
            Some(t) => interpolate(t, s),
        }
    }

    /// Envelope margin at leg force `f` and speed `v`: `max_force(v) − |f_m(f, v)|`, N
    /// (negative = the drive cannot deliver it).
    pub fn envelope_margin(&self, f: f64, v: f64) -> f64 {
        self.max_force(v) - self.motor_force(f, v).abs()
    }

    /// A bound on `|f|` that holds at every leg speed up to `v_max`: the envelope at
    /// `v_max` (it falls with speed) less the friction there, times `η` (the worst case
    /// of the motor force, driving). The re-timing uses it as its speed-independent force
    /// limit, since the exact coupled limit is not affine in `s̈` and `ṡ²`.
    pub fn force_bound(&self, v_max: f64) -> f64 {
        let v = v_max.abs();
        (self.efficiency * self.max_force(v) - self.coulomb_friction - self.viscous_friction * v)
            .max(0.0)
    }
}

fn interpolate(t: &[[f64; 2]], s: f64) -> f64 {
    if s <= t[0][0] {
        return t[0][1];
    }
    for w in t.windows(2) {
        let ([s0, f0], [s1, f1]) = (w[0], w[1]);
        if s <= s1 {
            return f0 + (f1 - f0) * (s - s0) / (s1 - s0);
        }
    }
    0.0
}

fn check_table(t: &[[f64; 2]]) -> Result<(), (Option<usize>, String)> {
    if t.len() < 2 {
        return Err((None, format!("needs at least 2 points, got {}", t.len())));
    }
    if t[0][0] != 0.0 {
        return Err((
            Some(0),
            format!("the first speed must be 0, got {}", t[0][0]),
        ));
    }
    for (k, p) in t.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite() && p[1] >= 0.0) {
            return Err((
                Some(k),
                format!("[speed, force] must be finite with force >= 0, got {:?}", p),
            ));
        }
        if k > 0 && !(p[0] > t[k - 1][0]) {
            return Err((
                Some(k),
                format!(
                    "speeds must increase strictly, got {} after {}",
                    p[0],
                    t[k - 1][0]
                ),
            ));
        }
        if k > 0 && p[1] > t[k - 1][1] {
            return Err((
                Some(k),
                format!(
                    "forces must not increase with speed, got {} after {}",
                    p[1],
                    t[k - 1][1]
                ),
            ));
        }
    }
    if !(t[0][1] > 0.0) {
        return Err((Some(0), "the force at rest must be > 0".into()));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
