//! Stage (b4) of the sign reconstruction: does a singularity-free, statically feasible
//! corridor at constant orientation connect the end poses?
//!
//! The chapter's minimum-force optimum at constant orientation (Figs. 4, 6–8) keeps every
//! `|f_i| ≤ f_max` and never reaches `det(Jacob) = 0`. At `t_f = 20 s` the motion is slow,
//! so the forces are close to the static ones: a robot for which no path exists through
//! poses whose static forces are within `f_max` cannot reproduce those figures. This
//! module decides that on a regular grid over the planner's default search box (the
//! bounding box of the ends widened by 0.6 m, `SearchSpec::position_margin`): a grid node
//! is *open* when its kinematics succeeds, `det(Jacob)` has the ends' sign, every leg
//! length is within the limits and the static forces are within `f_max`; the corridor
//! exists when the ends' nodes are joined by open nodes through face neighbours.

use std::collections::VecDeque;

use dynamics::Robot;
use dynamics::nalgebra::Vector6;

/// Grid spacing, m. The end poses lie on grid nodes for this spacing.
pub(crate) const SPACING: f64 = 0.05;
/// Widening of the ends' bounding box, m (the planner's default `position_margin`).
pub(crate) const MARGIN: f64 = 0.6;

/// The grid and which of its nodes are open.
pub(crate) struct Corridor {
    origin: [f64; 3],
    dims: [usize; 3],
    open: Vec<bool>,
}

impl Corridor {
    /// Evaluate every node of the grid for `robot` between `start` and `goal`
    /// (positions; orientation zero).
    pub(crate) fn new(
        robot: &Robot,
        start: [f64; 3],
        goal: [f64; 3],
        limits: (f64, f64),
        f_max: f64,
        sign: f64,
    ) -> Self {
        let origin: [f64; 3] = std::array::from_fn(|c| start[c].min(goal[c]) - MARGIN);
        let dims: [usize; 3] = std::array::from_fn(|c| {
            let width = (start[c] - goal[c]).abs() + 2.0 * MARGIN;
            (width / SPACING).round() as usize + 1
        });
        let zero = Vector6::zeros();
        let mut open = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
        for i in 0..dims[0] {
            for j in 0..dims[1] {
                for k in 0..dims[2] {
                    let p = [i, j, k];
                    let x = Vector6::from_fn(|r, _| {
                        if r < 3 {
                            origin[r] + p[r] as f64 * SPACING
                        } else {
                            0.0
                        }
                    });
                    let ok = robot.kinematics(&x).is_ok_and(|kin| {
                        kin.det() * sign > 0.0
                            && kin.lengths().min() >= limits.0
                            && kin.lengths().max() <= limits.1
                    }) && robot
                        .inverse_dynamics(&x, &zero, &zero)
                        .is_ok_and(|id| id.forces.amax() <= f_max);
                    open.push(ok);
                }
            }
        }
        Self { origin, dims, open }
    }

    fn index(&self, p: [usize; 3]) -> usize {
        (p[0] * self.dims[1] + p[1]) * self.dims[2] + p[2]
    }

    /// The grid node nearest to position `x`.
    fn node(&self, x: [f64; 3]) -> [usize; 3] {
        std::array::from_fn(|c| {
            let k = ((x[c] - self.origin[c]) / SPACING).round().max(0.0) as usize;
            k.min(self.dims[c] - 1)
        })
    }

    /// Number of open nodes.
    #[cfg(test)]
    pub(crate) fn open_count(&self) -> usize {
        self.open.iter().filter(|&&o| o).count()
    }

    /// Whether open face-neighbouring nodes join the nodes of `a` and `b`.
    pub(crate) fn connects(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        let (from, to) = (self.node(a), self.node(b));
        if !self.open[self.index(from)] || !self.open[self.index(to)] {
            return false;
        }
        let mut seen = vec![false; self.open.len()];
        let mut queue = VecDeque::from([from]);
        seen[self.index(from)] = true;
        while let Some(p) = queue.pop_front() {
            if p == to {
                return true;
            }
            for c in 0..3 {
                for step in [-1i64, 1] {
                    let q = p[c] as i64 + step;
                    if q < 0 || q >= self.dims[c] as i64 {
                        continue;
                    }
                    let mut n = p;
                    n[c] = q as usize;
                    let idx = self.index(n);
                    if self.open[idx] && !seen[idx] {
                        seen[idx] = true;
                        queue.push_back(n);
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corridor(open: impl Fn([usize; 3]) -> bool) -> Corridor {
        let dims = [4, 3, 2];
        let mut v = Vec::new();
        for i in 0..dims[0] {
            for j in 0..dims[1] {
                for k in 0..dims[2] {
                    v.push(open([i, j, k]));
                }
            }
        }
        Corridor {
            origin: [0.0; 3],
            dims,
            open: v,
        }
    }

    #[test]
    fn connectivity_follows_open_face_neighbours() {
        let (a, b) = ([0.0, 0.0, 0.0], [3.0 * SPACING, 0.0, 0.0]);
        assert!(corridor(|_| true).connects(a, b));
        // A wall at i = 2 blocks every route.
        assert!(!corridor(|p| p[0] != 2).connects(a, b));
        // A wall with one hole at (2, 2, 1) lets it through.
        assert!(corridor(|p| p[0] != 2 || p == [2, 2, 1]).connects(a, b));
        // Diagonal contact only (no shared face) does not connect.
        assert!(
            !corridor(|p| p == [0, 0, 0] || p == [1, 1, 0]).connects(a, [SPACING, SPACING, 0.0])
        );
        // A closed end never connects.
        assert!(!corridor(|p| p != [3, 0, 0]).connects(a, b));
        assert_eq!(corridor(|p| p[0] != 2).open_count(), 18);
    }
}
