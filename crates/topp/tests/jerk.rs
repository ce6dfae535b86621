//! The jerk-limited timing (`topp::jerk`) against the 7-segment S-curve, the unlimited
//! optimum, monotonicity in the limit, and infeasibility.

use topp::jerk::{self, JerkOptions, ThirdOrder};
use topp::{Constraint, Options, Problem, Timing, ToppError};

/// A straight path `x = L s` on `n` equal intervals with `|ẋ| ≤ v`, `|ẍ| ≤ acc`,
/// `|x⃛| ≤ j`.
fn line(n: usize, len: f64, v: f64, acc: f64, j: f64) -> (Problem, Vec<ThirdOrder>) {
    let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let c = Constraint {
        a: len,
        b: 0.0,
        c: 0.0,
        lo: -acc,
        hi: acc,
    };
    let p = Problem::new(grid, vec![c; n + 1], vec![topp::speed_bound(len, v); n + 1]).unwrap();
    let t = ThirdOrder {
        d1: len,
        d2: 0.0,
        d3: 0.0,
        limit: j,
    };
    (p, vec![t; n + 1])
}

fn solve(p: &Problem, t: &[ThirdOrder]) -> jerk::JerkSolution {
    jerk::solve(p, t, &Options::default(), &JerkOptions::default()).unwrap()
}

/// Minimum time of a rest-to-rest move of length `d` under `|v| ≤ v`, `|a| ≤ a`,
/// `|j| ≤ j` (the 7-segment S-curve; the cases where a limit is not reached included):
/// the acceleration phase to speed `w` takes `w/a + a/j` if `w ≥ a²/j`, else `2√(w/j)`,
/// and covers `w·T_a/2`; the peak speed is `v` if the two phases fit, else the `w` whose
/// two phases cover `d` exactly (bisection).
fn s_curve_time(d: f64, v: f64, a: f64, j: f64) -> f64 {
    let ta = |w: f64| {
        if w * j >= a * a {
            w / a + a / j
        } else {
            2.0 * (w / j).sqrt()
        }
    };
    if v * ta(v) <= d {
        return ta(v) + d / v;
    }
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let w = 0.5 * (lo + hi);
        if w * ta(w) > d {
            hi = w;
        } else {
            lo = w;
        }
    }
    2.0 * ta(lo)
}

#[test]
fn s_curve_closed_forms() {
    // All seven segments (T = 1.7 s), no constant-acceleration segment and no cruise
    // (T = 4 (d/2j)^(1/3)), and acceleration-limited without cruise.
    for (v, acc, j) in [(1.0, 2.0, 10.0), (1.0, 2.0, 1.0), (5.0, 2.0, 20.0)] {
        let exact = s_curve_time(1.0, v, acc, j);
        let (p, t) = line(400, 1.0, v, acc, j);
        let s = solve(&p, &t);
        // The grid timing is feasible for the continuous limits up to what varies inside
        // an interval, and its `s̈` is linear in s where the exact one is linear in t,
        // which loses most at low speed (ṡ ∝ s^(2/3) from rest): measured on 400
        // intervals +0.34 %, +0.96 %, +0.09 % (on 100: +0.15 %, +0.83 %, +4.7 %, the
        // last one's jerk phase being shorter than the constant-jerk rest interval).
        // So: at most 1 % above, and not below by more than 1e-3.
        assert!(
            s.total_time >= exact * (1.0 - 1e-3) && s.total_time <= exact * 1.01,
            "v {v} a {acc} j {j}: {} against {exact}",
            s.total_time
        );
        assert!(s.max_jerk_ratio <= 1.0 + 1e-9);
        // s̈ starts and ends at zero, continuous (linear inside the intervals).
        assert_eq!((s.sdd[0], s.sdd[400]), (0.0, 0.0));
    }
    assert!((s_curve_time(1.0, 1.0, 2.0, 10.0) - 1.7).abs() < 1e-12);
    assert!((s_curve_time(1.0, 1.0, 2.0, 1.0) - 4.0 * 0.5f64.cbrt()).abs() < 1e-9);
}

