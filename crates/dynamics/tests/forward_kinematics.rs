//! Forward kinematics against the inverse kinematics on the shipped machines
//! (`data/robots/chapter.json`, `data/robots/hexapod.json`): round trips over seeded
//! random poses, and lengths just past a singularity, which have no solution near the
//! seed and must be refused rather than answered with a pose.

use dynamics::nalgebra::Vector6;
use dynamics::{ForwardKinematicsError, ForwardKinematicsOptions, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn shipped(name: &str) -> Robot {
    Robot::from_file(format!(
        "{}/../../data/robots/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Poses and seeds with a smaller pivot ratio of `Jacob` are too near a singularity for
/// a seed on the pose's branch to be told from one across it.
const MIN_PIVOT_RATIO: f64 = 1e-3;

/// A shipped machine, the centre of its random poses and how far from a pose its seed
/// may be (m and rad per coordinate).
struct Machine {
    name: &'static str,
    robot: Robot,
    centre: Vector6<f64>,
    seed_step: f64,
}

/// The chapter machine's poses are centred between its tasks' end poses (`[1.6, 0.2,
/// 0.6]`, `[0.8, 0.1, 0.4]`), the hexapod's at its tasks' height. The chapter machine is
/// near-singular everywhere there (`|det Jacob|` about 1e-5, `‖Jacob⁻¹‖` up to 6000,
/// a third of the box across a singularity from its centre), so that several poses of
/// the same `det` sign lie within centimetres with the same lengths: its seeds are
/// within 5 mm and 5 mrad (a controller cycle at 1 kHz moves less than 1 mm), the
/// hexapod's (`‖Jacob⁻¹‖` ≤ 3.1) within 5 cm and 50 mrad. docs/dynamics.md has the
/// counts at other distances.
fn machines() -> [Machine; 2] {
    [
        Machine {
            name: "chapter.json",
            robot: shipped("chapter.json"),
            centre: Vector6::new(1.2, 0.15, 0.5, 0.0, 0.0, 0.0),
            seed_step: 0.005,
        },
        Machine {
            name: "hexapod.json",
            robot: shipped("hexapod.json"),
            centre: Vector6::new(0.0, 0.0, 0.97, 0.0, 0.0, 0.0),
            seed_step: 0.05,
        },
    ]
}

/// Smallest over largest LU pivot of `Jacob` at `x`.
fn pivot_ratio(robot: &Robot, x: &Vector6<f64>) -> f64 {
    let d = robot
        .kinematics(x)
        .unwrap()
        .jacobian
        .lu()
        .u()
        .diagonal()
        .abs();
    d.min() / d.max()
}

/// Whether the seed `near` is on the branch of the pose `x`, well inside it: the pivot
/// ratio at least [`MIN_PIVOT_RATIO`] and the `det` sign of `x` at both and at eight
/// points between, so that the straight segment between them crosses no singularity.
fn same_branch(robot: &Robot, x: &Vector6<f64>, near: &Vector6<f64>) -> bool {
    let sign = robot.kinematics(x).unwrap().det().signum();
    (0..=9).all(|k| {
        let y = x + (near - x) * (k as f64 / 9.0);
        robot.kinematics(&y).unwrap().det().signum() == sign
            && pivot_ratio(robot, &y) >= MIN_PIVOT_RATIO
    })
}

/// Round-trip statistics over the poses of one machine.
#[derive(Debug, Default)]
struct Trip {
    /// `max |l(fk(l(x))) − l(x)|`, m.
    max_length_error: f64,
    /// `max |fk(l(x)) − x|`, m and rad.
    max_pose_error: f64,
    max_iterations: usize,
    /// Poses whose seed was not on their branch (not solved).
    skipped: usize,
    /// Poses solved.
    solved: usize,
    /// Errors, with the first one's text.
    failed: Vec<String>,
}

/// `n` random poses within 0.1 m and 0.1 rad per coordinate of the machine's centre,
/// each solved from a seed within its `seed_step`.
fn round_trip(m: &Machine, n: usize, seed: u64) -> Trip {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = |s: f64| Vector6::from_fn(|_, _| rng.random_range(-s..s));
    let mut trip = Trip::default();
    for _ in 0..n {
        let x = m.centre + v(0.1);
        let near = x + v(m.seed_step);
        if !same_branch(&m.robot, &x, &near) {
            trip.skipped += 1;
            continue;
        }
        let lengths = m.robot.kinematics(&x).unwrap().lengths();
        match m.robot.forward_kinematics(lengths.as_slice(), &near) {
            Ok(fk) => {
                let back = m.robot.kinematics(&fk.pose).unwrap().lengths();
                trip.max_length_error = trip.max_length_error.max((back - lengths).amax());
                trip.max_pose_error = trip.max_pose_error.max((fk.pose - x).amax());
                trip.max_iterations = trip.max_iterations.max(fk.iterations);
                trip.solved += 1;
            }
            Err(e) => trip.failed.push(format!("pose {x:?} from {near:?}: {e}")),
        }
    }
    trip
}

/// 10 000 poses per machine (about 0.3 s for both in the test profile, which the
/// workspace optimises): the count, so no separate long run is needed.
#[test]
fn round_trip_over_random_poses_of_both_machines() {
    for m in machines() {
        let trip = round_trip(&m, 10_000, 37);
        // Round-off only: `|L_i|` has a few ulps of error (1e-15 m) and the pose that of
        // the polishing Newton step, `‖(∂l/∂x)⁻¹‖` (≤ 6000 on the chapter machine) times
        // that; 1e-10 is the bound.
        assert!(trip.failed.is_empty(), "{}: {:?}", m.name, trip.failed);
        assert!(trip.max_length_error <= 1e-10, "{}: {trip:?}", m.name);
        assert!(trip.max_pose_error <= 1e-10, "{}: {trip:?}", m.name);
        // The seeds are near enough that nearly all of them name their pose's branch
        // (a tenth skipped on the chapter machine, none on the hexapod).
        assert!(trip.solved >= 8_000, "{}: {trip:?}", m.name);
        eprintln!("{}: {trip:?}", m.name);
    }
}

/// A pose on a singularity (`det Jacob` = 0 to rounding), found by bisecting `det` on
/// the segment from `a` to `b`, whose ends have opposite signs.
fn singular_pose(robot: &Robot, mut a: Vector6<f64>, mut b: Vector6<f64>) -> Vector6<f64> {
    let det = |x: &Vector6<f64>| robot.kinematics(x).unwrap().det();
    let sign_a = det(&a).signum();
    assert_ne!(sign_a, det(&b).signum(), "no singularity between the ends");
    for _ in 0..60 {
        let mid = (a + b) / 2.0;
        if det(&mid).signum() == sign_a {
            a = mid;
        } else {
            b = mid;
        }
    }
    (a + b) / 2.0
}

/// The fold at a singular pose `x*`: `∂l/∂x` (central differences of the lengths) has a
/// null direction `v` and a left null direction `w`; near `x*` the lengths reach
/// `l(x*) + δ·w` only for `δ` of one sign, that of `κ = wᵀ ∂²l/∂s² (x* + s v)`. Returns
/// `(v, w, κ)`.
fn fold(robot: &Robot, x: &Vector6<f64>) -> (Vector6<f64>, Vector6<f64>, f64) {
    let l = |x: &Vector6<f64>| robot.kinematics(x).unwrap().lengths();
    let h = 1e-6;
    let d = dynamics::nalgebra::Matrix6::from_fn(|r, c| {
        let mut e = Vector6::zeros();
        e[c] = h;
        (l(&(x + e))[r] - l(&(x - e))[r]) / (2.0 * h)
    });
    let svd = d.svd(true, true);
    let k = svd.singular_values.imin();
    let w: Vector6<f64> = svd.u.unwrap().column(k).into();
    let v: Vector6<f64> = svd.v_t.unwrap().row(k).transpose();
    let s = 1e-3;
    let kappa = w.dot(&(l(&(x + s * v)) + l(&(x - s * v)) - 2.0 * l(x))) / (s * s);
    (v, w, kappa)
}

/// At a singular pose `x*` of each machine (on a yaw-and-pitch line from the centre):
/// lengths `l(x*) − ε sign(κ) w` (ε = 0.1 and 1 mm), which no pose near `x*` has, from
/// seeds 1 cm either side along the null direction, with and without continuation, are
/// refused with [`ForwardKinematicsError::NoConvergence`]; and a seed across the
/// singularity from a pose gets the solution on its own branch.
#[test]
fn lengths_just_past_a_singularity_are_refused_not_answered() {
    for m in machines() {
        // The singularity nearest the centre along a yaw-and-pitch line.
        let dir = Vector6::new(0.0, 0.0, 0.0, 1.0, 0.5, 0.0);
        let det = |x: &Vector6<f64>| m.robot.kinematics(x).unwrap().det();
        let far = (1..200)
            .map(|k| m.centre + dir * (k as f64 * 0.01))
            .find(|x| det(x).signum() != det(&m.centre).signum())
            .unwrap_or_else(|| panic!("{}: no singularity along the line", m.name));
        let star = singular_pose(&m.robot, m.centre, far);
        let (v, w, kappa) = fold(&m.robot, &star);
        let l_star = m.robot.kinematics(&star).unwrap().lengths();
        for eps in [1e-4, 1e-3] {
            let unreachable = l_star - eps * kappa.signum() * w;
            for side in [-1.0, 1.0] {
                let seed = star + side * 0.01 * v;
                for continuation in [true, false] {
                    let options = ForwardKinematicsOptions {
                        continuation,
                        ..Default::default()
                    };
                    match m
                        .robot
                        .forward_kinematics_with(unreachable.as_slice(), &seed, &options)
                    {
                        Err(ForwardKinematicsError::NoConvergence { residual, pose, .. }) => {
                            // It stops at the fold, where the residual is smallest: about
                            // `eps` from the lengths, within centimetres of `x*`.
                            assert!(residual > 0.1 * eps, "{}: {residual}", m.name);
                            let off = (Vector6::from(pose) - star).amax();
                            assert!(off < 0.02, "{}: stopped {off} from x*", m.name);
                        }
                        other => panic!("{} eps {eps} side {side}: {other:?}", m.name),
                    }
                }
            }
        }
        // Across the singularity: the lengths of a pose `x_a` centimetres on one side,
        // seeded millimetres across it. The seed names its own branch, where the fold
        // mirrors `x_a`: the answer is that mirror pose, never `x_a`.
        let g = Vector6::from_fn(|k, _| {
            let mut e = Vector6::zeros();
            e[k] = 1e-6;
            (det(&(star + e)) - det(&(star - e))) / 2e-6
        })
        .normalize();
        for (a, b) in [(0.02, 0.001), (0.03, 0.002)] {
            let x_a = star + a * g;
            let seed = star - b * g;
            let lengths = m.robot.kinematics(&x_a).unwrap().lengths();
            let fk = m
                .robot
                .forward_kinematics(lengths.as_slice(), &seed)
                .unwrap();
            assert_eq!(fk.det_jacobian.signum(), det(&seed).signum(), "{}", m.name);
            assert_ne!(fk.det_jacobian.signum(), det(&x_a).signum(), "{}", m.name);
            let back = m.robot.kinematics(&fk.pose).unwrap().lengths();
            assert!((back - lengths).amax() <= 1e-10, "{}", m.name);
            assert!((fk.pose - x_a).amax() > 0.01, "{}", m.name);
        }
    }
}
