//! The machine's own limits, beyond the chapter's: passive-joint angles (base universal
//! joints' bend and two angles, platform spherical joints' cone) and leg interference
//! (capsule clearance between any two legs). All come from the robot file
//! (`legs[i].base_joint`, `legs[i].platform_joint`, `legs[i].lower.radius`,
//! `legs[i].upper.radius`); a robot without them skips everything here.
//!
//! Like the chapter's limits they are penalised per spline segment at the Simpson nodes
//! (worst value per segment and leg, or pair of legs), tightened by the node margin, and
//! checked densely afterwards with the true limits.

use dynamics::nalgebra::Vector6;
use dynamics::{Kinematics, LEG_PAIRS, Robot};
use rayon::prelude::*;
use serde::Serialize;

use crate::base::penalty;
use crate::base::penalty::ViolationCounts;
use crate::base::trajectory::EvaluatedRow;
use task::{PenaltyStyle, TaskError, invalid};

/// Penalty weight of a joint-angle limit (per segment, leg and limit): the weight of the
/// chapter's length limits, the other geometric limits.
pub const JOINT_LIMIT_WEIGHT: f64 = 5e5;
/// Penalty weight of a leg-interference violation (per segment and pair of legs).
pub const INTERFERENCE_WEIGHT: f64 = 5e5;
/// At the Simpson nodes the clearance of a pair must be at least this many node margins
/// of the two legs' radii (`10 × 5 % = 50 %` of `r_i + r_j` by default). Ten, not one as
/// for the other limits: the distance between two legs changes much faster between the
/// nodes than a leg's length does; with one, the chapter's `force-varied` optimum touched
/// (−1.9 mm) between nodes that all cleared.
pub const INTERFERENCE_MARGIN_FACTOR: f64 = 10.0;
/// Clearance below `-INTERFERENCE_TOLERANCE` m counts as touching in the dense check
/// (1 nm: round-off of distances of order 1 m, far below any machining tolerance).
pub const INTERFERENCE_TOLERANCE: f64 = 1e-9;

/// Largest radius of each leg's capsules (0 without any).
fn leg_radius(robot: &Robot, i: usize) -> Option<f64> {
    let l = &robot.legs()[i];
    match (l.lower_radius, l.upper_radius) {
        (None, None) => None,
        (a, b) => Some(a.unwrap_or(0.0).max(b.unwrap_or(0.0))),
    }
}

/// Scale of the clearance of a pair: the sum of the two legs' largest radii, m.
fn pair_scale(robot: &Robot, k: usize) -> f64 {
    let (i, j) = LEG_PAIRS[k];
    leg_radius(robot, i).unwrap_or(0.0) + leg_radius(robot, j).unwrap_or(0.0)
}

/// One leg's joint-angle values that are limited (`NaN` where not).
#[derive(Debug, Clone, Copy)]
struct LegJointValues {
    bend: f64,
    angles: [f64; 2],
    cone: f64,
}

/// Only the limited angles are computed (the others are `NaN`): this runs at every node.
fn joint_values(robot: &Robot, kin: &Kinematics) -> [LegJointValues; 6] {
    std::array::from_fn(|i| {
        let leg = &robot.legs()[i];
        let u = kin.legs[i].unit;
        let (bj, pj) = (&leg.base_joint, &leg.platform_joint);
        let nan = f64::NAN;
        LegJointValues {
            bend: match bj.max_bend {
                Some(_) => bj.bend(&u).unwrap_or(nan),
                None => nan,
            },
            angles: match bj.max_angles {
                Some(_) => bj
                    .joint_angles(&u)
                    .map_or([nan; 2], |v| [v[0].abs(), v[1].abs()]),
                None => [nan; 2],
            },
            cone: match pj.max_cone {
                Some(_) => pj.cone(&(kin.rotation.transpose() * u)).unwrap_or(nan),
                None => nan,
            },
        }
    })
}

