//! Leg interference: each leg segment with a `radius` is a capsule (the points within the
//! radius of a line segment), and two legs interfere when any capsule of one touches any
//! capsule of the other. The clearance of a pair of legs is the smallest distance between
//! their segments minus the two radii (negative = the capsules overlap).
//!
//! Capsules along the leg (N frame), with `u` the unit leg direction, `l` the leg length
//! and `l_1 = l − l_2` the stroke, and every distance along the leg clamped to `[0, l]`
//! (a leg's body lies between its two joints; the clamp only matters for a leg shorter
//! than its upper segment, `l_1 < 0`, which no real leg can be but the chapter's robot is
//! at some poses):
//! - lower segment (the cylinder housing): from the base joint `a_i` to `a_i + L u`,
//!   `L = legs[i].lower.length` if the file gives it, else `l_1` (the housing reaches the
//!   upper segment's origin `A_i2`: the shortest housing the model allows);
//! - upper segment (the rod): from `A_i2 = a_i + l_1 u` to the platform joint `B_i`
//!   (length `l_2`).
//!
//! When a leg's two capsules have the same radius and the housing ends where the rod
//! begins (no `lower.length`), they are one capsule from `a_i` to `B_i`, and are measured
//! as one (the distance to a union of segments is the smaller distance).

use nalgebra::Vector3;

use crate::kinematics::Kinematics;
use crate::robot::Robot;

/// The 15 pairs `(i, j)`, `i < j`, of legs (0-based), in the order
/// [`Robot::leg_clearances`] returns them.
pub const LEG_PAIRS: [(usize, usize); 15] = {
    let mut out = [(0, 0); 15];
    let mut k = 0;
    let mut i = 0;
    while i < 6 {
        let mut j = i + 1;
        while j < 6 {
            out[k] = (i, j);
            k += 1;
            j += 1;
        }
        i += 1;
    }
    out
};

/// One leg segment as a capsule, N frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// Leg, 0-based.
    pub leg: usize,
    /// Upper segment (the rod) rather than the lower (the housing).
    pub upper: bool,
    /// One end of the axis, m.
    pub start: Vector3<f64>,
    /// The other end, m.
    pub end: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

/// Exact smallest distance between the segments `[p1, q1]` and `[p2, q2]` (either may be
/// a point): the closest points of the two lines, clamped to the segments with the
/// other's parameter recomputed after each clamp, which is exact for segments.
pub fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    segment_distance_squared(p1, q1, p2, q2).sqrt()
}

/// The square of [`segment_distance`], bit for bit (that is its square root): compare it
/// with a squared threshold to skip the root.
pub fn segment_distance_squared(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    squared_distance(p1, &d1, d1.norm_squared(), p2, &d2, d2.norm_squared())
}

/// The body of [`segment_distance_squared`] with each segment's direction `d = q − p`
/// and squared length `|d|²` given, so that a capsule met in five pairs computes them
/// once (the same expressions, so the same bits).
#[inline]
fn squared_distance(
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
    a: f64,
    p2: &Vector3<f64>,
    d2: &Vector3<f64>,
    e: f64,
) -> f64 {
    // Squared lengths below (1e-12 m)² are points.
    const POINT: f64 = 1e-24;
    let r = p1 - p2;
    let f = d2.dot(&r);
    let (s, t) = if a <= POINT && e <= POINT {
        (0.0, 0.0)
    } else if a <= POINT {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= POINT {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            // Parallel (denom = 0): any s gives the line distance; take s = 0 and let the
            // clamps below find the closest pair.
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t0 > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s0, t0)
            }
        }
    };
    (p1 + d1 * s - (p2 + d2 * t)).norm_squared()
}

/// Absolute slack, m, of the whole-leg lower bound in [`Robot::leg_clearances_below`]:
/// it covers the round-off between a capsule's computed ends and the leg's own segment
/// and of the sums and roots of lengths, all below 1e-12 m for coordinates within
/// `MAX_ABS_COORDINATE` (1 km, `validate.rs`); 1 nm is far above that and far below any
/// clearance that matters.
pub const CLEARANCE_BOUND_SLACK: f64 = 1e-9;

/// A measured capsule with its axis direction and squared length (hot-path form).
#[derive(Clone, Copy)]
struct Axis {
    start: Vector3<f64>,
    dir: Vector3<f64>,
    len2: f64,
    radius: f64,
}

