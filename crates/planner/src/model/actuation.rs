//! The actuator model in the planner (robots with `actuator` data only): electrical
//! energy with regeneration at the Simpson nodes, the speed-dependent force envelope
//! and the RMS (thermal) force limit as penalties, and their dense check.
//!
//! - Energy: `∫ Σ_i P_supply,i dt`, `P_supply,i` = the electrical power
//!   `P_mech + P_friction + P_copper` of leg `i` with the regeneration rule applied per
//!   leg ([`actuator::Actuator::drawn`]), integrated like the other costs.
//! - Envelope: per (segment, leg), the largest excess of the motor force `|f_m|` over the
//!   envelope at the node's speed, the envelope tightened by `resolution.node_margin`;
//!   priced with the force weight `w_5` relative to the stall force `max_force(0)`.
//! - Thermal: per leg, `sqrt(∫ f_i² dt / T)` against `continuous_force` (tightened by the
//!   node margin), priced with `w_5`.

use actuator::Actuator;
use dynamics::{InverseDynamics, Robot};
use serde::Serialize;

use crate::base::extreme::Extreme;
use crate::base::path_point::PathPoint;
use crate::base::penalty::ViolationCounts;
use crate::base::penalty::penalty;
use crate::base::trajectory::EvaluatedRow;
use task::PenaltyStyle;

/// Per-node accumulators of one evaluation.
pub(crate) struct NodeTracker<'a> {
    acts: &'a [Actuator; 6],
    drawn: Vec<f64>,
    f2: [Vec<f64>; 6],
    excess: Vec<[f64; 6]>,
}

impl<'a> NodeTracker<'a> {
    /// `None` for a robot without actuator data (nothing is computed then).
    pub(crate) fn new(robot: &'a Robot, nodes: usize, segments: usize) -> Option<Self> {
        robot.actuators().map(|acts| NodeTracker {
            acts,
            drawn: vec![0.0; nodes],
            f2: std::array::from_fn(|_| vec![0.0; nodes]),
            excess: vec![[f64::NEG_INFINITY; 6]; segments],
        })
    }

    /// Record node `k` (in segment `seg`) with its inverse dynamics; `margin` tightens
    /// the envelope.
    pub(crate) fn observe(&mut self, k: usize, seg: usize, id: &InverseDynamics, margin: f64) {
        for i in 0..6 {
            let (f, v) = (id.forces[i], id.rates[i]);
            let a = &self.acts[i];
            self.drawn[k] += a.drawn(f, v);
            self.f2[i][k] = f * f;
            let ex = a.motor_force(f, v).abs() - a.max_force(v) * (1.0 - margin);
            let e = &mut self.excess[seg][i];
            *e = e.max(ex);
        }
    }

    /// Electrical energy (J) and the envelope and thermal penalties, counted into `v`.
    pub(crate) fn finish(
        &self,
        integrate: impl Fn(&[f64]) -> f64,
        travel_time: f64,
        style: PenaltyStyle,
        weight: f64,
        margin: f64,
        v: &mut ViolationCounts,
    ) -> (f64, f64) {
        let energy = integrate(&self.drawn);
        let mut pen = 0.0;
        for seg in &self.excess {
            for (i, &ex) in seg.iter().enumerate() {
                if ex.is_finite() {
                    let stall = self.acts[i].max_force(0.0);
                    pen += penalty(style, weight, ex, stall, &mut v.envelope);
                }
            }
        }
        for i in 0..6 {
            let rms = (integrate(&self.f2[i]).max(0.0) / travel_time).sqrt();
            let c = self.acts[i].continuous_force;
            pen += penalty(style, weight, rms - c * (1.0 - margin), c, &mut v.thermal);
        }
        (energy, pen)
    }
}

/// The actuator part of the dense check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActuatorCheck {
    /// Electrical energy drawn from the supply (regeneration rule per leg), trapezoid over
    /// the samples, J.
    pub electrical_energy_j: f64,
    /// Of it: copper losses `∫ Σ R i² dt`, J.
    pub copper_loss_j: f64,
    /// Of it: friction and screw losses `∫ Σ (f_m − f) l̇ dt`, J.
    pub friction_loss_j: f64,
    /// Energy taken back by regeneration, J (≥ 0).
    pub regenerated_j: f64,
    /// Smallest envelope margin `max_force(|l̇|) − |f_m|` over samples and legs, N.
    pub envelope_margin_n: f64,
    /// Leg (1-based) and time of the smallest envelope margin.
    pub envelope_worst: Extreme,
    /// RMS force per leg over the motion, N.
    pub rms_force_n: [f64; 6],
    /// Smallest `continuous_force − rms` over the legs, N.
    pub thermal_margin_n: f64,
    /// Largest winding current, A.
    pub max_current_a: f64,
    /// Largest terminal voltage magnitude `|k_e l̇ + R i|`, V.
    pub max_voltage_v: f64,
}

