//! The per-particle pieces of an iteration: the stall rule's relative change, the ring
//! topology's neighbourhood bests, the random draws and the velocity clamp.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::settings::RandomDistribution;

/// Relative change of the global best, `|prev − cur| / |prev|`; 0 if equal,
/// `+∞` if `prev` is infinite or zero and `cur` differs.
pub(super) fn relative_change(prev: f64, cur: f64) -> f64 {
    if prev == cur {
        0.0
    } else if !prev.is_finite() || prev == 0.0 {
        f64::INFINITY
    } else {
        ((prev - cur) / prev).abs()
    }
}

/// Index of the lowest cost among `i − k ..= i + k` (modulo `costs.len()`);
/// ties go to `i`, then to the first in ring order starting at `i − k`.
/// The specification of [`ring_bests`], which the tests check it against.
#[cfg(test)]
fn ring_best(costs: &[f64], i: usize, k: usize) -> usize {
    let n = costs.len();
    let span = k.saturating_mul(2).saturating_add(1).min(n);
    let first = (i + n - k % n) % n;
    let mut b = i;
    for o in 0..span {
        let m = (first + o) % n;
        if costs[m] < costs[b] {
            b = m;
        }
    }
    b
}

/// `out[i] = ring_best(costs, i, k)` for every `i < out.len()` (at most
/// `costs.len()`), with a sliding-window minimum instead of a scan of each
/// window: O(n + k) per iteration instead of O(n·k), which matters for the
/// growing ring (`k` up to `n/2`). `deque` is scratch space, reused.
///
/// The windows are laid out on an unrolled ring whose position `u` holds
/// `costs[(u − k) mod n]`, so that particle `i`'s window is `u ∈ [i, i + span)`.
/// The deque holds `(u, index, cost)` with increasing costs; equal costs stay
/// in the order they came, so its front is the *first* in ring order of the
/// window's lowest costs, and the particle itself wins a tie — exactly
/// `ring_best`'s rule. Costs are never NaN here.
pub(super) fn ring_bests(
    costs: &[f64],
    k: usize,
    out: &mut [usize],
    deque: &mut Vec<(usize, usize, f64)>,
) {
    let n = costs.len();
    debug_assert!(out.len() <= n);
    let span = k.saturating_mul(2).saturating_add(1).min(n);
    deque.clear();
    let mut head = 0; // the deque is deque[head..]
    let mut next = 0; // next unrolled position to push …
    let mut m = (n - k % n) % n; // … and its index in `costs`
    for (i, o) in out.iter_mut().enumerate() {
        while next < i + span {
            let c = costs[m];
            while deque.len() > head && deque[deque.len() - 1].2 > c {
                deque.pop();
            }
            deque.push((next, m, c));
            next += 1;
            m += 1;
            if m == n {
                m = 0;
            }
        }
        while deque[head].0 < i {
            head += 1;
        }
        let (_, b, c) = deque[head];
        *o = if costs[i] <= c { i } else { b };
    }
}

#[inline]
pub(super) fn draw(rng: &mut ChaCha8Rng, dist: RandomDistribution) -> f64 {
    match dist {
        RandomDistribution::Uniform => rng.random::<f64>(),
        RandomDistribution::HalfNormal => rng.sample::<f64, _>(StandardNormal).abs(),
        RandomDistribution::Normal => rng.sample::<f64, _>(StandardNormal),
    }
}

/// Writes into `out` a random offset from the centre of a ball of radius
/// `radius` in `out.len()` dimensions, as SPSO-2011's reference code does
/// by default (Clerc's `alea_sphere` with `distrib = 0`): the direction is
/// isotropic (normalised standard normal draws, one per dimension) and the
/// distance from the centre is `radius · U[0, 1)`, **uniform along the
/// radius**, not uniform in volume (`radius · U^(1/d)`).
///
/// Uniform in volume puts almost every sample near the surface in higher
/// dimensions (mean distance `d/(d+1)` of the radius, 0.92 in 12-D): the
/// random part of each step is then as long as the pull towards the centre
/// of gravity and the swarm never contracts (in 12-D its RMS radius stayed
/// at the box's own for all 350 iterations, sphere-12 median 1.97 instead
/// of 1.5e-31). Clerc's notes on the code say the same: the truly uniform
/// option "works quite badly".
///
/// Draw order: `out.len()` standard normals, then one uniform.
#[inline]
pub(super) fn ball_offset(rng: &mut ChaCha8Rng, radius: f64, out: &mut [f64]) {
    let mut norm2 = 0.0;
    for o in out.iter_mut() {
        *o = rng.sample::<f64, _>(StandardNormal);
        norm2 += *o * *o;
    }
    let u: f64 = rng.random();
    let scale = if norm2 > 0.0 {
        radius * u / norm2.sqrt()
    } else {
        0.0
    };
    for o in out.iter_mut() {
        *o *= scale;
    }
}