impl Axis {
    #[inline]
    fn new(start: Vector3<f64>, end: Vector3<f64>, radius: f64) -> Self {
        let dir = end - start;
        Self {
            start,
            dir,
            len2: dir.norm_squared(),
            radius,
        }
    }
}

/// `d² > (needed + slack)²`, i.e. a distance whose square is `d2` certainly exceeds
/// `needed` after round-off (never true for `needed` that is not finite or `<= −slack`).
#[inline]
fn certainly_beyond(d2: f64, needed: f64) -> bool {
    let t = needed + CLEARANCE_BOUND_SLACK;
    t > 0.0 && t.is_finite() && d2 > t * t
}

impl Robot {
    /// Whether any leg segment has a radius (the interference check applies).
    pub fn has_capsules(&self) -> bool {
        self.legs
            .iter()
            .any(|l| l.lower_radius.is_some() || l.upper_radius.is_some())
    }

    /// The capsules of every segment that has a radius: `[lower, upper]` per leg.
    pub fn capsules(&self, kin: &Kinematics) -> [[Option<Capsule>; 2]; 6] {
        let mut out = [[None; 2]; 6];
        for (i, leg) in self.legs.iter().enumerate() {
            let geo = &kin.legs[i];
            let a = self.base[i];
            let u = geo.unit;
            let along = |s: f64| a + u * s.clamp(0.0, geo.length);
            if let Some(radius) = leg.lower_radius {
                out[i][0] = Some(Capsule {
                    leg: i,
                    upper: false,
                    start: a,
                    end: along(leg.lower_length.unwrap_or(geo.stroke)),
                    radius,
                });
            }
            if let Some(radius) = leg.upper_radius {
                out[i][1] = Some(Capsule {
                    leg: i,
                    upper: true,
                    start: along(geo.stroke),
                    end: a + geo.vector,
                    radius,
                });
            }
        }
        out
    }

    /// The capsules to measure per leg: [`Robot::capsules`], with the two merged into one
    /// when they have the same radius and meet (no `lower.length`).
    fn measured_capsules(&self, kin: &Kinematics) -> [[Option<Capsule>; 2]; 6] {
        let mut caps = self.capsules(kin);
        for (i, leg) in self.legs.iter().enumerate() {
            if let [Some(lo), Some(up)] = caps[i] {
                if leg.lower_length.is_none() && lo.radius == up.radius {
                    caps[i] = [Some(Capsule { end: up.end, ..lo }), None];
                }
            }
        }
        caps
    }

    /// Clearance of each pair of legs ([`LEG_PAIRS`] order): the smallest distance between
    /// a capsule of one and a capsule of the other minus their radii, m; `None` when one of
    /// the two legs has no capsule.
    pub fn leg_clearances(&self, kin: &Kinematics) -> [Option<f64>; 15] {
        let caps = self.measured_capsules(kin);
        let mut out = [None; 15];
        for (k, &(i, j)) in LEG_PAIRS.iter().enumerate() {
            let mut best: Option<f64> = None;
            for ci in caps[i].iter().flatten() {
                for cj in caps[j].iter().flatten() {
                    let d = segment_distance(&ci.start, &ci.end, &cj.start, &cj.end)
                        - ci.radius
                        - cj.radius;
                    best = Some(best.map_or(d, |b| b.min(d)));
                }
            }
            out[k] = best;
        }
        out
    }

    /// [`Robot::leg_clearances`] where it matters for a threshold: `out[k]` is that
    /// clearance, bit for bit, whenever it exists and is below `bound[k]`; otherwise
    /// `out[k] >= bound[k]` (`+∞` when a leg of the pair has no capsule or the pair was
    /// skipped). The planner's node check needs only the clearances below its threshold.
    ///
    /// Every capsule lies on its leg's segment from base joint to platform joint, so the
    /// distance of two legs' segments minus their largest radii bounds the pair's
    /// clearance from below; when it clears `bound[k]` (with [`CLEARANCE_BOUND_SLACK`])
    /// the up to four capsule pairs are not measured. Each capsule's axis is prepared once,
    /// not once per pair. Stateless: [`Robot::leg_clearances_below_cached`] with a fresh
    /// cache.
    pub fn leg_clearances_below(&self, kin: &Kinematics, bound: &[f64; 15]) -> [f64; 15] {
        self.leg_clearances_below_cached(kin, bound, &mut ClearanceCache::default())
    }