/// The dense actuator check of sampled rows (uniform in time, as the rows of the dense
/// check are, or re-timed); `None` for a robot without actuator data. Violations are
/// appended to `violations`.
pub(crate) fn dense(
    robot: &Robot,
    rows: &[EvaluatedRow],
    violations: &mut Vec<String>,
) -> Option<ActuatorCheck> {
    let acts = robot.actuators()?;
    let (mut e, mut cu, mut fr, mut regen) = (0.0, 0.0, 0.0, 0.0);
    let mut f2 = [0.0f64; 6];
    let mut worst = Extreme {
        value: f64::INFINITY,
        leg: 0,
        t: 0.0,
    };
    let (mut imax, mut vmax) = (0.0f64, 0.0f64);
    // Supply power, copper and friction losses summed over the legs at one row.
    let node = |r: &EvaluatedRow| {
        let mut s = [0.0; 3];
        for i in 0..6 {
            let a = &acts[i];
            let p = a.power(r.id.forces[i], r.id.rates[i]);
            s[0] += a.supply_power(p.electrical);
            s[1] += p.copper;
            s[2] += p.friction;
        }
        s
    };
    // Regenerated: the part of negative electrical power that came back, i.e. −min(d, 0).
    let regen_of = |r: &EvaluatedRow| -> f64 {
        (0..6)
            .map(|i| (-acts[i].drawn(r.id.forces[i], r.id.rates[i])).max(0.0))
            .sum()
    };
    for (k, r) in rows.iter().enumerate() {
        for i in 0..6 {
            let (f, v) = (r.id.forces[i], r.id.rates[i]);
            let a = &acts[i];
            let m = a.envelope_margin(f, v);
            if m < worst.value {
                worst = Extreme {
                    value: m,
                    leg: i + 1,
                    t: r.row.t,
                };
            }
            imax = imax.max(a.current(f, v).abs());
            vmax = vmax.max(a.voltage(f, v).abs());
        }
        if k == 0 {
            continue;
        }
        let p = &rows[k - 1];
        let dt = r.row.t - p.row.t;
        let (a, b) = (node(p), node(r));
        e += 0.5 * (a[0] + b[0]) * dt;
        cu += 0.5 * (a[1] + b[1]) * dt;
        fr += 0.5 * (a[2] + b[2]) * dt;
        regen += 0.5 * (regen_of(p) + regen_of(r)) * dt;
        for i in 0..6 {
            f2[i] += 0.5 * (p.id.forces[i].powi(2) + r.id.forces[i].powi(2)) * dt;
        }
    }
    let t = rows.last().map_or(0.0, |r| r.row.t) - rows.first().map_or(0.0, |r| r.row.t);
    let rms: [f64; 6] = std::array::from_fn(|i| if t > 0.0 { (f2[i] / t).sqrt() } else { 0.0 });
    let thermal = (0..6)
        .map(|i| acts[i].continuous_force - rms[i])
        .fold(f64::INFINITY, f64::min);
    // Same relative tolerance as the other limits of the dense check (1e-9 of the limit).
    if worst.value < -1e-9 * acts[worst.leg.max(1) - 1].max_force(0.0).abs() {
        violations.push(format!(
            "actuator envelope: leg {} at t = {:.3} s needs {:.1} N more motor force than the supply voltage allows at its speed",
            worst.leg, worst.t, -worst.value
        ));
    }
    for i in 0..6 {
        let c = acts[i].continuous_force;
        if rms[i] > c * (1.0 + 1e-9) {
            violations.push(format!(
                "continuous_force: RMS force of leg {} is {:.1} N over the motion, above its rating {c} N by {:.1} N",
                i + 1,
                rms[i],
                rms[i] - c
            ));
        }
    }
    Some(ActuatorCheck {
        electrical_energy_j: e,
        copper_loss_j: cu,
        friction_loss_j: fr,
        regenerated_j: regen,
        envelope_margin_n: worst.value,
        envelope_worst: worst,
        rms_force_n: rms,
        thermal_margin_n: thermal,
        max_current_a: imax,
        max_voltage_v: vmax,
    })
}

