//! The pseudo-cost at the Simpson nodes under the uniform clock (Eq. 31): inverse
//! dynamics per node, the integrals of the costs, and the penalties of Eqs. 22–25 and
//! of the machine limits by one rule ([`penalty`]).

use super::*;
use crate::base::penalty::Evaluation;
use crate::base::penalty::SIGN_FLIP_NODE_PENALTY;
use crate::base::penalty::SINGULAR_NODE_PENALTY;
use crate::base::penalty::ViolationCounts;
use crate::base::penalty::pseudo_cost_of;
use crate::base::penalty::penalty;

/// Worst values of the limited quantities over a set of samples (per leg).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LegExtremes {
    pub(crate) min_len: f64,
    pub(crate) max_len: f64,
    pub(crate) max_ldot: f64,
    pub(crate) max_lddot: f64,
    pub(crate) max_f: f64,
}

impl LegExtremes {
    /// The extremes of one sample (a constraint point).
    pub(crate) fn of(length: f64, rate: f64, acceleration: f64, force: f64) -> LegExtremes {
        LegExtremes {
            min_len: length,
            max_len: length,
            max_ldot: rate.abs(),
            max_lddot: acceleration.abs(),
            max_f: force.abs(),
        }
    }

    /// Add the penalties of Eqs. 22–25 for these extremes against the tightened limits
    /// `tight` (`[l_min, l_max, l̇_max, l̈_max, f_max]`, [`Problem::tightened_limits`]) to
    /// `total`, one limit after the other (the order of the sum is part of the result),
    /// counting violations into `v`. Graded penalties scale by the task's real limits.
    pub(crate) fn add_penalties(
        &self,
        task: &Task,
        tight: [f64; 5],
        total: &mut f64,
        v: &mut ViolationCounts,
    ) {
        let lim = task.limits;
        let w = task.penalty.weights;
        let style = task.penalty.style;
        let [l_min, l_max, ldot_max, lddot_max, f_max] = tight;
        *total += penalty(style, w[0], l_min - self.min_len, lim.l_max, &mut v.l_min);
        *total += penalty(style, w[1], self.max_len - l_max, lim.l_max, &mut v.l_max);
        *total += penalty(
            style,
            w[2],
            self.max_ldot - ldot_max,
            lim.ldot_max,
            &mut v.ldot_max,
        );
        *total += penalty(
            style,
            w[3],
            self.max_lddot - lddot_max,
            lim.lddot_max,
            &mut v.lddot_max,
        );
        *total += penalty(style, w[4], self.max_f - f_max, lim.f_max, &mut v.f_max);
    }

    const EMPTY: LegExtremes = LegExtremes {
        min_len: f64::INFINITY,
        max_len: f64::NEG_INFINITY,
        max_ldot: 0.0,
        max_lddot: 0.0,
        max_f: 0.0,
    };
}


impl Problem {
    /// [`Problem::evaluate`] under the uniform clock `t = s·t_f`, whatever the task's
    /// `timing` (the time-optimal option's mixed cost compares it with its own timing).
    pub(crate) fn evaluate_uniform(&self, decision: &[f64]) -> Evaluation {
        self.evaluate_uniform_with(decision, None)
    }