    /// [`Robot::leg_clearances_below`] (the same guarantee, for any sequence of poses)
    /// that also skips the legs' segment distance where `cache` proves the pair clear:
    /// the base joints are fixed, so between two poses a leg's segment moves by at most
    /// `|Δ(leg vector)|`, and two legs whose segments were `w` apart at the pose the
    /// cache remembers for the pair are at least `w − |Δv_i| − |Δv_j|` apart now. Along a
    /// path (the planner's nodes, in order) pairs far apart are then measured once in a
    /// while rather than at every node. Use one cache per robot and bound.
    pub fn leg_clearances_below_cached(
        &self,
        kin: &Kinematics,
        bound: &[f64; 15],
        cache: &mut ClearanceCache,
    ) -> [f64; 15] {
        // Per leg: its largest radius (`None` without capsules), and whether it is
        // measured as one capsule from base joint to platform joint (as
        // `measured_capsules` merges them).
        let max_radius: [Option<f64>; 6] = std::array::from_fn(|i| {
            let l = &self.legs[i];
            match (l.lower_radius, l.upper_radius) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            }
        });
        let whole_capsule: [bool; 6] = std::array::from_fn(|i| {
            let l = &self.legs[i];
            l.lower_length.is_none() && l.lower_radius.is_some() && l.lower_radius == l.upper_radius
        });
        let mut out = [f64::INFINITY; 15];
        let mut axes: Option<[[Option<Axis>; 2]; 6]> = None;
        for (k, &(i, j)) in LEG_PAIRS.iter().enumerate() {
            let (Some(ri), Some(rj)) = (max_radius[i], max_radius[j]) else {
                continue; // a leg without capsules
            };
            let (vi, vj) = (kin.legs[i].vector, kin.legs[j].vector);
            let needed = bound[k] + ri + rj;
            if let Some(r) = &cache.pairs[k] {
                if r.needed == needed
                    && (vi - r.vi).norm_squared().max((vj - r.vj).norm_squared()) < r.quarter2
                {
                    continue;
                }
            }
            let wi = Axis::new(self.base[i], self.base[i] + vi, ri);
            let wj = Axis::new(self.base[j], self.base[j] + vj, rj);
            let d2 = squared_distance(&wi.start, &wi.dir, wi.len2, &wj.start, &wj.dir, wj.len2);
            // Remember the pair while its legs may move by half its margin each.
            let budget = d2.sqrt() - (needed + CLEARANCE_BOUND_SLACK);
            cache.pairs[k] = (budget > 0.0 && budget.is_finite()).then_some(PairMemo {
                vi,
                vj,
                needed,
                quarter2: 0.25 * budget * budget,
            });
            if certainly_beyond(d2, needed) {
                continue;
            }
            if whole_capsule[i] && whole_capsule[j] {
                // Both legs are one capsule from base joint to platform joint: the legs'
                // segments are the capsules' axes, computed by the same expressions.
                out[k] = d2.sqrt() - ri - rj;
                continue;
            }
            let axes = axes.get_or_insert_with(|| {
                let caps = self.measured_capsules(kin);
                std::array::from_fn(|n| {
                    caps[n].map(|c| c.map(|c| Axis::new(c.start, c.end, c.radius)))
                })
            });
            let mut best = f64::INFINITY;
            for ci in axes[i].iter().flatten() {
                for cj in axes[j].iter().flatten() {
                    let d =
                        squared_distance(&ci.start, &ci.dir, ci.len2, &cj.start, &cj.dir, cj.len2)
                            .sqrt()
                            - ci.radius
                            - cj.radius;
                    best = best.min(d);
                }
            }
            out[k] = best;
        }
        out
    }
}

/// What [`Robot::leg_clearances_below_cached`] remembers between poses: per pair of legs,
/// the leg vectors at the pose where the pair was last measured and how far they may
/// move from there before the pair can come within its bound.
#[derive(Debug, Clone, Default)]
pub struct ClearanceCache {
    pairs: [Option<PairMemo>; 15],
}

#[derive(Debug, Clone, Copy)]
struct PairMemo {
    vi: Vector3<f64>,
    vj: Vector3<f64>,
    /// `bound + r_i + r_j` the memo was made for.
    needed: f64,
    /// `(margin / 2)²`: the pair stays clear while each leg vector moves less than half
    /// the margin `w − needed − slack`.
    quarter2: f64,
}
