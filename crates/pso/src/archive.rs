//! An archive of distinct good points visited during a run ([`Settings::archive`]).
//!
//! A swarm contracts onto one region as it converges, so its final personal bests tell
//! little about the other regions it visited early. The archive keeps, for as long as
//! the run lasts, the best points seen that lie apart from each other: every evaluated
//! position is offered, in particle order after each evaluation (so the archive does not
//! depend on how many threads evaluated it), and
//!
//! - a point within `separation` of a member that is no worse is dropped;
//! - otherwise it takes the place of every member within `separation` (all worse);
//! - a point near no member joins while there is room, and else replaces the worst
//!   member if it is better.
//!
//! Distance is the largest box-normalised coordinate difference. Each rule keeps the
//! members pairwise at least `separation` apart, and the run's best point is always a
//! member (no point near it is better, and it is never the worst while the archive holds
//! two or more).
//!
//! [`Settings::archive`]: crate::Settings::archive

use serde::{Deserialize, Serialize};

use crate::bounds::normalised_distance;
use crate::observe::PersonalBest;

/// How the archive is kept ([`Settings::archive`](crate::Settings::archive)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Archive {
    /// Most points kept (≥ 1).
    pub capacity: usize,
    /// Smallest distance between two members, as a fraction of each coordinate's box
    /// width, in the largest coordinate (`0 < separation ≤ 1`).
    pub separation: f64,
}

/// The archive during a run.
pub(crate) struct Kept<'a> {
    spec: Archive,
    lower: &'a [f64],
    upper: &'a [f64],
    members: Vec<PersonalBest>,
    near: Vec<usize>,
}

impl<'a> Kept<'a> {
    pub(crate) fn new(spec: Archive, lower: &'a [f64], upper: &'a [f64]) -> Self {
        Kept {
            spec,
            lower,
            upper,
            // Never more members than points offered: a huge capacity allocates nothing up front.
            members: Vec::with_capacity(spec.capacity.min(64)),
            near: Vec::new(),
        }
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        normalised_distance(a, b, self.lower, self.upper)
    }

    /// Offers one evaluated point (a non-finite cost is never kept).
    pub(crate) fn offer(&mut self, x: &[f64], cost: f64) {
        if !cost.is_finite() {
            return;
        }
        self.near.clear();
        for (k, m) in self.members.iter().enumerate() {
            if self.distance(&m.position, x) < self.spec.separation {
                if m.cost <= cost {
                    return;
                }
                self.near.push(k);
            }
        }
        let point = || PersonalBest {
            position: x.to_vec(),
            cost,
        };
        if let Some((&first, rest)) = self.near.split_first() {
            // Every near member is worse: the point replaces the first, the others go
            // (from the back, so the indices stay valid).
            for &k in rest.iter().rev() {
                self.members.swap_remove(k);
            }
            self.members[first] = point();
        } else if self.members.len() < self.spec.capacity {
            self.members.push(point());
        } else if let Some((worst, m)) = self
            .members
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
            && cost < m.cost
        {
            self.members[worst] = point();
        }
    }

    /// Offers the points of `x` (one row of the box's dimension per cost), in order.
    pub(crate) fn offer_rows(&mut self, x: &[f64], cost: &[f64]) {
        for (xi, &c) in x.chunks_exact(self.lower.len()).zip(cost) {
            self.offer(xi, c);
        }
    }

    /// The members, cheapest first (ties in the order they were kept).
    pub(crate) fn into_sorted(mut self) -> Vec<PersonalBest> {
        self.members.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        self.members
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kept(capacity: usize, separation: f64) -> Kept<'static> {
        static LO: [f64; 2] = [0.0, 0.0];
        static HI: [f64; 2] = [10.0, 1.0];
        Kept::new(
            Archive {
                capacity,
                separation,
            },
            &LO,
            &HI,
        )
    }

    fn positions(k: Kept<'_>) -> Vec<(Vec<f64>, f64)> {
        k.into_sorted()
            .into_iter()
            .map(|m| (m.position, m.cost))
            .collect()
    }

    #[test]
    fn near_points_compete_far_points_join_and_the_worst_makes_room() {
        // Box [0, 10] × [0, 1], separation 10 %: 1.0 in x, 0.1 in y.
        let mut k = kept(3, 0.1);
        k.offer(&[1.0, 0.5], 5.0);
        k.offer(&[1.5, 0.55], 6.0); // near the first and worse: dropped
        k.offer(&[1.5, 0.45], 4.0); // near the first and better: replaces it
        k.offer(&[5.0, 0.5], 7.0); // far: joins
        k.offer(&[9.0, 0.5], f64::NAN); // never kept
        k.offer(&[9.0, 0.5], f64::INFINITY); // never kept
        k.offer(&[1.5, 0.9], 8.0); // 0.45 apart in y: joins (room for 3)
        k.offer(&[9.0, 0.1], 9.0); // full, worse than the worst: dropped
        k.offer(&[9.0, 0.2], 2.0); // full, far from all: replaces the worst (8.0)
        assert_eq!(
            positions(k),
            vec![
                (vec![9.0, 0.2], 2.0),
                (vec![1.5, 0.45], 4.0),
                (vec![5.0, 0.5], 7.0),
            ]
        );
    }

    #[test]
    fn a_point_near_several_worse_members_takes_the_place_of_all_of_them() {
        let mut k = kept(4, 0.1);
        k.offer(&[1.0, 0.5], 5.0);
        k.offer(&[2.1, 0.5], 6.0); // 1.1 apart in x: distinct
        k.offer(&[7.0, 0.5], 1.0);
        k.offer(&[1.6, 0.5], 3.0); // within 1.0 of both of the first two, better than both
        let got = positions(k);
        assert_eq!(got, vec![(vec![7.0, 0.5], 1.0), (vec![1.6, 0.5], 3.0)]);
    }

    #[test]
    fn members_stay_apart_and_the_best_point_is_kept() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut k = kept(5, 0.2);
        let mut best = (vec![], f64::INFINITY);
        for _ in 0..2000 {
            let x = [10.0 * rng.random::<f64>(), rng.random::<f64>()];
            let c = ((x[0] - 3.0).powi(2) + 10.0 * (x[1] - 0.7).powi(2)).sin() + x[0] * 0.01;
            if c < best.1 {
                best = (x.to_vec(), c);
            }
            k.offer(&x, c);
        }
        let got = positions(k);
        assert_eq!(got.len(), 5);
        assert_eq!(got[0], best);
        for (i, a) in got.iter().enumerate() {
            for b in &got[i + 1..] {
                let d = ((a.0[0] - b.0[0]).abs() / 10.0).max((a.0[1] - b.0[1]).abs());
                assert!(d >= 0.2, "{a:?} and {b:?} are {d} apart");
            }
        }
    }
}