    /// [`Problem::evaluate_uniform`], the nodes' inverse dynamics taken from `unit` (the
    /// closed-form time's samples of the same shape at `t_f = 1`, scaled to the
    /// decision's `t_f`; `shortest_time.rs`) when given, instead of computed.
    pub(super) fn evaluate_uniform_with(
        &self,
        decision: &[f64],
        unit: Option<&crate::model::problem::shortest_time::UnitPath>,
    ) -> Evaluation {
        let spline = self.spline(decision);
        let mut samples = GridSamples::for_grid(&self.grid, self.dim);
        self.grid
            .evaluate(&spline, &mut samples)
            .expect("grid matches the spline");
        let m1 = self.grid.nodes_per_segment();
        let nodes = self.grid.len();
        let lim = self.task.limits;
        let mut force = vec![0.0; nodes];
        let mut act = vec![0.0; nodes];
        let mut lit = vec![0.0; nodes];
        let mut ext = vec![[LegExtremes::EMPTY; 6]; self.n_segments];
        let mut v = ViolationCounts::default();
        let margin = self.task.resolution.node_margin;
        let mut machine =
            crate::model::machine::NodeTracker::screened(&self.robot, self.n_segments, margin);
        let mut kin = dynamics::Kinematics::default();
        let mut drive = crate::model::actuation::NodeTracker::new(&self.robot, nodes, self.n_segments);
        for k in 0..nodes {
            let seg = k / m1;
            let (x, xd, xdd) = self.task_state(
                samples.position(k),
                samples.velocity(k),
                samples.acceleration(k),
            );
            let id = match unit {
                None => self
                    .robot
                    .inverse_dynamics_with_kinematics(&x, &xd, &xdd, &mut kin)
                    .ok(),
                Some(unit) => unit.nodes[k]
                    .as_ref()
                    .map(|n| n.at(spline.duration(), &mut kin)),
            };
            let Some(id) = id else {
                v.singular_nodes += 1;
                continue;
            };
            if id.det_jacobian * self.det_sign <= 0.0 {
                v.det_sign_flips += 1;
            }
            if let Some(m) = &mut machine {
                m.observe_kinematics(&self.robot, seg, &kin);
            }
            if let Some(d) = &mut drive {
                d.observe(k, seg, &id, self.task.resolution.node_margin);
            }
            let strokes_offset = |i: usize| match lim.length_applies_to {
                LengthMeasure::Leg => 0.0,
                LengthMeasure::Stroke => self.robot.legs()[i].upper_length,
            };
            for i in 0..6 {
                let f = id.forces[i];
                force[k] += f.abs();
                act[k] += (f * id.rates[i]).abs();
                lit[k] += f * id.rates[i];
                let e = &mut ext[seg][i];
                let l = id.lengths[i] - strokes_offset(i);
                e.min_len = e.min_len.min(l);
                e.max_len = e.max_len.max(l);
                e.max_ldot = e.max_ldot.max(id.rates[i].abs());
                e.max_lddot = e.max_lddot.max(id.accelerations[i].abs());
                e.max_f = e.max_f.max(f.abs());
            }
        }
        let dt = spline.dt();
        let integrate = |vals: &[f64]| self.grid.integrate(dt, vals).expect("values per node");
        let force_integral = integrate(&force);
        let actuator_energy = integrate(&act);
        let literal_energy = integrate(&lit);
        let travel_time = spline.duration();
        let mut v_drive = ViolationCounts::default();
        let (electrical_energy, drive_penalty) = match &drive {
            Some(d) => {
                let w = self.task.penalty.weights[4];
                let (e, p) = d.finish(
                    integrate,
                    travel_time,
                    self.task.penalty.style,
                    w,
                    self.task.resolution.node_margin,
                    &mut v_drive,
                );
                (Some(e), p)
            }
            None => (None, 0.0),
        };
        (v.envelope, v.thermal) = (v_drive.envelope, v_drive.thermal);
        let energy = match self.energy {
            EnergyDefinition::Mechanical => actuator_energy,
            EnergyDefinition::Literal => literal_energy,
            EnergyDefinition::Electrical => electrical_energy.unwrap_or(f64::NAN),
        };
        let cost = match self.task.cost {
            CostSpec::Force => force_integral,
            CostSpec::Time => travel_time,
            CostSpec::Energy => energy,
            CostSpec::Mixed { mu, .. } => mu * self.lambda * travel_time + (1.0 - mu) * energy,
        };
        let style = self.task.penalty.style;
        // Limits tightened by the node margin (see `Resolution::node_margin`).
        let m = self.task.resolution.node_margin;
        let tight = self.tightened_limits(m);
        let mut penalty = 0.0;
        for seg in &ext {
            for e in seg {
                if !e.min_len.is_finite() {
                    continue; // every node of this segment failed; counted as singular
                }
                e.add_penalties(&self.task, tight, &mut penalty, &mut v);
            }
        }
        if let Some(m) = &machine {
            penalty += m.penalty(&self.robot, style, self.task.resolution.node_margin, &mut v);
        }
        if drive.is_some() {
            penalty += drive_penalty;
        }
        penalty += v.singular_nodes as f64 * SINGULAR_NODE_PENALTY;
        // A node where det(Jacob) has the other sign lies beyond a singularity the path
        // crossed between nodes: never acceptable, whatever the cost, so it is priced far
        // above any cost or graded violation (but below a singular node), per node so
        // that fewer such nodes is still better.
        penalty += v.det_sign_flips as f64 * SIGN_FLIP_NODE_PENALTY;
        penalty += crate::model::problem::points::point_penalty_with(
            self,
            &spline,
            crate::model::problem::points::PointLimits::All,
            &mut v,
            unit.map(|u| u.points.as_slice()),
        );
        let pseudo_cost = cost + penalty;
        Evaluation {
            pseudo_cost: pseudo_cost_of(pseudo_cost),
            cost,
            penalty,
            force_integral,
            actuator_energy,
            literal_energy,
            electrical_energy,
            travel_time,
            violations: v,
        }
    }
}
