//! The problem of the reconstruction: the printed robot, the chapter's path and limits
//! (Section 4.1), and the criteria a candidate is assessed against.
//!
//! **Architecture Invariant:** this module imports no other module of `signs` but the
//! scan and the sign space; the parent, the enumeration and the report import from it.

use anyhow::{Context, Result, bail};
use dynamics::nalgebra::Vector6;
use dynamics::{LegSpin, Robot, RobotSpec};

use super::scan::{StraightPath, bisect, leg_vectors, sign_changes};
use super::space::{Points, SignSpace};
use crate::paths::workspace_root;

/// The printed robot, workspace-relative.
pub(super) const PRINTED_FILE: &str = "data/robots/chapter-as-printed.json";
/// The reconstructed robot, workspace-relative.
pub(super) const OUTPUT_FILE: &str = "data/robots/chapter-no-spin.json";
/// `name` of the reconstructed robot file.
pub(super) const NAME: &str = "chapter example (Section 4.1) with minus signs reconstructed by \
                    `cargo xtask signs` (see docs/reproduction.md), gravity -z, \
                    leg spin neglected as in the chapter's Eq. 7";

/// Start pose `x_0` (Section 4.1).
pub(super) const X0: [f64; 6] = [1.6, 0.2, 0.6, 0.0, 0.0, 0.0];
/// End pose `x_f` (Section 4.1).
pub(super) const XF: [f64; 6] = [0.8, 0.1, 0.4, 0.0, 0.0, 0.0];
/// Leg length limits `l_min`, `l_max`, m.
pub(super) const L_MIN: f64 = 0.2;
/// See [`L_MIN`].
pub(super) const L_MAX: f64 = 3.0;
/// Actuator force bound `f_max`, N (Eq. 25).
pub(super) const F_MAX: f64 = 2500.0;
/// Grid intervals along the path for stages (c), (b2) and the crossing brackets.
pub(super) const GRID: usize = 64;
/// Stage (b2): minimum `|det|` at each end relative to the largest `|det|` on the grid.
pub(super) const END_DET_FRACTION: f64 = 0.1;
/// How many runners-up the report lists.
pub(super) const SHOW_RUNNERS_UP: usize = 10;

/// The pose at `s` on the straight path, `x_0 (1 − s) + x_f s`.
pub(super) fn pose(s: f64) -> Vector6<f64> {
    Vector6::from(X0) * (1.0 - s) + Vector6::from(XF) * s
}

/// The printed robot, its sign space and the path.
pub(super) struct Setup {
    pub(super) printed: RobotSpec,
    pub(super) space: SignSpace,
    pub(super) path: StraightPath,
    pub(super) upper_length: f64,
}

impl Setup {
    pub(super) fn load() -> Result<Self> {
        let file = workspace_root().join(PRINTED_FILE);
        let robot = Robot::from_file(&file).with_context(|| format!("{}", file.display()))?;
        let printed = robot.spec().clone();
        let (base, platform) = points_of(&printed)?;
        let upper_length = printed.legs[0].upper.length;
        if printed.legs.iter().any(|l| l.upper.length != upper_length) {
            bail!("the legs' upper lengths differ; the stroke report assumes one l_i2");
        }
        if X0[3..] != [0.0; 3] || XF[3..] != [0.0; 3] {
            bail!("the fast path scan assumes zero orientation at both ends");
        }
        Ok(Self {
            space: SignSpace::new(&base, &platform),
            path: StraightPath {
                start: [X0[0], X0[1], X0[2]],
                end: [XF[0], XF[1], XF[2]],
            },
            upper_length,
            printed,
        })
    }

    /// The robot description of candidate `code`: the printed one with signed points.
    pub(super) fn spec(&self, code: u32) -> RobotSpec {
        let (base, platform) = self.space.apply(code);
        let mut spec = self.printed.clone();
        spec.name = Some(NAME.to_string());
        // The chapter's model (Eq. 7, no leg spin); see docs/reproduction.md.
        spec.leg_spin = LegSpin::Neglected;
        spec.base_points = base.to_vec();
        spec.platform_points = platform.to_vec();
        spec
    }