/// `(value, limit, field)` of every limited joint angle of leg `i`.
fn limited(robot: &Robot, i: usize, v: &LegJointValues) -> [(f64, Option<f64>, &'static str); 4] {
    let leg = &robot.legs()[i];
    let ma = leg.base_joint.max_angles;
    [
        (v.bend, leg.base_joint.max_bend, "base_joint.max_bend"),
        (v.angles[0], ma.map(|m| m[0]), "base_joint.max_angles[0]"),
        (v.angles[1], ma.map(|m| m[1]), "base_joint.max_angles[1]"),
        (
            v.cone,
            leg.platform_joint.max_cone,
            "platform_joint.max_cone",
        ),
    ]
}

/// The screened node check of the joint angles: per leg and limit kind, the exact angle
/// (as [`joint_values`] computes it) only where the screen does not pass the direction,
/// folded into the segment's worst values `worst`.
fn screened_joint_values(robot: &Robot, kin: &Kinematics, sc: &Screens, worst: &mut [[f64; 4]; 6]) {
    for (i, leg) in robot.legs().iter().enumerate() {
        let u = kin.legs[i].unit;
        let (bj, pj) = (&leg.base_joint, &leg.platform_joint);
        let a = &mut worst[i];
        if bj.max_bend.is_some() && !sc.base[i].bend_within(&u) {
            if let Some(v) = bj.bend(&u) {
                a[0] = a[0].max(v);
            }
        }
        if bj.max_angles.is_some() && !sc.base[i].angles_within(bj, &u) {
            if let Some(v) = bj.joint_angles(&u) {
                a[1] = a[1].max(v[0].abs());
                a[2] = a[2].max(v[1].abs());
            }
        }
        if pj.max_cone.is_some() {
            let u_b = kin.rotation.transpose() * u;
            if !sc.cone[i].within(&u_b) {
                if let Some(v) = pj.cone(&u_b) {
                    a[3] = a[3].max(v);
                }
            }
        }
    }
}

/// Refuse a start or goal pose outside the joint limits or with touching legs.
pub(crate) fn check_end(robot: &Robot, kin: &Kinematics, name: &str) -> Result<(), TaskError> {
    if robot.has_joint_limits() {
        let vals = joint_values(robot, kin);
        for (i, v) in vals.iter().enumerate() {
            for (value, limit, field) in limited(robot, i, v) {
                if let Some(limit) = limit {
                    if value > limit {
                        return Err(invalid(
                            name,
                            format!(
                                "leg {}: joint angle {value:.4} rad ({:.2} deg) exceeds the robot's \
                                 legs[{i}].{field} = {limit} rad ({:.2} deg)",
                                i + 1,
                                value.to_degrees(),
                                limit.to_degrees()
                            ),
                        ));
                    }
                }
            }
        }
    }
    if robot.has_capsules() {
        for (k, c) in robot.leg_clearances(kin).iter().enumerate() {
            if let Some(c) = *c {
                if c < 0.0 {
                    let (i, j) = LEG_PAIRS[k];
                    return Err(invalid(
                        name,
                        format!(
                            "legs {} and {} interfere: their capsules overlap by {:.4} m \
                             (see legs[].lower.radius, legs[].upper.radius)",
                            i + 1,
                            j + 1,
                            -c
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Worst values per spline segment at the Simpson nodes.
#[derive(Debug, Clone)]
pub(crate) struct NodeTracker {
    joints: bool,
    capsules: bool,
    /// Per segment and leg: the largest of each limited angle.
    angles: Vec<[[f64; 4]; 6]>,
    /// Per segment and pair: the smallest clearance.
    clearance: Vec<[f64; 15]>,
    /// The screens of a tracker built by [`NodeTracker::screened`].
    screens: Option<Screens>,
}

/// Cheap conservative tests at one node margin: a node whose joint angle (clearance) is
/// certainly within (beyond) the tightened limit cannot be penalised, so its exact value
/// (`atan2`, segment distances) is not computed; it is recorded only when the screen
/// cannot tell. The penalty then equals, bit for bit, that of measuring every node: a
/// segment's worst value, when it violates the tightened limit, comes from a node the
/// screen did not pass and that was measured exactly, and when it does not, neither
/// does anything recorded.
#[derive(Debug, Clone)]
struct Screens {
    margin: f64,
    base: [dynamics::BaseJointScreen; 6],
    cone: [dynamics::ConeScreen; 6],
    /// Per pair: the tightened clearance `INTERFERENCE_MARGIN_FACTOR·margin·s`.
    clearance: [f64; 15],
    /// Pairs proven clear at an earlier node and how far their legs may move.
    cache: dynamics::ClearanceCache,
}

impl NodeTracker {
    /// `None` for a robot with neither joint limits nor capsules. Measures every node
    /// exactly (the reference for [`NodeTracker::screened`]).
    pub(crate) fn new(robot: &Robot, n_segments: usize) -> Option<Self> {
        let (joints, capsules) = (robot.has_joint_limits(), robot.has_capsules());
        (joints || capsules).then(|| Self {
            joints,
            capsules,
            angles: vec![[[f64::NEG_INFINITY; 4]; 6]; n_segments],
            clearance: vec![[f64::INFINITY; 15]; n_segments],
            screens: None,
        })
    }

    /// [`NodeTracker::new`] that skips the exact joint angles and clearances of nodes
    /// that cannot be penalised at node margin `margin`; its [`NodeTracker::penalty`] is
    /// bit for bit that of `new`'s for any margin up to `margin`.
    pub(crate) fn screened(robot: &Robot, n_segments: usize, margin: f64) -> Option<Self> {
        let mut t = Self::new(robot, n_segments)?;
        let legs = robot.legs();
        // The same expressions as the penalty's thresholds, hence the same values.
        let tight = |limit: Option<f64>| limit.map_or(f64::NAN, |l| l * (1.0 - margin));
        t.screens = Some(Screens {
            margin,
            base: std::array::from_fn(|i| {
                let bj = &legs[i].base_joint;
                let ma = bj.max_angles;
                bj.screen(
                    tight(bj.max_bend),
                    [tight(ma.map(|m| m[0])), tight(ma.map(|m| m[1]))],
                )
            }),
            cone: std::array::from_fn(|i| {
                legs[i]
                    .platform_joint
                    .screen(tight(legs[i].platform_joint.max_cone))
            }),
            clearance: std::array::from_fn(|k| {
                INTERFERENCE_MARGIN_FACTOR * margin * pair_scale(robot, k)
            }),
            cache: dynamics::ClearanceCache::default(),
        });
        Some(t)
    }

    /// Record the node at pose `x` in segment `seg` (a pose whose kinematics fail is
    /// already priced as a singular node).
    pub(crate) fn observe(&mut self, robot: &Robot, seg: usize, x: &Vector6<f64>) {
        let Ok(kin) = robot.kinematics(x) else {
            return;
        };
        self.observe_kinematics(robot, seg, &kin);
    }

    /// [`NodeTracker::observe`] with the node's kinematics already computed (by
    /// [`Robot::inverse_dynamics_with_kinematics`]).
    pub(crate) fn observe_kinematics(&mut self, robot: &Robot, seg: usize, kin: &Kinematics) {
        if self.joints {
            match &self.screens {
                None => {
                    let vals = joint_values(robot, kin);
                    for (i, v) in vals.iter().enumerate() {
                        let a = &mut self.angles[seg][i];
                        for (k, val) in [v.bend, v.angles[0], v.angles[1], v.cone]
                            .into_iter()
                            .enumerate()
                        {
                            a[k] = a[k].max(val);
                        }
                    }
                }
                Some(sc) => screened_joint_values(robot, kin, sc, &mut self.angles[seg]),
            }
        }
        if self.capsules {
            let m = &mut self.clearance[seg];
            match &mut self.screens {
                None => {
                    for (k, c) in robot.leg_clearances(kin).iter().enumerate() {
                        if let Some(c) = c {
                            m[k] = m[k].min(*c);
                        }
                    }
                }
                Some(sc) => {
                    // +∞ for pairs certainly clear of the tightened clearance: no change.
                    let c = robot.leg_clearances_below_cached(kin, &sc.clearance, &mut sc.cache);
                    for k in 0..15 {
                        m[k] = m[k].min(c[k]);
                    }
                }
            }
        }
    }

    /// Penalty of the recorded worst values, counted into `counts`.
    ///
    /// Joint angles: limit tightened to `(1 − margin)·limit`, graded by the violation over
    /// 1 % of the limit. Clearance: must be at least
    /// `INTERFERENCE_MARGIN_FACTOR·margin·s` with `s` the sum of the two legs' largest
    /// radii, graded by the violation over 1 % of `s`.
    pub(crate) fn penalty(
        &self,
        robot: &Robot,
        style: PenaltyStyle,
        margin: f64,
        counts: &mut ViolationCounts,
    ) -> f64 {
        // Scales (joint limits, radii sums) are positive, so this is the planner's rule.
        if let Some(sc) = &self.screens {
            // A larger margin tightens the limits beyond what the screens let through.
            assert!(
                margin <= sc.margin,
                "node margin {margin} above the screens' {}",
                sc.margin
            );
        }
        let pen = |violation: f64, scale: f64, weight: f64, count: &mut usize| -> f64 {
            penalty::penalty(style, weight, violation, scale, count)
        };
        let mut total = 0.0;
        for seg in 0..self.angles.len() {
            if self.joints {
                for i in 0..6 {
                    let worst = &self.angles[seg][i];
                    let dummy = LegJointValues {
                        bend: worst[0],
                        angles: [worst[1], worst[2]],
                        cone: worst[3],
                    };
                    for (value, limit, _) in limited(robot, i, &dummy) {
                        if let (Some(limit), true) = (limit, value.is_finite()) {
                            total += pen(
                                value - limit * (1.0 - margin),
                                limit,
                                JOINT_LIMIT_WEIGHT,
                                &mut counts.joints,
                            );
                        }
                    }
                }
            }
            if self.capsules {
                for k in 0..15 {
                    let c = self.clearance[seg][k];
                    if c.is_finite() {
                        let s = pair_scale(robot, k);
                        total += pen(
                            INTERFERENCE_MARGIN_FACTOR * margin * s - c,
                            s,
                            INTERFERENCE_WEIGHT,
                            &mut counts.interference,
                        );
                    }
                }
            }
        }
        total
    }
}

/// The worst sample of one joint-angle limit kind over the dense check: the sample and
/// leg with the smallest margin `limit − value`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointWorst {
    /// The angle there, rad.
    pub value: f64,
    /// That leg's limit, rad.
    pub limit: f64,
    /// `limit − value`, rad (negative = violated).
    pub margin: f64,
    /// Leg, 1-based.
    pub leg: usize,
    /// Time, s.
    pub t: f64,
}

/// `check.joints` of `summary.json`: per limit kind, the worst over every sample and leg
/// with that limit (absent kinds are not limited on this robot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointsCheck {
    /// Base universal joints' bend (angle from the neutral direction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_bend: Option<JointWorst>,
    /// Base joints' first angle `|Δα|` (about the first axis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_angle_first: Option<JointWorst>,
    /// Base joints' second angle `|Δβ|` (about the second axis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_angle_second: Option<JointWorst>,
    /// Platform spherical joints' cone angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub platform_cone: Option<JointWorst>,
}

/// `check.interference` of `summary.json`: the smallest clearance between two legs'
/// capsules over every sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InterferenceCheck {
    /// Smallest clearance (segment distance minus radii), m.
    pub value: f64,
    /// Its margin to touching (the clearance itself, the limit being 0), m.
    pub margin: f64,
    /// The pair of legs, 1-based.
    pub pair: [usize; 2],
    /// Time, s.
    pub t: f64,
}

/// One sample's machine values for [`dense`]: joint angles (robots with joint limits) and
/// leg clearances (robots with capsules).
struct RowMachineValues {
    joints: Option<[LegJointValues; 6]>,
    clearances: Option<[Option<f64>; 15]>,
}

/// Dense check of the machine limits over the sampled rows; violations are appended.
pub(crate) fn dense(
    robot: &Robot,
    rows: &[EvaluatedRow],
    violations: &mut Vec<String>,
) -> (Option<JointsCheck>, Option<InterferenceCheck>) {
    let mut joints = robot.has_joint_limits().then_some(JointsCheck {
        base_bend: None,
        base_angle_first: None,
        base_angle_second: None,
        platform_cone: None,
    });
    let mut inter: Option<InterferenceCheck> = None;
    let capsules = robot.has_capsules();
    if joints.is_none() && !capsules {
        return (None, None);
    }
    // The per-sample values (kinematics, joint angles, clearances) in parallel, collected
    // in time order; the worst values are then folded in that order, as one sequential
    // pass would: the same result for any thread count.
    let per_row: Vec<Option<RowMachineValues>> = rows
        .par_iter()
        .map(|r| {
            let kin = robot.kinematics(&r.row.x).ok()?;
            Some(RowMachineValues {
                joints: joints.is_some().then(|| joint_values(robot, &kin)),
                clearances: capsules.then(|| robot.leg_clearances(&kin)),
            })
        })
        .collect();
    for (r, values) in rows.iter().zip(&per_row) {
        let Some(values) = values else {
            continue;
        };
        let t = r.row.t;
        if let (Some(j), Some(vals)) = (&mut joints, &values.joints) {
            for (i, v) in vals.iter().enumerate() {
                let slots = [
                    &mut j.base_bend,
                    &mut j.base_angle_first,
                    &mut j.base_angle_second,
                    &mut j.platform_cone,
                ];
                for (slot, (value, limit, _)) in slots.into_iter().zip(limited(robot, i, v)) {
                    if let Some(limit) = limit {
                        let margin = limit - value;
                        if slot.is_none_or(|w| margin < w.margin) {
                            *slot = Some(JointWorst {
                                value,
                                limit,
                                margin,
                                leg: i + 1,
                                t,
                            });
                        }
                    }
                }
            }
        }
        if let Some(clearances) = &values.clearances {
            for (k, c) in clearances.iter().enumerate() {
                if let Some(c) = *c {
                    if inter.is_none_or(|w| c < w.value) {
                        let (i, j) = LEG_PAIRS[k];
                        inter = Some(InterferenceCheck {
                            value: c,
                            margin: c,
                            pair: [i + 1, j + 1],
                            t,
                        });
                    }
                }
            }
        }
    }
    if let Some(j) = &joints {
        let kinds = [
            ("base joint bend", j.base_bend),
            ("base joint first angle", j.base_angle_first),
            ("base joint second angle", j.base_angle_second),
            ("platform joint cone", j.platform_cone),
        ];
        for (name, w) in kinds {
            if let Some(w) = w {
                // Same relative tolerance as the chapter's limits (1e-9 of the limit).
                if w.margin < -1e-9 * w.limit {
                    violations.push(format!(
                        "{name}: {:.4} rad ({:.2} deg) at t = {:.3} s on leg {} exceeds the limit {:.4} rad by {:.4} rad",
                        w.value,
                        w.value.to_degrees(),
                        w.t,
                        w.leg,
                        w.limit,
                        -w.margin
                    ));
                }
            }
        }
    }
    if let Some(w) = &inter {
        if w.value < -INTERFERENCE_TOLERANCE {
            violations.push(format!(
                "legs {} and {} interfere at t = {:.3} s: capsules overlap by {:.4} m",
                w.pair[0], w.pair[1], w.t, -w.value
            ));
        }
    }
    (joints, inter)
}

#[cfg(test)]
mod tests;
