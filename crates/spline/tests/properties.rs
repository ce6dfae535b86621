//! Property tests of the rest-to-rest uniform cubic B-spline (Eqs. 26–30)
//! over random dimensions, segment counts, end points, free points and time
//! intervals.
//!
//! Tolerances. Every value the crate computes is a four-term sum
//! `Σ w_j x̂_j / Δt^d` with `|w_j| ≤ 3` and `|x̂_j| ≤ scale`, so its rounding
//! error is a few ulp of `scale / Δt^d` (≈ 1e-15 relative). The independent
//! references below round differently but equally little. We therefore allow
//! `REL · scale / Δt^d` with `REL = 1e-10`: five orders of magnitude above the
//! rounding noise, while any wrong weight, index or time scaling produces an
//! error of order `scale / Δt^d` (random data makes accidental agreement
//! impossible in practice).

use proptest::collection::vec;
use proptest::prelude::*;
use spline::{Derivative, GridSamples, RestToRestSpline, SampleGrid, basis_weights, free_len};

const REL: f64 = 1e-10;

#[derive(Debug, Clone)]
struct Case {
    dim: usize,
    n: usize,
    start: Vec<f64>,
    goal: Vec<f64>,
    free: Vec<f64>,
    t0: f64,
    tf: f64,
}

impl Case {
    fn spline(&self) -> RestToRestSpline {
        RestToRestSpline::new(
            &self.start,
            &self.goal,
            &self.free,
            self.n,
            self.t0,
            self.tf,
        )
        .expect("valid case")
    }

    fn dt(&self) -> f64 {
        (self.tf - self.t0) / self.n as f64
    }

    /// Largest coordinate magnitude (at least 1), the natural error scale.
    fn scale(&self) -> f64 {
        self.start
            .iter()
            .chain(&self.goal)
            .chain(&self.free)
            .fold(1.0_f64, |m, x| m.max(x.abs()))
    }

    /// Tolerance for derivative order `d`.
    fn tol(&self, d: u32) -> f64 {
        REL * self.scale() / self.dt().powi(d as i32)
    }

    /// Control points `x̂_{-1} .. x̂_{n+1}` assembled here from the inputs,
    /// independently of the crate's storage.
    fn control(&self) -> Vec<Vec<f64>> {
        let mut c = vec![self.start.clone(); 3];
        c.extend(self.free.chunks(self.dim).map(<[f64]>::to_vec));
        c.extend(vec![self.goal.clone(); 3]);
        assert_eq!(c.len(), self.n + 3);
        c
    }
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..=6, 3usize..=9)
        .prop_flat_map(|(dim, n)| {
            (
                Just(dim),
                Just(n),
                vec(-10.0..10.0f64, dim),
                vec(-10.0..10.0f64, dim),
                vec(-10.0..10.0f64, free_len(n, dim)),
                -5.0..5.0f64,
                0.1..20.0f64,
            )
        })
        .prop_map(|(dim, n, start, goal, free, t0, len)| Case {
            dim,
            n,
            start,
            goal,
            free,
            t0,
            tf: t0 + len,
        })
}

fn eval(s: &RestToRestSpline, t: f64, d: Derivative) -> Vec<f64> {
    let mut out = vec![f64::NAN; s.dim()];
    s.evaluate(t, d, &mut out).expect("evaluate");
    out
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol,
            "{what}[{k}]: {x} vs {y} (diff {}, tol {tol})",
            (x - y).abs()
        );
    }
}

/// Cox–de Boor recursion for the `r`-th derivative of the B-spline basis
/// function `N_{j,p}` on `knots` (half-open spans), written from the textbook
/// definition without the matrix `N`.
fn cox_de_boor(knots: &[f64], j: usize, p: usize, r: usize, t: f64) -> f64 {
    if r == 0 {
        if p == 0 {
            return if knots[j] <= t && t < knots[j + 1] {
                1.0
            } else {
                0.0
            };
        }
        let mut v = 0.0;
        let d1 = knots[j + p] - knots[j];
        if d1 > 0.0 {
            v += (t - knots[j]) / d1 * cox_de_boor(knots, j, p - 1, 0, t);
        }
        let d2 = knots[j + p + 1] - knots[j + 1];
        if d2 > 0.0 {
            v += (knots[j + p + 1] - t) / d2 * cox_de_boor(knots, j + 1, p - 1, 0, t);
        }
        v
    } else {
        // d/dt N_{j,p} = p [N_{j,p-1}/(τ_{j+p}-τ_j) − N_{j+1,p-1}/(τ_{j+p+1}-τ_{j+1})]
        let mut v = 0.0;
        let d1 = knots[j + p] - knots[j];
        if d1 > 0.0 {
            v += p as f64 / d1 * cox_de_boor(knots, j, p - 1, r - 1, t);
        }
        let d2 = knots[j + p + 1] - knots[j + 1];
        if d2 > 0.0 {
            v -= p as f64 / d2 * cox_de_boor(knots, j + 1, p - 1, r - 1, t);
        }
        v
    }
}

