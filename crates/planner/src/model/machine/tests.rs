//! The screened node check against the exact one: the same penalty, bit for bit, and the
//! same violation counts, on random poses and on poses at and around limits placed
//! exactly at their measured values.

use dynamics::nalgebra::Vector6;
use dynamics::{LEG_PAIRS, Robot, RobotSpec};

use crate::base::penalty::ViolationCounts;
use crate::model::machine::NodeTracker;
use task::PenaltyStyle;

fn shipped(name: &str) -> Robot {
    Robot::from_file(format!(
        "{}/../../data/robots/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// A deterministic stream of numbers in [0, 1) (splitmix64).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn pose(&mut self, around: &Vector6<f64>, spread: [f64; 2]) -> Vector6<f64> {
        Vector6::from_fn(|k, _| {
            around[k] + (2.0 * self.next() - 1.0) * spread[if k < 3 { 0 } else { 1 }]
        })
    }
}

/// Feed the same poses (segment by segment) to an exact and a screened tracker and
/// compare their penalties and counts for both styles and every margin up to the
/// screens'. Returns how many (segment, limit) checks the exact tracker found violated,
/// so callers can check the case is not vacuous.
fn compare(robot: &Robot, margin: f64, segments: &[Vec<Vector6<f64>>]) -> usize {
    let n = segments.len();
    let mut exact = NodeTracker::new(robot, n).unwrap();
    let mut fast = NodeTracker::screened(robot, n, margin).unwrap();
    for (seg, poses) in segments.iter().enumerate() {
        for x in poses {
            exact.observe(robot, seg, x);
            let Ok(kin) = robot.kinematics(x) else {
                continue;
            };
            fast.observe_kinematics(robot, seg, &kin);
        }
    }
    let mut violated = 0;
    for style in [PenaltyStyle::Graded, PenaltyStyle::Step] {
        for m in [margin, 0.5 * margin, 0.0] {
            let (mut ce, mut cf) = (ViolationCounts::default(), ViolationCounts::default());
            let pe = exact.penalty(robot, style, m, &mut ce);
            let pf = fast.penalty(robot, style, m, &mut cf);
            assert_eq!(pe.to_bits(), pf.to_bits(), "margin {m}: {pe} vs {pf}");
            assert_eq!(ce, cf, "margin {m}");
            violated = violated.max(ce.joints + ce.interference);
        }
    }
    violated
}

/// Random paths of poses around the chapter task's ends (chapter machine) and the
/// hexapod's neutral pose, spread enough that joint limits and clearances are violated
/// on some segments and not on others, at the default and larger margins.
#[test]
fn screened_penalty_equals_exact_on_random_poses() {
    let mut rng = Stream(3);
    let cases = [
        (
            shipped("chapter.json"),
            Vector6::new(1.2, 0.15, 0.5, 0.0, 0.0, 0.0),
            [0.5, 0.3],
        ),
        (
            shipped("hexapod.json"),
            Vector6::new(0.0, 0.0, 0.97, 0.0, 0.0, 0.0),
            [0.25, 0.35],
        ),
    ];
    for (robot, around, spread) in &cases {
        let mut violated = 0;
        for margin in [0.05, 0.2, 0.45] {
            for _ in 0..20 {
                let segments: Vec<Vec<_>> = (0..5)
                    .map(|_| (0..9).map(|_| rng.pose(around, *spread)).collect())
                    .collect();
                violated += compare(robot, margin, &segments);
            }
        }
        assert!(
            violated > 0,
            "no violation in any case: the comparison is vacuous"
        );
    }
}

/// Limits placed exactly at the values measured at a pose (margin 0, so the tightened
/// limit is the limit itself): the pose sits on every joint limit and its closest pair of
/// legs just touches; poses a few ulps to 1e-9 m away lie on both sides. The screened
/// check decides exactly as the exact one.
#[test]
fn screened_penalty_equals_exact_at_the_limits() {
    let base = shipped("chapter.json");
    let x = Vector6::new(1.3, 0.25, 0.45, 0.0, 0.0, 0.0);
    let kin = base.kinematics(&x).unwrap();
    let angles = base.joint_angles(&kin);
    let mut spec: RobotSpec = base.spec().clone();
    // Radii that make the closest pair of legs (axes) touch at x.
    let d = base
        .leg_clearances(&kin)
        .iter()
        .zip(LEG_PAIRS)
        .filter_map(|(c, (i, j))| {
            c.map(|c| {
                (
                    c + base.legs()[i].lower_radius.unwrap() + base.legs()[j].lower_radius.unwrap(),
                    i,
                    j,
                )
            })
        })
        .fold(f64::INFINITY, |m, (d, _, _)| m.min(d));
    for (i, leg) in spec.legs.iter_mut().enumerate() {
        let bj = leg.base_joint.as_mut().unwrap();
        bj.max_bend = angles[i].bend;
        leg.platform_joint.as_mut().unwrap().max_cone = angles[i].cone;
        if leg.lower.radius.is_some() {
            leg.lower.radius = Some(0.5 * d);
            leg.upper.radius = Some(0.5 * d);
        }
    }
    let robot = Robot::new(spec).unwrap();
    let mut rng = Stream(5);
    let mut violated = 0;
    for scale in [0.0, 1e-15, 1e-13, 1e-11, 1e-9] {
        let segments: Vec<Vec<_>> = (0..6)
            .map(|_| {
                (0..5)
                    .map(|_| rng.pose(&x, [scale, scale]))
                    .chain([x])
                    .collect()
            })
            .collect();
        violated += compare(&robot, 0.0, &segments);
    }
    // Some perturbed poses lie beyond the limits placed at x.
    assert!(violated > 0);
}
