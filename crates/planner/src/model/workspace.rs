//! The search box `"search": {"box": "workspace"}` (the default): the box of the free
//! control points derived from the machine's reachable workspace instead of a fixed
//! widening of start and goal.
//!
//! A position `p` is *reachable* at orientation `R` when every leg length
//! `|p + R a_i − b_i|` (or stroke, as `limits.length_applies_to` says) is within
//! `[l_min, l_max]`, the kinematics exist there and `det(Jacob)` has the start's sign (the
//! region on the other side of the singularity surface cannot be entered). The reachable
//! set lies inside the intersection of the six balls of radius `l_max` around
//! `b_i − R a_i`, whose bounding box is exact and cheap; inside it a grid of
//! [`POSITION_GRID`]³ points is tested, and the position box is the bounding box of the
//! reachable grid points widened by one grid cell on every side (so a reachable region
//! between grid points is not cut off), clipped to the balls' box. It is computed for the
//! start's and the goal's orientation and the union taken.
//!
//! Angles (varied orientation): for each angle, the values on a grid of
//! [`ANGLE_GRID`] points over its domain (`θ` inside `(−π/2, π/2)`, where `C_L` is
//! invertible; `ψ`, `φ` over `[−π, π]`) at which some position of a coarse grid is
//! reachable with the other two angles at their start (or goal) values; the range is that
//! set's hull widened by one grid cell. Joint limits and leg interference are not used
//! for the box: they are path constraints priced by the penalties.
//!
//! The box always contains the start and the goal.

use dynamics::Robot;
use dynamics::nalgebra::{Vector3, Vector6};

use task::{LengthMeasure, Task};

/// Grid points per axis when sampling the positions (21³ ≈ 9,300 poses per orientation:
/// a few milliseconds, and one cell is under 5 % of the balls' box).
pub const POSITION_GRID: usize = 21;
/// Grid points over each angle's domain (one cell ≈ 7.5°).
pub const ANGLE_GRID: usize = 49;
/// Grid points per axis of the coarse position grid used to decide whether an
/// orientation has a non-empty workspace.
const COARSE_GRID: usize = 9;
/// Distance kept from `θ = ±π/2` (the Euler angles' gimbal lock, where `C_L` is
/// singular), rad.
const THETA_GUARD: f64 = 0.05;

/// `[lower, upper]` per coordinate of one free control point (3 or 6 long).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PointBox {
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
}

/// Leg-length bounds as whole-leg lengths (strokes shifted by the upper segment).
fn leg_bounds(robot: &Robot, task: &Task) -> [[f64; 2]; 6] {
    let lim = task.limits;
    std::array::from_fn(|i| {
        let off = match lim.length_applies_to {
            LengthMeasure::Leg => 0.0,
            LengthMeasure::Stroke => robot.legs()[i].upper_length,
        };
        [lim.l_min + off, lim.l_max + off]
    })
}

/// Centres `b_i − R a_i` of the leg-length shells at orientation `angles`.
fn centres(robot: &Robot, angles: [f64; 3]) -> [Vector3<f64>; 6] {
    let r = geometry::rotation_zyx(angles[0], angles[1], angles[2]);
    std::array::from_fn(|i| robot.base_points()[i] - r * robot.platform_points()[i])
}

/// The exact bounding box of the intersection of the outer balls (`None` if empty).
fn balls_box(c: &[Vector3<f64>; 6], b: &[[f64; 2]; 6]) -> Option<([f64; 3], [f64; 3])> {
    let mut lo = [f64::NEG_INFINITY; 3];
    let mut hi = [f64::INFINITY; 3];
    for i in 0..6 {
        for k in 0..3 {
            lo[k] = lo[k].max(c[i][k] - b[i][1]);
            hi[k] = hi[k].min(c[i][k] + b[i][1]);
        }
    }
    (0..3).all(|k| lo[k] < hi[k]).then_some((lo, hi))
}

/// Whether position `p` at orientation `angles` is reachable (see the module docs).
#[cfg(test)]
fn reachable(robot: &Robot, task: &Task, det_sign: f64, p: [f64; 3], angles: [f64; 3]) -> bool {
    let b = leg_bounds(robot, task);
    let c = centres(robot, angles);
    reachable_with(robot, &b, &c, det_sign, p, angles)
}