#[inline]
pub(super) fn clamp_velocity(v: f64, vmax: f64) -> f64 {
    if v > vmax {
        vmax
    } else if v < -vmax {
        -vmax
    } else if v.is_nan() {
        0.0
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::{ball_offset, relative_change, ring_best, ring_bests};

    #[test]
    fn ball_offset_is_isotropic_and_uniform_along_the_radius() {
        // 20 000 samples in 12-D, radius 2. Standard errors: mean distance
        // 0.002 (of the radius), coordinate mean 0.0012, coordinate second
        // moment 0.0004; the tolerances are ≥ 5 of them. Uniform in volume
        // would give a mean distance of 12/13 ≈ 0.92 and 2^-12 of the
        // samples inside half the radius.
        let (d, radius, n) = (12, 2.0, 20_000);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut o = vec![0.0; d];
        let (mut dist, mut inner) = (0.0, 0usize);
        let mut mean = vec![0.0; d];
        let mut second = vec![0.0; d];
        for _ in 0..n {
            ball_offset(&mut rng, radius, &mut o);
            let r = o.iter().map(|v| v * v).sum::<f64>().sqrt() / radius;
            assert!(r < 1.0);
            dist += r;
            inner += usize::from(r < 0.5);
            for j in 0..d {
                mean[j] += o[j] / radius;
                second[j] += (o[j] / radius).powi(2);
            }
        }
        let n = n as f64;
        assert!((dist / n - 0.5).abs() < 0.01, "mean distance {}", dist / n);
        assert!((inner as f64 / n - 0.5).abs() < 0.02, "inner {inner}");
        for j in 0..d {
            // E[o_j] = 0, E[o_j²] = E[ρ²]/d = 1/(3d) by symmetry.
            assert!(
                (mean[j] / n).abs() < 0.01,
                "coordinate {j}: {}",
                mean[j] / n
            );
            let m2 = second[j] / n;
            assert!(
                (m2 - 1.0 / (3.0 * d as f64)).abs() < 0.002,
                "coordinate {j}: {m2}"
            );
        }
        // A zero radius gives a zero offset.
        ball_offset(&mut rng, 0.0, &mut o);
        assert!(o.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn ring_neighbourhoods() {
        let c = [5.0, 1.0, 7.0, 3.0, 0.5, 9.0];
        assert_eq!(ring_best(&c, 0, 1), 1); // {5, 0, 1}
        assert_eq!(ring_best(&c, 5, 1), 4); // {4, 5, 0}
        assert_eq!(ring_best(&c, 0, 1), 1);
        assert_eq!(ring_best(&c, 2, 1), 1); // {1, 2, 3}
        assert_eq!(ring_best(&c, 2, 2), 4); // {0, 1, 2, 3, 4}
        assert_eq!(ring_best(&c, 1, 1), 1); // own best
        assert_eq!(ring_best(&c, 3, 100), 4); // k beyond the swarm: global
        let ties = [2.0, 2.0, 2.0];
        assert_eq!(ring_best(&ties, 1, 1), 1); // ties keep the particle itself
    }

    #[test]
    fn sliding_window_ring_bests_match_the_scan() {
        // Every swarm size up to 13, every k up to beyond 2n, full and
        // partial sweeps (the evaluation budget's last iteration), costs
        // from a small set of values so that ties are frequent, plus +∞.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut deque = Vec::new();
        for n in 1..=13 {
            for _ in 0..20 {
                let costs: Vec<f64> = (0..n)
                    .map(|_| match rng.random_range(0..5) {
                        4 => f64::INFINITY,
                        v => f64::from(v),
                    })
                    .collect();
                for k in 1..=2 * n + 1 {
                    for active in [n, rng.random_range(1..=n)] {
                        let mut out = vec![usize::MAX; active];
                        ring_bests(&costs, k, &mut out, &mut deque);
                        for (i, &b) in out.iter().enumerate() {
                            assert_eq!(b, ring_best(&costs, i, k), "{costs:?} i {i} k {k}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn relative_change_edge_cases() {
        assert_eq!(relative_change(f64::INFINITY, f64::INFINITY), 0.0);
        assert_eq!(relative_change(f64::INFINITY, 3.0), f64::INFINITY);
        assert_eq!(relative_change(0.0, 0.0), 0.0);
        assert_eq!(relative_change(0.0, -1.0), f64::INFINITY);
        assert_eq!(relative_change(10.0, 9.0), 0.1);
        assert_eq!(relative_change(-10.0, -11.0), 0.1);
    }
}