/// Reference evaluation: `x⁽ʳ⁾(t) = Σ_k N⁽ʳ⁾_{k+1,3}(t) x̂_k` with uniform knots
/// `τ_j = t0 + (j − 3) Δt`, `j = 0 .. n+6`, so that the cubic basis function
/// of control point `x̂_k` is supported on `[t_{k−2}, t_{k+2}]`.
fn reference(c: &Case, t: f64, r: usize) -> Vec<f64> {
    let dt = c.dt();
    let knots: Vec<f64> = (0..c.n + 7).map(|j| c.t0 + (j as f64 - 3.0) * dt).collect();
    let mut out = vec![0.0; c.dim];
    for (j, x) in c.control().iter().enumerate() {
        let b = cox_de_boor(&knots, j, 3, r, t);
        for (o, xi) in out.iter_mut().zip(x) {
            *o += b * xi;
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// 1. Position equals start/goal at the ends; velocity and acceleration
    ///    vanish there (Eqs. 21, 29–30).
    #[test]
    fn rest_to_rest_ends(c in case()) {
        let s = c.spline();
        assert_close(&eval(&s, c.t0, Derivative::Position), &c.start, c.tol(0), "x(t0)");
        assert_close(&eval(&s, c.tf, Derivative::Position), &c.goal, c.tol(0), "x(tf)");
        // The tripled points make the velocity/acceleration sums cancel term
        // by term; allow 1e-12 scaled for rounding.
        let zero = vec![0.0; c.dim];
        for t in [c.t0, c.tf] {
            let tol_v = 1e-12 * c.scale() / c.dt();
            let tol_a = 1e-12 * c.scale() / (c.dt() * c.dt());
            assert_close(&eval(&s, t, Derivative::Velocity), &zero, tol_v, "v(end)");
            assert_close(&eval(&s, t, Derivative::Acceleration), &zero, tol_a, "a(end)");
        }
        // The stored control points really are tripled.
        for k in [-1, 0, 1] {
            prop_assert_eq!(s.control_point(k).unwrap(), &c.start[..]);
        }
        for k in [c.n as isize - 1, c.n as isize, c.n as isize + 1] {
            prop_assert_eq!(s.control_point(k).unwrap(), &c.goal[..]);
        }
    }

    /// 2. C² continuity at every interior knot: the left segment at u = 1 and
    ///    the right segment at u = 0 agree in position, velocity, acceleration.
    #[test]
    fn c2_across_knots(c in case()) {
        let s = c.spline();
        let grid = SampleGrid::new(c.n, &[0.0, 1.0]).unwrap();
        let mut out = GridSamples::new();
        grid.evaluate(&s, &mut out).unwrap();
        for i in 1..c.n {
            let left = 2 * (i - 1) + 1; // segment i-1, u = 1
            let right = 2 * i; // segment i, u = 0
            assert_close(out.position(left), out.position(right), c.tol(0), "pos");
            assert_close(out.velocity(left), out.velocity(right), c.tol(1), "vel");
            assert_close(out.acceleration(left), out.acceleration(right), c.tol(2), "acc");
        }
    }

    /// 3. Agreement with an independent Cox–de Boor evaluation, all four
    ///    derivatives, at random non-knot times.
    #[test]
    fn matches_cox_de_boor(c in case(), picks in vec((0.0..1.0f64, 0.01..0.99f64), 6)) {
        let s = c.spline();
        for (seg, u) in picks {
            let i = ((seg * c.n as f64) as usize).min(c.n - 1);
            let t = c.t0 + (i as f64 + u) * c.dt();
            for d in Derivative::ALL {
                let r = d.order() as usize;
                assert_close(&eval(&s, t, d), &reference(&c, t, r), c.tol(d.order()), "vs de Boor");
            }
        }
        // Knots themselves (half-open spans in the reference pick the right
        // segment, like `segment_of`), excluding tf where the span is empty.
        for i in 0..c.n {
            let t = c.t0 + i as f64 * c.dt();
            for d in [Derivative::Position, Derivative::Velocity, Derivative::Acceleration] {
                let r = d.order() as usize;
                assert_close(&eval(&s, t, d), &reference(&c, t, r), c.tol(d.order()), "knot");
            }
        }
    }

    /// 4. Convex hull: each position lies in the bounding box of its segment's
    ///    four control points; position weights are ≥ 0 and sum to 1.
    #[test]
    fn convex_hull(c in case(), ts in vec(0.0..=1.0f64, 16), us in vec(0.0..=1.0f64, 16)) {
        let s = c.spline();
        for f in ts {
            let t = c.t0 + f * (c.tf - c.t0);
            let (i, u) = s.segment_of(t).unwrap();
            prop_assert!(i < c.n && (0.0..=1.0).contains(&u));
            let x = eval(&s, t, Derivative::Position);
            let cp = s.segment_control_points(i).unwrap();
            for k in 0..c.dim {
                let coords = [cp[k], cp[c.dim + k], cp[2 * c.dim + k], cp[3 * c.dim + k]];
                let lo = coords.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = coords.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(x[k] >= lo - c.tol(0) && x[k] <= hi + c.tol(0),
                    "x[{}] = {} outside [{}, {}] on segment {}", k, x[k], lo, hi, i);
            }
        }
        for u in us {
            let w = basis_weights(u, Derivative::Position);
            // Cancellation in the cubic can leave ~1e-16 below zero near the
            // roots u = 0, 1 of the end weights.
            prop_assert!(w.iter().all(|&w| w >= -1e-15), "{:?}", w);
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        }
    }

    /// 5. Derivatives against central finite differences at interior,
    ///    non-knot points.
    ///
    /// With `h = 1e-3 Δt` and the point at least `0.01 Δt` from a knot, both
    /// stencil points stay on one segment where `x` is a cubic in `t`. The
    /// central difference of a cubic has truncation error `x⃛ h²/6` exactly,
    /// with `|x⃛| ≤ 8 scale / Δt³` (jerk weights (−1, 3, −3, 1)), i.e. at most
    /// `1.4e-6 scale/Δt`; for `ẋ` (quadratic) and `ẍ` (linear) it is exact.
    /// Rounding adds about `ε·scale/(Δt^d h)` ≈ `2e-13 scale/Δt^{d+1}`. So we
    /// allow `2e-6 · scale/Δt^{d+1}`, far below the O(scale/Δt^{d+1}) size of
    /// the derivatives themselves.
    #[test]
    fn derivatives_match_finite_differences(c in case(), picks in vec((0.0..1.0f64, 0.01..0.99f64), 4)) {
        let s = c.spline();
        let h = 1e-3 * c.dt();
        for (seg, u) in picks {
            let i = ((seg * c.n as f64) as usize).min(c.n - 1);
            let t = c.t0 + (i as f64 + u) * c.dt();
            let pairs = [
                (Derivative::Position, Derivative::Velocity),
                (Derivative::Velocity, Derivative::Acceleration),
                (Derivative::Acceleration, Derivative::Jerk),
            ];
            for (lo, hi) in pairs {
                let plus = eval(&s, t + h, lo);
                let minus = eval(&s, t - h, lo);
                let fd: Vec<f64> = plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * h)).collect();
                let tol = 2e-6 * c.scale() / c.dt().powi(hi.order() as i32);
                assert_close(&eval(&s, t, hi), &fd, tol, "finite difference");
            }
        }
    }

    /// 6. Grid evaluation equals pointwise evaluation; changing tf rescales
    ///    velocity by 1/Δt and acceleration by 1/Δt², positions unchanged.
    #[test]
    fn grid_matches_pointwise_and_rescales(c in case(), m in 1usize..=5, stretch in 0.2..5.0f64) {
        let mut s = c.spline();
        let grid = SampleGrid::simpson(c.n, 2 * m).unwrap();
        let mut out = GridSamples::for_grid(&grid, c.dim);
        grid.evaluate(&s, &mut out).unwrap();
        prop_assert_eq!(out.len(), c.n * (2 * m + 1));
        for node in 0..grid.len() {
            let (i, u) = grid.node(node).unwrap();
            let t = out.times()[node];
            prop_assert!((t - (c.t0 + (i as f64 + u) * c.dt())).abs() <= 1e-12 * (1.0 + t.abs()));
            assert_close(out.position(node), &eval(&s, t, Derivative::Position), c.tol(0), "grid pos");
            assert_close(out.velocity(node), &eval(&s, t, Derivative::Velocity), c.tol(1), "grid vel");
            assert_close(out.acceleration(node), &eval(&s, t, Derivative::Acceleration), c.tol(2), "grid acc");
        }

        let before = out.clone();
        let ptr = out.positions().as_ptr();
        let new_tf = c.t0 + stretch * (c.tf - c.t0);
        s.set_time(c.t0, new_tf).unwrap();
        grid.evaluate(&s, &mut out).unwrap();
        // Buffers were reused, not reallocated.
        prop_assert_eq!(out.positions().as_ptr(), ptr);
        prop_assert!((out.dt() - stretch * before.dt()).abs() <= 1e-12 * out.dt());
        // Positions depend only on u: identical bit for bit.
        prop_assert_eq!(out.positions(), before.positions());
        for node in 0..grid.len() {
            let v: Vec<f64> = before.velocity(node).iter().map(|v| v / stretch).collect();
            let a: Vec<f64> = before.acceleration(node).iter().map(|a| a / (stretch * stretch)).collect();
            assert_close(out.velocity(node), &v, c.tol(1), "rescaled vel");
            assert_close(out.acceleration(node), &a, c.tol(2), "rescaled acc");
        }
    }

    /// 8a. Decision vector: the free points read back are the ones set, and
    ///     setting new ones changes exactly the interior control points.
    #[test]
    fn decision_round_trip(c in case(), seed in vec(-10.0..10.0f64, 54)) {
        let mut s = c.spline();
        prop_assert_eq!(s.free(), &c.free[..]);
        let points = spline::decision_to_points(s.free(), c.dim).unwrap();
        prop_assert_eq!(points.len(), c.n - 3);
        prop_assert_eq!(spline::points_to_decision(&points, c.dim).unwrap(), c.free.clone());
        let new_free = seed[..free_len(c.n, c.dim)].to_vec();
        s.set_free(&new_free).unwrap();
        prop_assert_eq!(s.free(), &new_free[..]);
        for (j, p) in new_free.chunks(c.dim).enumerate() {
            prop_assert_eq!(s.control_point(j as isize + 2).unwrap(), p);
        }
        prop_assert_eq!(s.start(), &c.start[..]);
        prop_assert_eq!(s.goal(), &c.goal[..]);
        let fresh = RestToRestSpline::new(&c.start, &c.goal, &new_free, c.n, c.t0, c.tf).unwrap();
        prop_assert_eq!(&s, &fresh);
    }

    /// 8b. Straight-line free points keep every sampled position on the
    ///     start–goal segment, moving monotonically from start to goal.
    #[test]
    fn straight_line_stays_on_segment(c in case()) {
        let s = RestToRestSpline::straight_line(&c.start, &c.goal, c.n, c.t0, c.tf).unwrap();
        let d: Vec<f64> = c.goal.iter().zip(&c.start).map(|(g, s)| g - s).collect();
        let dd: f64 = d.iter().map(|x| x * x).sum();
        prop_assume!(dd > 1e-6);
        let mut last = -1.0;
        for k in 0..=200 {
            let t = c.t0 + (c.tf - c.t0) * f64::from(k) / 200.0;
            let x = eval(&s, t, Derivative::Position);
            let r: Vec<f64> = x.iter().zip(&c.start).map(|(x, s)| x - s).collect();
            let lambda = r.iter().zip(&d).map(|(r, d)| r * d).sum::<f64>() / dd;
            // Distance from the line, and the line parameter within [0, 1].
            let off: f64 = r.iter().zip(&d).map(|(r, d)| (r - lambda * d).powi(2)).sum::<f64>().sqrt();
            prop_assert!(off <= c.tol(0), "off the line by {}", off);
            prop_assert!((-1e-12..=1.0 + 1e-12).contains(&lambda), "lambda = {}", lambda);
            prop_assert!(lambda >= last - 1e-12, "not monotone: {} after {}", lambda, last);
            last = lambda;
        }
        prop_assert!((last - 1.0).abs() < 1e-12);
    }
}
