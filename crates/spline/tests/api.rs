//! Deterministic tests: error variants, clamping, Simpson quadrature, the
//! decision-vector helpers and serde.

use spline::{
    Derivative, Field, GridSamples, RestToRestSpline, SampleGrid, SplineError, SplineSpec,
    decision_to_points, free_len, points_to_decision, straight_line_free,
};

const START: [f64; 3] = [0.0, 1.0, -1.0];
const GOAL: [f64; 3] = [2.0, -1.0, 3.0];

/// n = 5 in 3-D: two free points.
fn sample_spline() -> RestToRestSpline {
    let free = [0.5, 2.0, 0.0, 1.5, -2.0, 2.5];
    RestToRestSpline::new(&START, &GOAL, &free, 5, 1.0, 3.0).unwrap()
}

#[test]
fn sizes_follow_the_chapter() {
    // 8 control points <=> n = 5 <=> 2 free points.
    assert_eq!(spline::free_point_count(5), 2);
    assert_eq!(free_len(5, 6), 12);
    assert_eq!(free_len(3, 6), 0);
    let s = sample_spline();
    assert_eq!(s.control_points().len(), 8 * 3);
    assert_eq!(s.control_point(-1), Some(&START[..]));
    assert_eq!(s.control_point(6), Some(&GOAL[..]));
    assert_eq!(s.control_point(-2), None);
    assert_eq!(s.control_point(7), None);
    assert_eq!(s.segment_control_points(4).map(<[f64]>::len), Some(12));
    assert_eq!(s.segment_control_points(5), None);
    assert_eq!(s.dt(), 0.4);
}

#[test]
fn segment_of_edges_and_clamping() {
    let s = sample_spline(); // t in [1, 3], dt = 0.4
    assert_eq!(s.segment_of(1.0).unwrap(), (0, 0.0));
    assert_eq!(s.segment_of(3.0).unwrap(), (4, 1.0)); // tf: last segment
    let (i, u) = s.segment_of(1.0 + 2.5 * 0.4).unwrap();
    assert_eq!(i, 2);
    assert!((u - 0.5).abs() < 1e-12);
    // Clamped outside the interval.
    assert_eq!(s.segment_of(-10.0).unwrap(), (0, 0.0));
    assert_eq!(s.segment_of(10.0).unwrap(), (4, 1.0));
    let before = s.eval(-10.0).unwrap();
    let after = s.eval(10.0).unwrap();
    assert_eq!(before.t, 1.0);
    assert_eq!(after.t, 3.0);
    // (1 + 4 + 1)/6 is not exactly 1 in floating point: allow a few ulp.
    for k in 0..3 {
        assert!((before.position[k] - START[k]).abs() < 1e-15);
        assert!((after.position[k] - GOAL[k]).abs() < 1e-15);
    }
    for x in before.velocity.iter().chain(&before.acceleration) {
        assert!(x.abs() < 1e-12);
    }
    for x in after.velocity.iter().chain(&after.acceleration) {
        assert!(x.abs() < 1e-12);
    }
}

#[test]
fn jerk_is_piecewise_constant_and_takes_the_right_segment_at_knots() {
    let s = sample_spline();
    let mut j0 = [0.0; 3];
    let mut j1 = [0.0; 3];
    let mut jk = [0.0; 3];
    s.jerk(1.0 + 0.4 * 1.1, &mut j0).unwrap();
    s.jerk(1.0 + 0.4 * 1.9, &mut j1).unwrap();
    assert_eq!(j0, j1);
    s.jerk(1.0 + 0.4 * 2.0, &mut jk).unwrap();
    let mut j2 = [0.0; 3];
    s.jerk(1.0 + 0.4 * 2.5, &mut j2).unwrap();
    for k in 0..3 {
        // Rounding of the knot time may land either side; both are O(1)/Δt³.
        assert!((jk[k] - j2[k]).abs() < 1e-9, "{jk:?} vs {j2:?}");
    }
    // On segment 0 the jerk is (x̂_2 − x̂_1)/Δt³ (tripled start).
    let dt3 = 0.4f64.powi(3);
    let expected = [(0.5 - 0.0) / dt3, (2.0 - 1.0) / dt3, (0.0 + 1.0) / dt3];
    let mut j = [0.0; 3];
    s.jerk(1.1, &mut j).unwrap();
    for k in 0..3 {
        assert!((j[k] - expected[k]).abs() < 1e-9 * expected[k].abs().max(1.0));
    }
}

