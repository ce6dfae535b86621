//! The pseudo-cost at the Simpson nodes under the uniform clock (Eq. 31): inverse
//! dynamics per node, the integrals of the costs, and the penalties of Eqs. 22–25 and
//! of the machine limits by one rule ([`penalty`](crate::base::penalty::penalty)).

use spline::GridSamples;
use task::{CostSpec, EnergyDefinition, LengthMeasure};

use super::Problem;
use crate::base::penalty::Evaluation;
use crate::base::penalty::LegExtremes;
use crate::base::penalty::SIGN_FLIP_NODE_PENALTY;
use crate::base::penalty::SINGULAR_NODE_PENALTY;
use crate::base::penalty::ViolationCounts;
use crate::base::penalty::pseudo_cost_of;
use crate::model::actuation;
use crate::model::machine;
use crate::model::problem::points;
use crate::model::problem::points::PointLimits;
use crate::model::problem::shortest_time::UnitPath;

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
        unit: Option<&UnitPath>,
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
        let mut machine = machine::NodeTracker::screened(&self.robot, self.n_segments, margin);
        let mut kin = dynamics::Kinematics::default();
        let mut drive = actuation::NodeTracker::new(&self.robot, nodes, self.n_segments);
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
        penalty += points::point_penalty_with(
            self,
            &spline,
            PointLimits::All,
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