/// The energy definition of a task on a robot: the task's, or the default
/// (`"electrical"` with actuator data, `"mechanical"` without).
///
/// # Errors
/// `energy` naming the problem when `"electrical"` is asked of a robot without actuator
/// data.
pub(crate) fn energy_definition(
    task: &task::Task,
    robot: &Robot,
) -> Result<task::EnergyDefinition, task::TaskError> {
    use task::EnergyDefinition as E;
    match (task.energy, robot.actuators().is_some()) {
        (Some(E::Electrical), false) => Err(task::invalid(
            "energy",
            "\"electrical\" needs actuator data in the robot file (`actuator`); use \"mechanical\" or \"literal\"",
        )),
        (Some(e), _) => Ok(e),
        (None, true) => Ok(E::Electrical),
        (None, false) => Ok(E::Mechanical),
    }
}

/// Under `"timing": "time-optimal"`: electrical energy (J, trapezoid in time over the
/// grid, as the timing's other integrals) and the envelope and thermal penalties of the
/// optimal timing slowed by `κ`, counted into `v`; `(None, 0)` without actuator data.
/// Node `j` uses the `s̈` of the interval it starts (the last node the last interval's).
pub(crate) fn timed(
    robot: &Robot,
    sol: &topp::Solution,
    points: &[PathPoint],
    kappa: f64,
    margin: f64,
    style: PenaltyStyle,
    weight: f64,
    v: &mut ViolationCounts,
) -> (Option<f64>, f64) {
    let Some(acts) = robot.actuators() else {
        return (None, 0.0);
    };
    let k2 = 1.0 / (kappa * kappa);
    let n = sol.u.len();
    let node = |j: usize| {
        let pt = &points[j];
        let u = sol.u[j.min(n - 1)] * k2;
        let x = sol.x[j] * k2;
        let f = pt.a * u + pt.b * x + pt.at_rest.forces;
        let ld = pt.dl * x.max(0.0).sqrt();
        let mut drawn = 0.0;
        let mut f2 = [0.0; 6];
        let mut excess = [0.0f64; 6];
        for i in 0..6 {
            drawn += acts[i].drawn(f[i], ld[i]);
            f2[i] = f[i] * f[i];
            excess[i] =
                acts[i].motor_force(f[i], ld[i]).abs() - acts[i].max_force(ld[i]) * (1.0 - margin);
        }
        (drawn, f2, excess)
    };
    let (mut energy, mut f2, mut worst) = (0.0, [0.0; 6], [f64::NEG_INFINITY; 6]);
    let mut prev = node(0);
    for i in 0..6 {
        worst[i] = worst[i].max(prev.2[i]);
    }
    for j in 0..n {
        let next = node(j + 1);
        let dt = kappa * (sol.t[j + 1] - sol.t[j]);
        energy += 0.5 * (prev.0 + next.0) * dt;
        for i in 0..6 {
            f2[i] += 0.5 * (prev.1[i] + next.1[i]) * dt;
            worst[i] = worst[i].max(next.2[i]);
        }
        prev = next;
    }
    let t = kappa * sol.total_time;
    let mut pen = 0.0;
    for i in 0..6 {
        let stall = acts[i].max_force(0.0);
        pen += penalty(style, weight, worst[i], stall, &mut v.envelope);
        let rms = if t > 0.0 { (f2[i] / t).sqrt() } else { 0.0 };
        let c = acts[i].continuous_force;
        pen += penalty(style, weight, rms - c * (1.0 - margin), c, &mut v.thermal);
    }
    (Some(energy), pen)
}

/// The speed-independent force limit the re-timing uses for leg `i` (its constraints
/// must be affine in `s̈` and `ṡ²`, and the envelope couples force and speed): `f_max`,
/// lowered to the envelope at the leg-rate limit `l̇_max` less friction, times `η`
/// ([`actuator::Actuator::force_bound`]), which holds at every speed the timing allows. A
/// conservative bound: the dense check afterwards uses the exact envelope.
pub(crate) fn retime_force_limit(robot: &Robot, i: usize, f_max: f64, ldot_max: f64) -> f64 {
    match robot.actuators() {
        Some(a) => f_max.min(a[i].force_bound(ldot_max)),
        None => f_max,
    }
}