#[test]
fn a_looser_jerk_limit_is_never_slower_and_tends_to_the_unlimited_optimum() {
    let mut last = f64::INFINITY;
    let mut t_opt = 0.0;
    for j in [2.0, 8.0, 40.0, 400.0, 4000.0] {
        let (p, t) = line(60, 1.0, 1.0, 2.0, j);
        let s = solve(&p, &t);
        t_opt = topp::solve(&p, &Options::default()).unwrap().total_time;
        assert!(s.total_time >= t_opt, "j {j}: {} < {t_opt}", s.total_time);
        // The solve stops when a step gains under 1e-5 T*: allow that much.
        assert!(
            s.total_time <= last * (1.0 + 1e-5),
            "j {j}: {} > {last}",
            s.total_time
        );
        last = s.total_time;
    }
    assert!(t_opt > 0.0);
    // At a huge limit the jerk binds nowhere, but the two rest intervals start (stop)
    // with constant jerk over a whole interval: from rest to s = Δ with s̈ ≤ 2 that takes
    // √(6Δ/2) against bang-bang's √(2Δ/2), and every later ṡ² is lower by the missing
    // Δ·s̈; the gap to TOPP-RA is about 2(√(3Δ) − √Δ) plus that, and shrinks like √Δ as
    // the grid is refined.
    let gap = |n: usize| {
        let (p, t) = line(n, 1.0, 1.0, 2.0, 4000.0);
        let d = 1.0 / n as f64;
        let rest = 2.0 * ((3.0 * d).sqrt() - d.sqrt());
        let opt = topp::solve(&p, &Options::default()).unwrap().total_time;
        (solve(&p, &t).total_time - opt, rest, opt)
    };
    let (g100, r100, opt) = gap(100);
    let (g400, r400, _) = gap(400);
    // The rest intervals' own cost plus 2 % of the time for the lower ṡ² after them and
    // the interior's continuous s̈ (measured: 1.5 % on 100 intervals).
    assert!(g100 >= 0.0 && g100 <= r100 + 0.02 * opt, "{g100} vs {r100}");
    assert!(g400 >= 0.0 && g400 <= r400 + 0.02 * opt, "{g400} vs {r400}");
    assert!(g400 < 0.6 * g100, "{g400} not below {g100}");
}

#[test]
fn state_at_is_consistent_with_the_node_times() {
    let (p, t) = line(40, 1.0, 1.0, 2.0, 10.0);
    let s = solve(&p, &t);
    for i in 0..=40 {
        let st = s.state_at(s.t[i]);
        // Newton on the quadrature to 1e-13 of the interval time.
        assert!((st.s - p.grid()[i]).abs() < 1e-9, "node {i}: {}", st.s);
        assert!((st.sd - s.x[i].sqrt()).abs() < 1e-6);
    }
    // s̈ along time is continuous: neighbouring samples 0.1 ms apart differ by at most
    // jerk·dt (10 · 1e-4) plus rounding.
    let mut prev = s.state_at(0.0);
    let mut t_now = 0.0;
    while t_now < s.total_time {
        t_now += 1e-4;
        let st = s.state_at(t_now);
        assert!((st.sdd - prev.sdd).abs() <= 10.0 * 1e-4 * 1.05 + 1e-9);
        prev = st;
    }
}

#[test]
fn infeasible_and_invalid_inputs_are_named() {
    // A static force above its bound somewhere: no timing at all (TOPP-RA's error).
    let n = 20;
    let grid: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let mut cons = vec![
        Constraint {
            a: 1.0,
            b: 0.0,
            c: 0.0,
            lo: -1.0,
            hi: 1.0
        };
        n + 1
    ];
    cons[10] = Constraint {
        a: 0.0,
        b: 0.0,
        c: 2.0,
        lo: -1.0,
        hi: 1.0,
    };
    let p = Problem::new(grid.clone(), cons, vec![1.0; n + 1]).unwrap();
    let t = vec![
        ThirdOrder {
            d1: 1.0,
            d2: 0.0,
            d3: 0.0,
            limit: 5.0
        };
        n + 1
    ];
    let e = jerk::solve(&p, &t, &Options::default(), &JerkOptions::default()).unwrap_err();
    assert!(matches!(e, ToppError::Infeasible { index: 10, .. }), "{e}");
    // A path that must pass s = 0.5 fast (a force needs ṡ² ≥ 0.5 there, a "static
    // force above f_max" in disguise) but may not be at rest-to-rest speed with a tiny
    // jerk limit: a timing exists, a jerk-limited one does not.
    let mut cons = vec![
        Constraint {
            a: 1.0,
            b: 0.0,
            c: 0.0,
            lo: -1.0,
            hi: 1.0
        };
        n + 1
    ];
    cons[10] = Constraint {
        a: 0.0,
        b: 1.0,
        c: 0.0,
        lo: 0.5,
        hi: 10.0,
    };
    let p = Problem::new(grid, cons, vec![10.0; n + 1]).unwrap();
    assert!(topp::solve(&p, &Options::default()).is_ok());
    let tiny = vec![
        ThirdOrder {
            d1: 1.0,
            d2: 0.0,
            d3: 0.0,
            limit: 1e-3
        };
        n + 1
    ];
    let e = jerk::solve(&p, &tiny, &Options::default(), &JerkOptions::default()).unwrap_err();
    assert!(matches!(e, ToppError::NoJerkLimitedTiming { .. }), "{e}");
    // Bad input names the field.
    let mut bad = tiny.clone();
    bad[3].limit = 0.0;
    let e = jerk::solve(&p, &bad, &Options::default(), &JerkOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("third[3].limit"), "{e}");
    let e = jerk::solve(&p, &tiny[..5], &Options::default(), &JerkOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("third:"), "{e}");
}