    /// Both ends within `[lo, hi]` for `l_i − offset`.
    pub(super) fn ends_within(&self, code: u32, offset: f64) -> bool {
        let (a, b) = self.space.apply(code);
        [self.path.start, self.path.end].iter().all(|&p| {
            leg_vectors(&a, &b, p).iter().all(|v| {
                let l = v.norm() - offset;
                (L_MIN..=L_MAX).contains(&l)
            })
        })
    }
}

pub(super) fn points_of(spec: &RobotSpec) -> Result<(Points, Points)> {
    let six = |v: &Vec<[f64; 3]>, what: &str| -> Result<Points> {
        v.clone()
            .try_into()
            .map_err(|_| anyhow::anyhow!("{what}: expected six points"))
    };
    Ok((
        six(&spec.base_points, "base_points")?,
        six(&spec.platform_points, "platform_points")?,
    ))
}

/// One end pose of a robot, from the `dynamics` crate.
#[derive(Debug, Clone)]
pub(super) struct End {
    pub(super) x: Vector6<f64>,
    pub(super) det: f64,
    pub(super) cond: f64,
    pub(super) lengths: Vector6<f64>,
    pub(super) strokes: Vector6<f64>,
    /// Static actuator forces (zero velocity and acceleration), N.
    pub(super) forces: Vector6<f64>,
}

/// A robot checked against the criteria with the `dynamics` crate only.
#[derive(Debug, Clone)]
pub(super) struct Assessment {
    /// `det(Jacob)` on the grid `s_k = k / GRID`.
    pub(super) dets: Vec<f64>,
    /// Where `det` changes sign, by bisection inside each grid bracket.
    pub(super) crossings: Vec<f64>,
    /// `x_0` and `x_f`.
    pub(super) ends: [End; 2],
}

impl Assessment {
    pub(super) fn new(robot: &Robot) -> Result<Self> {
        let det = |s: f64| -> Result<f64> { Ok(robot.kinematics(&pose(s))?.det()) };
        let dets = (0..=GRID)
            .map(|k| det(k as f64 / GRID as f64))
            .collect::<Result<Vec<f64>>>()
            .context("kinematics along the straight path")?;
        let crossings = sign_changes(&dets)
            .into_iter()
            .map(|(j, k)| {
                let f = |s: f64| det(s).unwrap_or(f64::NAN);
                bisect(f, j as f64 / GRID as f64, k as f64 / GRID as f64)
            })
            .collect();
        let end = |x: Vector6<f64>| -> Result<End> {
            let kin = robot.kinematics(&x)?;
            let zero = Vector6::zeros();
            let id = robot.inverse_dynamics(&x, &zero, &zero)?;
            Ok(End {
                x,
                det: kin.det(),
                cond: kin.condition_number(),
                lengths: kin.lengths(),
                strokes: kin.strokes(),
                forces: id.forces,
            })
        };
        Ok(Self {
            dets,
            crossings,
            ends: [end(pose(0.0))?, end(pose(1.0))?],
        })
    }

    pub(super) fn max_abs_det(&self) -> f64 {
        self.dets.iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// The criteria this robot violates (empty: it is a valid reconstruction).
    pub(super) fn violations(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.crossings.is_empty() {
            out.push("det(Jacob) does not change sign inside the straight path".into());
        }
        if !self.crossings.len().is_multiple_of(2)
            || (self.ends[0].det > 0.0) != (self.ends[1].det > 0.0)
        {
            out.push(
                "det(Jacob) has opposite signs at x_0 and x_f: every path between them is singular"
                    .into(),
            );
        }
        let max_det = self.max_abs_det();
        for (name, e) in ["x_0", "x_f"].iter().zip(&self.ends) {
            if e.lengths.iter().any(|l| !(L_MIN..=L_MAX).contains(l)) {
                out.push(format!(
                    "{name}: a leg length is outside [{L_MIN}, {L_MAX}] m"
                ));
            }
            if !(e.det.abs() >= END_DET_FRACTION * max_det) {
                out.push(format!(
                    "{name}: |det| = {:e} is below {END_DET_FRACTION} of the path's max {max_det:e}",
                    e.det.abs()
                ));
            }
            if !(e.forces.amax() <= F_MAX) {
                out.push(format!(
                    "{name}: static force {:.1} N exceeds f_max = {F_MAX} N",
                    e.forces.amax()
                ));
            }
        }
        out
    }
}