fn reachable_with(
    robot: &Robot,
    b: &[[f64; 2]; 6],
    c: &[Vector3<f64>; 6],
    det_sign: f64,
    p: [f64; 3],
    angles: [f64; 3],
) -> bool {
    let pv = Vector3::from(p);
    for i in 0..6 {
        let l = (pv - c[i]).norm();
        if l < b[i][0] || l > b[i][1] {
            return false;
        }
    }
    let x = Vector6::new(p[0], p[1], p[2], angles[0], angles[1], angles[2]);
    robot.kinematics(&x).is_ok_and(|k| k.det() * det_sign > 0.0)
}

fn grid_value(lo: f64, hi: f64, n: usize, k: usize) -> f64 {
    lo + (hi - lo) * k as f64 / (n - 1) as f64
}

/// The position box at one orientation (`None` when no grid point is reachable).
fn position_box(
    robot: &Robot,
    b: &[[f64; 2]; 6],
    det_sign: f64,
    angles: [f64; 3],
) -> Option<([f64; 3], [f64; 3])> {
    let c = centres(robot, angles);
    let (lo, hi) = balls_box(&c, b)?;
    let n = POSITION_GRID;
    let cell: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) / (n - 1) as f64);
    let mut found_lo = [f64::INFINITY; 3];
    let mut found_hi = [f64::NEG_INFINITY; 3];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = [
                    grid_value(lo[0], hi[0], n, i),
                    grid_value(lo[1], hi[1], n, j),
                    grid_value(lo[2], hi[2], n, k),
                ];
                if reachable_with(robot, b, &c, det_sign, p, angles) {
                    for a in 0..3 {
                        found_lo[a] = found_lo[a].min(p[a]);
                        found_hi[a] = found_hi[a].max(p[a]);
                    }
                }
            }
        }
    }
    if !found_lo[0].is_finite() {
        return None;
    }
    Some((
        std::array::from_fn(|a| (found_lo[a] - cell[a]).max(lo[a])),
        std::array::from_fn(|a| (found_hi[a] + cell[a]).min(hi[a])),
    ))
}

/// Whether some position of a coarse grid over `within` is reachable at `angles`.
fn orientation_has_workspace(
    robot: &Robot,
    b: &[[f64; 2]; 6],
    det_sign: f64,
    angles: [f64; 3],
    within: &([f64; 3], [f64; 3]),
) -> bool {
    let c = centres(robot, angles);
    let n = COARSE_GRID;
    let (lo, hi) = within;
    (0..n * n * n).any(|q| {
        let (i, j, k) = (q / (n * n), (q / n) % n, q % n);
        let p = [
            grid_value(lo[0], hi[0], n, i),
            grid_value(lo[1], hi[1], n, j),
            grid_value(lo[2], hi[2], n, k),
        ];
        reachable_with(robot, b, &c, det_sign, p, angles)
    })
}