#[test]
fn n3_is_a_fixed_path_with_no_free_points() {
    let mut s = RestToRestSpline::new(&START, &GOAL, &[], 3, 0.0, 1.0).unwrap();
    assert!(s.free().is_empty());
    assert!(straight_line_free(&START, &GOAL, 3).unwrap().is_empty());
    // Symmetric control polygon: the midpoint is halfway.
    let mid = s.eval(0.5).unwrap();
    for k in 0..3 {
        assert!((mid.position[k] - 0.5 * (START[k] + GOAL[k])).abs() < 1e-12);
    }
    assert!(s.set_free(&[]).is_ok());
}

#[test]
fn straight_line_free_points_are_evenly_spaced() {
    // n = 6: control points x̂_1..x̂_5 at 0, 1/4, 2/4, 3/4, 1 of the way.
    let f = straight_line_free(&[0.0], &[4.0], 6).unwrap();
    assert_eq!(f, vec![1.0, 2.0, 3.0]);
}

#[test]
fn errors_name_their_input() {
    let free = [0.0; 6];
    assert_eq!(
        RestToRestSpline::new(&START, &GOAL, &[], 2, 0.0, 1.0),
        Err(SplineError::TooFewSegments { got: 2, min: 3 })
    );
    assert_eq!(
        RestToRestSpline::new(&[], &[], &[], 5, 0.0, 1.0),
        Err(SplineError::ZeroDimension)
    );
    assert_eq!(
        RestToRestSpline::new(&START, &[1.0, 2.0], &free, 5, 0.0, 1.0),
        Err(SplineError::DimensionMismatch {
            field: Field::Goal,
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        RestToRestSpline::new(&START, &GOAL, &free[..5], 5, 0.0, 1.0),
        Err(SplineError::DimensionMismatch {
            field: Field::Free,
            expected: 6,
            got: 5
        })
    );
    let mut bad = free;
    bad[4] = f64::NAN;
    match RestToRestSpline::new(&START, &GOAL, &bad, 5, 0.0, 1.0) {
        Err(SplineError::NonFinite {
            field: Field::Free,
            index: 4,
            value,
        }) => assert!(value.is_nan()),
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(
        RestToRestSpline::new(&[0.0, f64::INFINITY, 0.0], &GOAL, &free, 5, 0.0, 1.0),
        Err(SplineError::NonFinite {
            field: Field::Start,
            index: 1,
            value: f64::INFINITY
        })
    );
    assert!(matches!(
        RestToRestSpline::new(&START, &[0.0, 0.0, f64::NAN], &free, 5, 0.0, 1.0),
        Err(SplineError::NonFinite {
            field: Field::Goal,
            index: 2,
            ..
        })
    ));
    for (t0, tf) in [
        (1.0, 1.0),
        (2.0, 1.0),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
    ] {
        assert!(
            matches!(
                RestToRestSpline::new(&START, &GOAL, &free, 5, t0, tf),
                Err(SplineError::InvalidTimeInterval { .. })
            ),
            "t0={t0} tf={tf}"
        );
    }
}

#[test]
fn failed_setters_leave_the_spline_unchanged() {
    let mut s = sample_spline();
    let before = s.clone();
    assert!(matches!(
        s.set_free(&[0.0; 5]),
        Err(SplineError::DimensionMismatch {
            field: Field::Free,
            ..
        })
    ));
    assert!(matches!(
        s.set_free(&[0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]),
        Err(SplineError::NonFinite {
            field: Field::Free,
            index: 4,
            ..
        })
    ));
    assert_eq!(
        s.set_time(3.0, 3.0),
        Err(SplineError::InvalidTimeInterval { t0: 3.0, tf: 3.0 })
    );
    assert_eq!(s, before);
    assert!(s.clone().with_time(0.0, -1.0).is_err());
    let moved = s.clone().with_time(0.0, 10.0).unwrap();
    assert_eq!(
        (moved.t0(), moved.tf(), moved.duration()),
        (0.0, 10.0, 10.0)
    );
    assert_eq!(moved.free(), s.free());
}

#[test]
fn evaluation_errors() {
    let s = sample_spline();
    let mut out2 = [0.0; 2];
    assert_eq!(
        s.position(1.5, &mut out2),
        Err(SplineError::DimensionMismatch {
            field: Field::Output,
            expected: 3,
            got: 2
        })
    );
    let mut out = [0.0; 3];
    assert!(matches!(
        s.velocity(f64::NAN, &mut out),
        Err(SplineError::NonFinite {
            field: Field::Time,
            ..
        })
    ));
    assert!(s.segment_of(f64::INFINITY).is_err());
    assert!(s.eval(f64::NEG_INFINITY).is_err());
}

#[test]
fn grid_errors() {
    assert_eq!(
        SampleGrid::new(2, &[0.5]),
        Err(SplineError::TooFewSegments { got: 2, min: 3 })
    );
    assert_eq!(SampleGrid::new(4, &[]), Err(SplineError::EmptyGrid));
    assert_eq!(
        SampleGrid::new(4, &[0.0, 1.5]),
        Err(SplineError::NodeOutOfRange { index: 1, u: 1.5 })
    );
    assert!(matches!(
        SampleGrid::new(4, &[f64::NAN]),
        Err(SplineError::NonFinite {
            field: Field::Node,
            index: 0,
            ..
        })
    ));
    for m in [0, 1, 3, 7] {
        assert_eq!(
            SampleGrid::simpson(4, m),
            Err(SplineError::OddSimpsonIntervals { got: m })
        );
    }
    let s = sample_spline();
    let grid = SampleGrid::simpson(4, 2).unwrap();
    assert_eq!(
        grid.evaluate(&s, &mut GridSamples::new()),
        Err(SplineError::SegmentCountMismatch { grid: 4, spline: 5 })
    );
    let plain = SampleGrid::new(4, &[0.5]).unwrap();
    assert_eq!(plain.quadrature_weights(), None);
    assert_eq!(
        plain.integrate(1.0, &[0.0; 4]),
        Err(SplineError::NoQuadrature)
    );
    assert_eq!(
        grid.integrate(1.0, &[0.0; 3]),
        Err(SplineError::DimensionMismatch {
            field: Field::NodeValues,
            expected: 12,
            got: 3
        })
    );
}

#[test]
fn error_messages_are_informative() {
    let e = SplineError::DimensionMismatch {
        field: Field::Free,
        expected: 6,
        got: 5,
    };
    assert_eq!(
        e.to_string(),
        "free control points: expected length 6, got 5"
    );
    let e = SplineError::TooFewSegments { got: 2, min: 3 };
    assert!(e.to_string().contains("at least 3"));
}

#[test]
fn simpson_weights_have_the_textbook_pattern() {
    let g = SampleGrid::simpson(3, 6).unwrap();
    let w = g.quadrature_weights().unwrap();
    let expected: Vec<f64> = [1.0, 4.0, 2.0, 4.0, 2.0, 4.0, 1.0]
        .iter()
        .map(|c| c / 18.0)
        .collect();
    assert_eq!(w.len(), 7);
    for (a, b) in w.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-16);
    }
    assert_eq!(
        g.nodes_u(),
        &[0.0, 1.0 / 6.0, 2.0 / 6.0, 0.5, 4.0 / 6.0, 5.0 / 6.0, 1.0]
    );
    assert_eq!(g.len(), 21);
    assert_eq!(g.node(8), Some((1, 1.0 / 6.0)));
    assert_eq!(g.node(21), None);
}

/// Integrates `p(t)` by evaluating it at the grid's node times.
fn simpson_integral(grid: &SampleGrid, t0: f64, tf: f64, p: impl Fn(f64) -> f64) -> f64 {
    let n = grid.n_segments();
    let dt = (tf - t0) / n as f64;
    let values: Vec<f64> = (0..grid.len())
        .map(|k| {
            let (i, u) = grid.node(k).unwrap();
            p(t0 + (i as f64 + u) * dt)
        })
        .collect();
    grid.integrate(dt, &values).unwrap()
}

#[test]
fn simpson_integrates_cubics_exactly() {
    // p(t) = 2t³ − 3t² + 0.5t + 4 over [−1.3, 2.9]; antiderivative by hand.
    let p = |t: f64| 2.0 * t * t * t - 3.0 * t * t + 0.5 * t + 4.0;
    let big_p = |t: f64| 0.5 * t.powi(4) - t.powi(3) + 0.25 * t * t + 4.0 * t;
    let (t0, tf) = (-1.3, 2.9);
    let exact = big_p(tf) - big_p(t0);
    for (n, m) in [(3, 2), (5, 8), (7, 4)] {
        let g = SampleGrid::simpson(n, m).unwrap();
        let approx = simpson_integral(&g, t0, tf, p);
        // Exact in exact arithmetic; rounding of ~100 terms of size ~50.
        assert!(
            (approx - exact).abs() < 1e-11,
            "n={n} m={m}: {approx} vs {exact}"
        );
    }
}

#[test]
fn simpson_error_on_a_quartic_matches_the_error_formula() {
    // Composite Simpson with node spacing h over [a, b]:
    // approx − exact = (b − a) h⁴ f⁗ / 180, f⁗ = 24 for f = t⁴.
    // This is what distinguishes Simpson from any other rule that is exact on cubics.
    let (t0, tf) = (0.0, 3.0);
    let (n, m) = (3, 2);
    let g = SampleGrid::simpson(n, m).unwrap();
    let approx = simpson_integral(&g, t0, tf, |t| t.powi(4));
    let exact = tf.powi(5) / 5.0;
    let h = (tf - t0) / (n * m) as f64;
    let predicted = (tf - t0) * h.powi(4) * 24.0 / 180.0;
    assert!(
        ((approx - exact) - predicted).abs() < 1e-12,
        "{approx} {exact} {predicted}"
    );
}

#[test]
fn simpson_integrates_the_spline_position() {
    // Position is a piecewise cubic, so Simpson on the knot-aligned grid is
    // exact. Independent value: ∫ x dt = Δt Σ_k x̂_k ∫B_k, where each uniform
    // cubic basis function integrates to Δt over its full support and the
    // parts cut off at t0 / tf are, by symmetry of the blending functions,
    // (1/24, 1/2, 23/24) of Δt for x̂_{−1}, x̂_0, x̂_1 (and mirrored at the end).
    let s = sample_spline();
    let g = SampleGrid::simpson(5, 2).unwrap();
    let mut out = GridSamples::new();
    g.evaluate(&s, &mut out).unwrap();
    let dim = s.dim();
    let cut = [1.0 / 24.0, 0.5, 23.0 / 24.0];
    for k in 0..dim {
        let xs: Vec<f64> = (0..g.len()).map(|node| out.position(node)[k]).collect();
        let approx = g.integrate(s.dt(), &xs).unwrap();
        let mut exact = 0.0;
        for j in -1..=6isize {
            let frac = match j {
                -1 | 6 => cut[0],
                0 | 5 => cut[1],
                1 | 4 => cut[2],
                _ => 1.0,
            };
            exact += s.dt() * frac * s.control_point(j).unwrap()[k];
        }
        assert!(
            (approx - exact).abs() < 1e-12,
            "coord {k}: {approx} vs {exact}"
        );
    }
}

#[test]
fn basis_rows_of_the_grid_are_the_basis_weights() {
    let g = SampleGrid::new(3, &[0.25, 0.75]).unwrap();
    for (k, &u) in g.nodes_u().iter().enumerate() {
        for d in Derivative::ALL {
            assert_eq!(g.basis_row(k, d), Some(spline::basis_weights(u, d)));
        }
    }
    assert_eq!(g.basis_row(2, Derivative::Position), None);
}

#[test]
fn decision_helpers_round_trip_and_validate() {
    let points = vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]];
    let x = points_to_decision(&points, 3).unwrap();
    assert_eq!(x, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(decision_to_points(&x, 3).unwrap(), points);
    assert_eq!(
        points_to_decision(&[vec![1.0, 2.0]], 3),
        Err(SplineError::DimensionMismatch {
            field: Field::Free,
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        decision_to_points(&x[..5], 3),
        Err(SplineError::DimensionMismatch {
            field: Field::Decision,
            expected: 6,
            got: 5
        })
    );
    assert_eq!(decision_to_points(&x, 0), Err(SplineError::ZeroDimension));
    // The decision vector is exactly what set_free consumes.
    let mut s = sample_spline();
    s.set_free(&x).unwrap();
    assert_eq!(s.control_point(2), Some(&[1.0, 2.0, 3.0][..]));
    assert_eq!(s.control_point(3), Some(&[4.0, 5.0, 6.0][..]));
}

#[test]
fn serde_round_trip_validates() {
    let s = sample_spline();
    let json = serde_json::to_string(&s).unwrap();
    let back: RestToRestSpline = serde_json::from_str(&json).unwrap();
    assert_eq!(back, s);
    let spec: SplineSpec = serde_json::from_str(&json).unwrap();
    assert_eq!(spec, s.to_spec());
    let mut bad = spec;
    bad.tf = bad.t0;
    let bad_json = serde_json::to_string(&bad).unwrap();
    assert!(serde_json::from_str::<RestToRestSpline>(&bad_json).is_err());
}
