//! The planner's fast paths against the exact measures they stand in for: the inverse
//! dynamics that hands back its kinematics, the thresholded leg clearances, and the
//! joint screens (cosine and sine tests instead of `atan2`), on random poses and at and
//! near the limits. A fast path may skip work only where the exact value provably cannot
//! matter; it must never pass what the exact measure flags.

use dynamics::nalgebra::{Vector3, Vector6};
use dynamics::{Kinematics, Robot, RobotSpec, segment_distance, segment_distance_squared};
use proptest::prelude::*;

fn shipped(name: &str) -> Robot {
    Robot::from_file(format!(
        "{}/../../data/robots/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// The chapter's example with capsules of every kind: different radii per leg (two
/// capsules measured per leg), one housing with its own length, one leg with a single
/// capsule, one with none.
fn mixed_capsules() -> Robot {
    let mut s: RobotSpec =
        serde_json::from_str(include_str!("../../../data/robots/chapter-as-printed.json")).unwrap();
    for (i, leg) in s.legs.iter_mut().enumerate() {
        leg.lower.radius = Some(0.02 + 0.005 * i as f64);
        leg.upper.radius = Some(0.015);
    }
    s.legs[2].lower.length = Some(0.5);
    s.legs[4].lower.radius = Some(0.015); // equal radii, no length: one merged capsule
    s.legs[5].upper.radius = None;
    s.legs[0].lower.radius = None;
    s.legs[0].upper.radius = None;
    Robot::new(s).unwrap()
}

fn x0() -> Vector6<f64> {
    Vector6::new(1.2, 0.15, 0.5, 0.05, -0.05, 0.1)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Same forces, rates and determinant as `inverse_dynamics`, and the kinematics it
    /// hands back are `kinematics(x)`, bit for bit.
    #[test]
    fn inverse_dynamics_with_kinematics_is_bit_identical(
        d in prop::array::uniform6(-0.3..0.3f64),
        v in prop::array::uniform6(-0.5..0.5f64),
        a in prop::array::uniform6(-1.0..1.0f64),
    ) {
        let x = x0() + Vector6::from(d);
        let (xd, xdd) = (Vector6::from(v), Vector6::from(a));
        for robot in [shipped("chapter.json"), shipped("hexapod.json"), mixed_capsules()] {
            let mut kin = Kinematics::default();
            let fast = robot.inverse_dynamics_with_kinematics(&x, &xd, &xdd, &mut kin);
            let reference = robot.inverse_dynamics(&x, &xd, &xdd);
            prop_assert_eq!(&fast, &reference);
            if fast.is_ok() {
                prop_assert_eq!(&kin, &robot.kinematics(&x).unwrap());
            }
        }
    }

    /// The inverse dynamics with the static forces from one leg walk and one
    /// factorisation is `inverse_dynamics` for the motion and at rest, bit for bit, and
    /// it leaves the pose's kinematics behind.
    #[test]
    fn inverse_dynamics_and_static_is_bit_identical(
        d in prop::array::uniform6(-0.3..0.3f64),
        v in prop::array::uniform6(-0.5..0.5f64),
        a in prop::array::uniform6(-1.0..1.0f64),
    ) {
        let x = x0() + Vector6::from(d);
        let (xd, xdd, zero) = (Vector6::from(v), Vector6::from(a), Vector6::zeros());
        for robot in [shipped("chapter.json"), shipped("hexapod.json"), mixed_capsules()] {
            let mut kin = Kinematics::default();
            match robot.inverse_dynamics_and_static_with_kinematics(&x, &xd, &xdd, &mut kin) {
                Ok((moving, resting)) => {
                    prop_assert_eq!(Ok(moving), robot.inverse_dynamics(&x, &xd, &xdd));
                    let want = robot.inverse_dynamics(&x, &zero, &zero).unwrap().forces;
                    // Bit for bit, signed zeros aside (an exact 0 force at rest is not
                    // drawn here): compare the bits.
                    prop_assert_eq!(resting.map(f64::to_bits), want.map(f64::to_bits));
                    prop_assert_eq!(&kin, &robot.kinematics(&x).unwrap());
                }
                Err(_) => prop_assert!(robot.inverse_dynamics(&x, &xd, &xdd).is_err()),
            }
        }
    }

    /// The three inverse dynamics of a path point from one kinematics and one
    /// factorisation are `inverse_dynamics` at rest, at `(0, x')` and at `(x', x'')`, bit
    /// for bit, and they fail exactly when one of those does. Path derivatives up to 3
    /// (m, rad per unit of the path parameter) reach the speeds of a fast plan. These
    /// ranges draw no failing point (none in 10 000 scratch draws with poses up to ±1.5),
    /// so the failures are built by the test after this block.
    #[test]
    fn path_point_dynamics_is_three_inverse_dynamics_bit_for_bit(
        d in prop::array::uniform6(-0.6..0.6f64),
        v in prop::array::uniform6(-3.0..3.0f64),
        a in prop::array::uniform6(-3.0..3.0f64),
    ) {
        let x = x0() + Vector6::from(d);
        let (dx, ddx, zero) = (Vector6::from(v), Vector6::from(a), Vector6::zeros());
        let bits = |f: &Vector6<f64>| f.map(f64::to_bits);
        for robot in [shipped("chapter.json"), shipped("hexapod.json"), mixed_capsules()] {
            let mut kin = Kinematics::default();
            let fast = robot.path_point_dynamics_with_kinematics(&x, &dx, &ddx, &mut kin);
            let rest = robot.inverse_dynamics(&x, &zero, &zero);
            let accelerating = robot.inverse_dynamics(&x, &zero, &dx);
            let moving = robot.inverse_dynamics(&x, &dx, &ddx);
            match (fast, rest, accelerating, moving) {
                (Ok(p), Ok(r), Ok(acc), Ok(m)) => {
                    prop_assert_eq!(p.at_rest, r);
                    prop_assert_eq!(bits(&p.at_rest.forces), bits(&r.forces));
                    prop_assert_eq!(bits(&p.accelerating), bits(&acc.forces));
                    prop_assert_eq!(p.moving, m);
                    prop_assert_eq!(bits(&p.moving.forces), bits(&m.forces));
                    prop_assert_eq!(bits(&p.moving.accelerations), bits(&m.accelerations));
                    prop_assert_eq!(&kin, &robot.kinematics(&x).unwrap());
                    // The convenience form is the same computation.
                    prop_assert_eq!(robot.path_point_dynamics(&x, &dx, &ddx), Ok(p));
                }
                (fast, r, acc, m) => {
                    prop_assert!(fast.is_err(), "{fast:?} although {r:?} {acc:?} {m:?}");
                    prop_assert!(r.is_err() || acc.is_err() || m.is_err());
                }
            }
        }
    }

    /// Below the bound the thresholded clearances are the exact ones, bit for bit; at or
    /// above it they are at least the bound. Bounds are drawn around the exact values
    /// (equal, one ulp either side, a nanometre either side, far) so every decision near
    /// the threshold is exercised.
    #[test]
    fn clearances_below_a_bound_are_exact(
        d in prop::array::uniform6(-0.4..0.4f64),
        pick in prop::array::uniform15(0usize..7),
        far in -0.2..0.5f64,
    ) {
        let x = x0() + Vector6::from(d);
        for robot in [shipped("chapter.json"), shipped("hexapod.json"), mixed_capsules()] {
            let Ok(kin) = robot.kinematics(&x) else { continue };
            let exact = robot.leg_clearances(&kin);
            let bound: [f64; 15] = std::array::from_fn(|k| {
                let c = exact[k].unwrap_or(0.1);
                match pick[k] {
                    0 => c,
                    1 => c.next_up(),
                    2 => c.next_down(),
                    3 => c + 1e-9,
                    4 => c - 1e-9,
                    5 => far,
                    _ => f64::INFINITY,
                }
            });
            let fast = robot.leg_clearances_below(&kin, &bound);
            for k in 0..15 {
                match exact[k] {
                    None => prop_assert_eq!(fast[k], f64::INFINITY),
                    Some(c) if c < bound[k] => prop_assert_eq!(fast[k].to_bits(), c.to_bits()),
                    Some(_) => prop_assert!(fast[k] >= bound[k], "pair {k}: {} < {}", fast[k], bound[k]),
                }
            }
            // With no bound every clearance is measured: the exact ones, bit for bit.
            let all = robot.leg_clearances_below(&kin, &[f64::INFINITY; 15]);
            for k in 0..15 {
                prop_assert_eq!(all[k].to_bits(), exact[k].unwrap_or(f64::INFINITY).to_bits());
            }
        }
    }

    /// The cached clearances keep the same guarantee along paths: poses on a straight
    /// line between two random poses (small steps, where the cache skips pairs) with
    /// random jumps, and bounds that make some pairs violate.
    #[test]
    fn cached_clearances_along_a_path_are_exact_below_the_bound(
        a in prop::array::uniform6(-0.4..0.4f64),
        b in prop::array::uniform6(-0.4..0.4f64),
        jumps in prop::array::uniform4(0usize..60),
        level in 0.0..0.08f64,
    ) {
        for robot in [shipped("chapter.json"), shipped("hexapod.json"), mixed_capsules()] {
            let bound = [level; 15];
            let mut cache = dynamics::ClearanceCache::default();
            let mut skipped = 0;
            for step in 0..60 {
                let s = step as f64 / 59.0;
                let mut x = x0() + Vector6::from(a) * (1.0 - s) + Vector6::from(b) * s;
                if jumps.contains(&step) {
                    x += Vector6::from(b) - Vector6::from(a);
                }
                let Ok(kin) = robot.kinematics(&x) else { continue };
                let exact = robot.leg_clearances(&kin);
                let fast = robot.leg_clearances_below_cached(&kin, &bound, &mut cache);
                for k in 0..15 {
                    match exact[k] {
                        None => prop_assert_eq!(fast[k], f64::INFINITY),
                        Some(c) if c < bound[k] => prop_assert_eq!(fast[k].to_bits(), c.to_bits(), "step {} pair {}", step, k),
                        Some(c) => {
                            prop_assert!(fast[k] >= bound[k], "step {step} pair {k}: {} < {}", fast[k], bound[k]);
                            skipped += usize::from(fast[k] == f64::INFINITY && c < 1e3);
                        }
                    }
                }
            }
            // Whether the cache skips anything depends on the drawn path and level (a
            // level above every clearance leaves nothing to skip), so liveness is the
            // deterministic `the_cache_skips_pairs_along_a_slow_path` below; here only
            // its guarantee is checked. `skipped` is kept for the failure message.
            let _ = skipped;
        }
    }

    /// `segment_distance` is the root of `segment_distance_squared`, bit for bit.
    #[test]
    fn squared_segment_distance_is_its_square(p in prop::array::uniform12(-1.0..1.0f64)) {
        let v = |k: usize| Vector3::new(p[k], p[k + 1], p[k + 2]);
        let (a, b, c, e) = (v(0), v(3), v(6), v(9));
        prop_assert_eq!(
            segment_distance(&a, &b, &c, &e).to_bits(),
            segment_distance_squared(&a, &b, &c, &e).sqrt().to_bits()
        );
    }
}

/// Legs well clear of each other are skipped, so the fast path does skip work: at the
/// hexapod's neutral pose (two capsules per leg) every pair more than 10 cm apart is
/// skipped at a 1 mm bound.
#[test]
fn clearances_far_beyond_the_bound_are_skipped() {
    let robot = shipped("hexapod.json");
    let kin = robot
        .kinematics(&Vector6::new(0.0, 0.0, 0.97, 0.0, 0.0, 0.0))
        .unwrap();
    let exact = robot.leg_clearances(&kin);
    let fast = robot.leg_clearances_below(&kin, &[1e-3; 15]);
    let skipped = (0..15)
        .filter(|&k| fast[k] == f64::INFINITY && exact[k].is_some())
        .count();
    let clear = exact.iter().flatten().filter(|&&c| c > 0.1).count();
    // Legs 10 cm apart clear a 1 mm bound by far more than the radii and the slack.
    assert!(
        skipped >= clear && clear > 0,
        "{skipped} skipped, {clear} clear"
    );
}

/// The cache does skip work: along a slow straight path near the hexapod's neutral pose
/// (1 mm steps) at a 1 mm bound, pairs proven clear at one pose are skipped at the next.
#[test]
fn the_cache_skips_pairs_along_a_slow_path() {
    let robot = shipped("hexapod.json");
    let mut cache = dynamics::ClearanceCache::default();
    let mut skipped = 0;
    for step in 0..20 {
        let x = Vector6::new(0.001 * step as f64, 0.0, 0.97, 0.0, 0.0, 0.0);
        let kin = robot.kinematics(&x).unwrap();
        let exact = robot.leg_clearances(&kin);
        let fast = robot.leg_clearances_below_cached(&kin, &[1e-3; 15], &mut cache);
        skipped += (0..15)
            .filter(|&k| fast[k] == f64::INFINITY && exact[k].is_some())
            .count();
    }
    assert!(skipped > 0, "the cache never skipped a pair");
}

/// A deterministic stream of numbers in [0, 1) (splitmix64), for the sweeps below.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A unit vector at angle `theta` from unit `n`, turned by `phi` about it.
fn at_angle(n: &Vector3<f64>, theta: f64, phi: f64) -> Vector3<f64> {
    let e1 = n.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
    let e2 = n.cross(&e1);
    (n * theta.cos() + (e1 * phi.cos() + e2 * phi.sin()) * theta.sin()).normalize()
}

/// Offsets from a limit: exactly on it, a few ulps, the screens' slack, and far.
const OFFSETS: [f64; 11] = [
    0.0, 1e-16, -1e-16, 1e-12, -1e-12, 1e-9, -1e-9, 3e-9, -3e-9, 1e-3, -1e-3,
];

/// The bend and cone screens never pass a direction whose exact angle exceeds the
/// screened angle, swept at and around the angle (and over random directions), and pass
/// every direction clearly (1e-6 rad) inside it.
#[test]
fn cone_screens_never_pass_an_angle_beyond_theirs() {
    let robot = shipped("chapter.json");
    let mut rng = Stream(7);
    let mut passed_inside = 0;
    for leg in robot.legs() {
        let (bj, pj) = (&leg.base_joint, &leg.platform_joint);
        for limit in [bj.max_bend.unwrap(), 0.05, 1.5, 3.0] {
            let (bs, cs) = (bj.screen(limit, [limit; 2]), pj.screen(limit));
            let (nb, nc) = (bj.neutral.unwrap(), pj.neutral.unwrap());
            for k in 0..4000 {
                let theta = if k < 2000 {
                    limit + OFFSETS[k % OFFSETS.len()] * (1.0 + rng.next())
                } else {
                    rng.next() * std::f64::consts::PI
                };
                let phi = rng.next() * std::f64::consts::TAU;
                let u = at_angle(&nb, theta, phi);
                let bend = bj.bend(&u).unwrap();
                if bs.bend_within(&u) {
                    assert!(bend <= limit, "bend {bend} passed at limit {limit}");
                } else {
                    assert!(
                        bend > limit - 1e-6,
                        "bend {bend} far inside {limit} not passed"
                    );
                }
                let ub = at_angle(&nc, theta, phi);
                let cone = pj.cone(&ub).unwrap();
                if cs.within(&ub) {
                    assert!(cone <= limit, "cone {cone} passed at limit {limit}");
                    passed_inside += 1;
                } else {
                    assert!(
                        cone > limit - 1e-6,
                        "cone {cone} far inside {limit} not passed"
                    );
                }
            }
        }
        // Angles outside (0, π) give screens that pass nothing.
        for bad in [0.0, -0.1, std::f64::consts::PI, f64::NAN] {
            let u = bj.neutral.unwrap();
            assert!(!bj.screen(bad, [bad; 2]).bend_within(&u));
            assert!(!pj.screen(bad).within(&pj.neutral.unwrap()));
        }
    }
    assert!(passed_inside > 1000);
}

/// The base joints' angle screen never passes a direction whose exact `|Δα|` or `|Δβ|`
/// exceeds the screened angles: directions built from joint angles at, around and far
/// from the angles, on every leg of the hexapod (mounted axes, `max_angles`).
#[test]
fn angle_screen_never_passes_an_angle_beyond_its() {
    let robot = shipped("hexapod.json");
    let mut rng = Stream(11);
    let mut passed = 0;
    for leg in robot.legs() {
        let bj = &leg.base_joint;
        let q = bj.mount();
        let nl = q.transpose() * bj.neutral.unwrap();
        let (a0, b0) = (nl.y.atan2(nl.x), (-nl.z).atan2(nl.x.hypot(nl.y)));
        for limits in [bj.max_angles.unwrap(), [0.3, 0.2], [3.0, 0.05]] {
            let screen = bj.screen(1.0, limits);
            for k in 0..6000 {
                let pick = |lim: f64, r: &mut Stream| match k % 3 {
                    0 => lim + OFFSETS[(k / 3) % OFFSETS.len()] * (1.0 + r.next()),
                    1 => (2.0 * r.next() - 1.0) * lim,
                    _ => (2.0 * r.next() - 1.0) * 1.5 * lim,
                };
                let sa = if rng.next() < 0.5 { 1.0 } else { -1.0 };
                let sb = if rng.next() < 0.5 { 1.0 } else { -1.0 };
                let (da, db) = (
                    sa * pick(limits[0], &mut rng),
                    sb * pick(limits[1], &mut rng),
                );
                let (al, be) = (a0 + da, b0 + db);
                if be.abs() >= std::f64::consts::FRAC_PI_2 {
                    continue;
                }
                let local = Vector3::new(al.cos() * be.cos(), al.sin() * be.cos(), -be.sin());
                let u = q * local;
                let [ea, eb] = bj.joint_angles(&u).unwrap();
                if screen.angles_within(bj, &u) {
                    assert!(
                        ea.abs() <= limits[0] && eb.abs() <= limits[1],
                        "({ea}, {eb}) passed at {limits:?}"
                    );
                    passed += 1;
                } else if ea.abs() < limits[0] - 1e-6 && eb.abs() < limits[1] - 1e-6 {
                    panic!("({ea}, {eb}) far inside {limits:?} not passed");
                }
            }
        }
    }
    assert!(passed > 5000, "{passed}");
}

/// Where one of the three inverse dynamics fails, the path point fails: at a singular
/// pose (bisected on the sign of `det(Jacob)` where the straight line of the shipped
/// `time-optimal` task crosses `det = 0`) and with a non-finite path derivative. The
/// proptest above draws no such points.
#[test]
fn path_point_dynamics_fails_where_the_inverse_dynamics_fail() {
    let robot = shipped("chapter.json");
    let start = Vector6::new(1.6, 0.2, 0.6, 0.0, 0.0, 0.0);
    let goal = Vector6::new(0.8, 0.1, 0.4, 0.0, 0.0, 0.0);
    let at = |t: f64| start + (goal - start) * t;
    let det = |t: f64| robot.kinematics(&at(t)).unwrap().jacobian.determinant();
    let ts: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
    let k = ts
        .windows(2)
        .position(|w| det(w[0]).signum() != det(w[1]).signum())
        .expect("the straight line crosses det = 0");
    let (mut lo, mut hi) = (ts[k], ts[k + 1]);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if det(mid).signum() == det(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = at(lo);
    let (dx, ddx, zero) = (goal - start, Vector6::zeros(), Vector6::zeros());
    assert!(
        robot.inverse_dynamics(&x, &zero, &zero).is_err(),
        "the bisected pose is singular"
    );
    assert!(robot.path_point_dynamics(&x, &dx, &ddx).is_err());
    // A regular pose with a non-finite derivative: only the calls that take it fail.
    let mut nan = dx;
    nan[2] = f64::NAN;
    assert!(robot.inverse_dynamics(&start, &zero, &zero).is_ok());
    assert!(robot.inverse_dynamics(&start, &nan, &ddx).is_err());
    assert!(robot.path_point_dynamics(&start, &nan, &ddx).is_err());
    assert!(robot.path_point_dynamics(&start, &dx, &nan).is_err());
    assert!(robot.path_point_dynamics(&start, &dx, &ddx).is_ok());
}