/// The box of one free control point (3 coordinates, or 6 for a varied orientation).
pub(crate) fn point_box(robot: &Robot, task: &Task, dim: usize, det_sign: f64) -> PointBox {
    let b = leg_bounds(robot, task);
    let ends = [task.start, task.goal];
    let ang = |x: &[f64; 6]| [x[3], x[4], x[5]];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for x in &ends {
        if let Some((l, h)) = position_box(robot, &b, det_sign, ang(x)) {
            for a in 0..3 {
                lo[a] = lo[a].min(l[a]);
                hi[a] = hi[a].max(h[a]);
            }
        }
    }
    for x in &ends {
        for a in 0..3 {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    let mut lower = lo.to_vec();
    let mut upper = hi.to_vec();
    if dim == 6 {
        let within = (lo, hi);
        for c in 0..3 {
            let (dlo, dhi) = if c == 1 {
                (
                    -std::f64::consts::FRAC_PI_2 + THETA_GUARD,
                    std::f64::consts::FRAC_PI_2 - THETA_GUARD,
                )
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            let n = ANGLE_GRID;
            let cell = (dhi - dlo) / (n - 1) as f64;
            let mut alo = f64::INFINITY;
            let mut ahi = f64::NEG_INFINITY;
            for k in 0..n {
                let a = grid_value(dlo, dhi, n, k);
                let ok = ends.iter().any(|x| {
                    let mut angles = ang(x);
                    angles[c] = a;
                    orientation_has_workspace(robot, &b, det_sign, angles, &within)
                });
                if ok {
                    alo = alo.min(a);
                    ahi = ahi.max(a);
                }
            }
            for x in &ends {
                alo = alo.min(x[3 + c]);
                ahi = ahi.max(x[3 + c]);
            }
            lower.push((alo - cell).max(dlo.min(alo)));
            upper.push((ahi + cell).min(dhi.max(ahi)));
        }
    }
    PointBox { lower, upper }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::problem::Problem;

    fn chapter_task(goal: &str, extra: &str) -> (Task, Robot) {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": {goal}{extra}}}"#,
            dir.join("robots/chapter.json").display()
        );
        let task: Task = Task::parse(&text).unwrap();
        let robot = Robot::from_file(&task.robot).unwrap();
        (task, robot)
    }

    /// Deterministic pseudo-random numbers in [0, 1) (SplitMix64), so the property test
    /// needs no extra dependency and is reproducible.
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn box_contains_the_ends_and_every_reachable_point_and_is_tight() {
        let (task, robot) = chapter_task("[0.8, 0.1, 0.4, 0, 0, 0]", "");
        let det_sign = robot
            .kinematics(&Vector6::from(task.start))
            .unwrap()
            .det()
            .signum();
        let bx = point_box(&robot, &task, 3, det_sign);
        for x in [task.start, task.goal] {
            for a in 0..3 {
                assert!(
                    bx.lower[a] <= x[a] && x[a] <= bx.upper[a],
                    "end outside box"
                );
            }
        }
        // Containment: random points of the (exact) balls' box that lie outside the
        // workspace box are never reachable.
        let b = leg_bounds(&robot, &task);
        let angles = [0.0; 3];
        let (blo, bhi) = balls_box(&centres(&robot, angles), &b).unwrap();
        let mut s = 7u64;
        let (mut outside, mut inside, mut inside_reachable) = (0, 0, 0);
        for _ in 0..20_000 {
            let p: [f64; 3] = std::array::from_fn(|a| blo[a] + (bhi[a] - blo[a]) * uniform(&mut s));
            let r = reachable(&robot, &task, det_sign, p, angles);
            let in_box = (0..3).all(|a| bx.lower[a] <= p[a] && p[a] <= bx.upper[a]);
            if in_box {
                inside += 1;
                inside_reachable += usize::from(r);
            } else {
                outside += 1;
                assert!(!r, "reachable point {p:?} outside the workspace box {bx:?}");
            }
        }
        assert!(
            outside > 0,
            "the balls' box must be larger than the workspace box"
        );
        // The box is a bounding box of a round set, not the set: we claim only that a
        // fair share of it is reachable (measured: about half), not that unreachable
        // points are rare. 25 % is far below the measured share and far above what a
        // box that ignored the det sign (twice as tall) would give.
        assert!(
            inside_reachable * 4 > inside,
            "only {inside_reachable} of {inside} points in the box are reachable"
        );
        // Tightness: on every face there is a reachable point within 1.5 grid cells.
        let cell: [f64; 3] =
            std::array::from_fn(|a| (bhi[a] - blo[a]) / (POSITION_GRID - 1) as f64);
        for a in 0..3 {
            for (face, dir) in [(bx.lower[a], 1.0), (bx.upper[a], -1.0)] {
                let mut hit = false;
                for _ in 0..40_000 {
                    let mut p: [f64; 3] = std::array::from_fn(|k| {
                        bx.lower[k] + (bx.upper[k] - bx.lower[k]) * uniform(&mut s)
                    });
                    p[a] = face + dir * 1.5 * cell[a] * uniform(&mut s);
                    if reachable(&robot, &task, det_sign, p, angles) {
                        hit = true;
                        break;
                    }
                }
                assert!(hit, "no reachable point near face {a} at {face}");
            }
        }
    }

    #[test]
    fn varied_orientation_box_has_angles_around_the_ends() {
        let (task, robot) =
            chapter_task("[0.8, 0.1, 0.4, 0, 0, 0]", r#", "orientation": "varied""#);
        let p = Problem::new(task.clone(), robot).unwrap();
        let b = p.bounds();
        for k in 0..6 {
            for x in [task.start, task.goal] {
                assert!(b.lower()[k] <= x[k] && x[k] <= b.upper()[k]);
            }
        }
        // Some rotation is reachable about every axis (the chapter robot tilts and twists
        // by tens of degrees): the angle ranges are not degenerate.
        for k in 3..6 {
            assert!(b.upper()[k] - b.lower()[k] > 0.2, "angle {k}: {b:?}");
        }
        // θ stays clear of the gimbal lock.
        assert!(b.lower()[4] > -std::f64::consts::FRAC_PI_2);
        assert!(b.upper()[4] < std::f64::consts::FRAC_PI_2);
    }
}
