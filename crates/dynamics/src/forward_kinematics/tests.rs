use super::*;

const CHAPTER: &str = include_str!("../../../../data/robots/chapter.json");

fn robot() -> Robot {
    Robot::from_json_str(CHAPTER).unwrap()
}

fn x0() -> Vector6<f64> {
    Vector6::new(1.2, 0.15, 0.5, 0.05, -0.05, 0.1)
}

fn lengths_at(r: &Robot, x: &Vector6<f64>) -> Vector6<f64> {
    r.kinematics(x).unwrap().lengths()
}

#[test]
fn closure_derivative_is_the_derivative_of_the_kinematics_lengths() {
    let r = robot();
    let x = x0();
    let target = lengths_at(&r, &x);
    let c = r.closure(&x, &target);
    // The residual at the pose itself is the same length formula: exactly zero.
    assert_eq!(c.residual, Vector6::zeros());
    assert_eq!(c.jacob, r.kinematics(&x).unwrap().jacobian);
    // Central differences of `Robot::kinematics`' lengths: truncation error h²/6 · l''' ≈
    // 2e-13 and rounding 1e-16/h ≈ 1e-10 at h = 1e-6; 1e-8 leaves a factor 100.
    let h = 1e-6;
    for k in 0..6 {
        let mut e = Vector6::zeros();
        e[k] = h;
        let fd = (lengths_at(&r, &(x + e)) - lengths_at(&r, &(x - e))) / (2.0 * h);
        let col = c.derivative.column(k);
        assert!((fd - col).amax() < 1e-8, "column {k}: {fd} vs {col}");
    }
}

#[test]
fn a_seed_that_solves_the_lengths_takes_no_iteration() {
    let r = robot();
    let x = x0();
    let fk = r
        .forward_kinematics(lengths_at(&r, &x).as_slice(), &x)
        .unwrap();
    assert_eq!(fk.iterations, 0);
    assert_eq!(fk.pose, x);
    assert_eq!(fk.residual, 0.0);
    assert_eq!(fk.det_jacobian, r.kinematics(&x).unwrap().det());
}

#[test]
fn converges_quadratically_from_a_nearby_seed() {
    let r = robot();
    let x = x0();
    let seed = x + Vector6::new(0.03, -0.02, 0.01, -0.03, 0.02, 0.03);
    let fk = r
        .forward_kinematics(lengths_at(&r, &x).as_slice(), &seed)
        .unwrap();
    // Quadratic convergence from a 3 cm / 0.03 rad seed, about 1e-2 → 1e-4 → 1e-8 →
    // 1e-16 m after a first damped step or two, plus the polishing step.
    assert!(fk.iterations <= 6, "{} iterations", fk.iterations);
    assert!(fk.residual <= FK_TOLERANCE);
    assert!((fk.pose - x).amax() < 1e-10);
}

#[test]
fn the_iteration_cap_and_tolerance_are_kept() {
    let r = robot();
    let x = x0();
    let l = lengths_at(&r, &x);
    let seed = x + Vector6::repeat(0.05);
    let capped = ForwardKinematicsOptions {
        max_iterations: 1,
        ..Default::default()
    };
    match r.forward_kinematics_with(l.as_slice(), &seed, &capped) {
        Err(ForwardKinematicsError::NoConvergence {
            iterations: 1,
            why,
            residual,
            ..
        }) => {
            assert_eq!(why, "iteration cap reached");
            assert!(residual > FK_TOLERANCE);
        }
        other => panic!("{other:?}"),
    }
    let loose = ForwardKinematicsOptions {
        tolerance: 1e-3,
        ..Default::default()
    };
    let fk = r
        .forward_kinematics_with(l.as_slice(), &seed, &loose)
        .unwrap();
    assert!(fk.residual <= 1e-3);
}

#[test]
fn bad_input_errors_name_the_problem() {
    let r = robot();
    let x = x0();
    let good = lengths_at(&r, &x);
    let expect = |lengths: &[f64], seed: &Vector6<f64>, text: &str| {
        let e = r.forward_kinematics(lengths, seed).unwrap_err();
        assert!(e.to_string().contains(text), "{e} lacks {text:?}");
        e
    };
    assert_eq!(
        expect(
            &good.as_slice()[..5],
            &x,
            "expected 6 leg lengths l1..l6, got 5"
        ),
        ForwardKinematicsError::WrongCount { got: 5 }
    );
    expect(&[1.0; 7], &x, "got 7");
    let mut l = good;
    l[2] = f64::NAN;
    assert!(matches!(
        expect(l.as_slice(), &x, "leg 3: length NaN is not finite"),
        ForwardKinematicsError::NonFiniteLength { leg: 3, .. }
    ));
    l[2] = f64::INFINITY;
    expect(l.as_slice(), &x, "leg 3: length inf is not finite");
    l[2] = good[2];
    l[5] = 0.0;
    assert!(matches!(
        expect(l.as_slice(), &x, "leg 6: length must be positive, got 0 m"),
        ForwardKinematicsError::NonPositiveLength { leg: 6, .. }
    ));
    l[5] = -1.2;
    expect(
        l.as_slice(),
        &x,
        "leg 6: length must be positive, got -1.2 m",
    );
    let mut seed = x;
    seed[4] = f64::NAN;
    // NaN != NaN: matched by kind, not compared.
    assert!(matches!(
        expect(good.as_slice(), &seed, "near: theta = NaN is not finite"),
        ForwardKinematicsError::NonFiniteSeed {
            coordinate: "theta",
            ..
        }
    ));
    seed[4] = f64::NEG_INFINITY;
    expect(good.as_slice(), &seed, "near: theta = -inf is not finite");
}
