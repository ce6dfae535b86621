//! Stage by stage over every sign assignment: the crossing test (a), the end checks
//! (b1–b3), the path grid (c) and the static corridor (b4), in parallel, keeping the best.

use std::time::Instant;

use dynamics::Robot;
use dynamics::nalgebra::Vector6;
use rayon::prelude::*;

use super::corridor;
use super::progress::Progress;
use super::scan::{StraightPath, cubic_crosses, jacobian_at, leg_vectors, sample, sign_changes};
use super::setup::{END_DET_FRACTION, F_MAX, GRID, L_MAX, L_MIN, Setup, pose};

/// The outcome of the enumeration.
pub(super) struct Enumeration {
    /// Per stage: description, survivors, how many of them satisfy the stroke reading
    /// of the limits at both ends, seconds.
    pub(super) stages: Vec<(String, usize, usize, f64)>,
    /// Final survivors with every leg at least `l_i2` long (`l_i1 ≥ 0`) at both ends.
    pub(super) nonnegative_strokes: usize,
    /// Restricted to the candidates with every z component as printed: survivors of (b2),
    /// the smallest largest static end force among them (N), final survivors.
    pub(super) z_as_printed: (usize, Option<f64>, usize),
    /// The rule's pick among the stage-(c) survivors, i.e. without (b2) and (b3).
    pub(super) unfiltered_pick: Option<(u32, f64)>,
    /// Final survivors, best first: `(code, score)`.
    pub(super) ranked: Vec<(u32, f64)>,
}

/// The selection order: larger score first, then smaller code.
pub(super) fn better(x: &(u32, f64), y: &(u32, f64)) -> bool {
    x.1 > y.1 || (x.1 == y.1 && x.0 < y.0)
}

/// As `Kinematics::condition_number`.
pub(super) fn condition_number(j: &dynamics::nalgebra::Matrix6<f64>) -> f64 {
    let sv = j.singular_values();
    let (max, min) = (sv.max(), sv.min());
    if min > 0.0 { max / min } else { f64::INFINITY }
}

pub(super) fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64())
}

pub(super) fn enumerate(setup: &Setup, progress: &Progress) -> Enumeration {
    let space = &setup.space;
    let path = &setup.path;
    let stroke = |codes: &[u32]| {
        codes
            .par_iter()
            .filter(|&&c| setup.ends_within(c, setup.upper_length))
            .count()
    };
    let all: Vec<u32> = (0..space.count() as u32).collect();
    let mut stages = vec![(
        "all sign assignments".to_string(),
        all.len(),
        stroke(&all),
        0.0,
    )];

    let stage = progress.stage("(a) det sign change", space.count() as usize);
    let (crossing, t): (Vec<u32>, f64) = timed(|| {
        (0..space.count() as u32)
            .into_par_iter()
            .filter(|&code| {
                stage.tick();
                let (a, b) = space.apply(code);
                cubic_crosses(&a, &b, path)
            })
            .collect()
    });
    stage.done(crossing.len(), t);
    stages.push((
        "(a) det(Jacob) changes sign inside (0, 1) and back, same sign at both ends (exact cubic test)".into(),
        crossing.len(),
        stroke(&crossing),
        t,
    ));

    let stage = progress.stage("(b1) leg lengths at the ends", crossing.len());
    let (in_limits, t): (Vec<u32>, f64) = timed(|| {
        crossing
            .par_iter()
            .copied()
            .filter(|&c| {
                stage.tick();
                setup.ends_within(c, 0.0)
            })
            .collect()
    });
    stage.done(in_limits.len(), t);
    stages.push((
        format!("(b1) both ends: {L_MIN} <= l_i <= {L_MAX} m (whole leg)"),
        in_limits.len(),
        stroke(&in_limits),
        t,
    ));

    // Grid dets with the crate-identical fast Jacobian; NaN where kinematics fails.
    let stage = progress.stage("(c) det on the grid", in_limits.len());
    let (gridded, t): (Vec<(u32, Vec<f64>)>, f64) = timed(|| {
        in_limits
            .par_iter()
            .filter_map(|&c| {
                stage.tick();
                let (a, b) = space.apply(c);
                let dets = sample(
                    |s| jacobian_at(&a, &b, path.position(s)).map_or(f64::NAN, |j| j.determinant()),
                    GRID,
                );
                let changes = sign_changes(&dets).len();
                (changes > 0 && changes.is_multiple_of(2)).then_some((c, dets))
            })
            .collect()
    });
    stage.done(gridded.len(), t);
    stages.push((
        format!(
            "(c) kinematics succeeds at all {} grid poses, sampled det confirms both sign changes",
            GRID + 1
        ),
        gridded.len(),
        stroke(&gridded.iter().map(|g| g.0).collect::<Vec<_>>()),
        t,
    ));

    let unfiltered_pick = gridded
        .par_iter()
        .map(|(c, _)| {
            let (a, b) = space.apply(*c);
            let score = [path.start, path.end]
                .iter()
                .map(|&p| jacobian_at(&a, &b, p).map_or(0.0, |j| 1.0 / condition_number(&j)))
                .fold(f64::INFINITY, f64::min);
            (*c, score)
        })
        .reduce_with(|x, y| if better(&y, &x) { y } else { x });

    let (clear_ends, t): (Vec<u32>, f64) = timed(|| {
        gridded
            .par_iter()
            .filter(|(_, dets)| {
                let max = dets.iter().fold(0.0f64, |m, d| m.max(d.abs()));
                let (d0, d1) = (dets[0].abs(), dets[GRID].abs());
                d0 >= END_DET_FRACTION * max && d1 >= END_DET_FRACTION * max
            })
            .map(|(c, _)| *c)
            .collect()
    });
    stages.push((
        format!("(b2) abs(det) at both ends >= {END_DET_FRACTION} x max abs(det) on the grid"),
        clear_ends.len(),
        stroke(&clear_ends),
        t,
    ));

    let stage = progress.stage("(b3) static forces at the ends", clear_ends.len());
    let (scored, t): (Vec<(u32, f64)>, f64) = timed(|| {
        clear_ends
            .par_iter()
            .filter_map(|&c| {
                stage.tick();
                let (force, score) = static_ends(setup, c)?;
                (force <= F_MAX).then_some((c, score))
            })
            .collect()
    });
    stage.done(scored.len(), t);
    stages.push((
        format!("(b3) valid robot, static forces abs(f_i) <= {F_MAX} N at both ends"),
        scored.len(),
        stroke(&scored.iter().map(|g| g.0).collect::<Vec<_>>()),
        t,
    ));

    let stage = progress.stage("(b4) static corridor", scored.len());
    let (scored, t): (Vec<(u32, f64)>, f64) = timed(|| {
        scored
            .par_iter()
            .copied()
            .filter(|&(c, _)| {
                stage.tick();
                Robot::new(setup.spec(c)).is_ok_and(|robot| has_corridor(&robot, path))
            })
            .collect()
    });
    stage.done(scored.len(), t);
    stages.push((
        format!(
            "(b4) a grid corridor ({} m spacing) of poses with the ends' det sign, legs within limits and static abs(f_i) <= {F_MAX} N joins the ends at constant orientation",
            corridor::SPACING
        ),
        scored.len(),
        stroke(&scored.iter().map(|g| g.0).collect::<Vec<_>>()),
        t,
    ));

    let nonnegative_strokes = scored
        .iter()
        .filter(|(c, _)| {
            let (a, b) = space.apply(*c);
            [path.start, path.end].iter().all(|&p| {
                leg_vectors(&a, &b, p)
                    .iter()
                    .all(|v| v.norm() >= setup.upper_length)
            })
        })
        .count();
    let z_printed = |c: u32| c & space.z_mask() == 0;
    let z_clear: Vec<u32> = clear_ends
        .iter()
        .copied()
        .filter(|&c| z_printed(c))
        .collect();
    let z_min_force = z_clear
        .par_iter()
        .filter_map(|&c| static_ends(setup, c).map(|(force, _)| force))
        .reduce_with(f64::min);
    let z_as_printed = (
        z_clear.len(),
        z_min_force,
        scored.iter().filter(|(c, _)| z_printed(*c)).count(),
    );
    let mut ranked = scored;
    ranked.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
    Enumeration {
        stages,
        nonnegative_strokes,
        z_as_printed,
        unfiltered_pick,
        ranked,
    }
}

/// Candidate `code` at rest at both ends, with the `dynamics` crate: the larger of the
/// largest static actuator forces `max |f_i|` at `x_0` and `x_f` (N), and the smaller
/// `1/cond(Jacob)` there (the selection score). `None` when the robot file does not
/// validate or an end pose has no inverse dynamics.
pub(super) fn static_ends(setup: &Setup, code: u32) -> Option<(f64, f64)> {
    let robot = Robot::new(setup.spec(code)).ok()?;
    let zero = Vector6::zeros();
    let (mut force, mut score) = (0.0f64, f64::INFINITY);
    for x in [pose(0.0), pose(1.0)] {
        // Finite by construction: inverse dynamics refuses to return inf/NaN forces.
        force = force.max(robot.inverse_dynamics(&x, &zero, &zero).ok()?.forces.amax());
        score = score.min(1.0 / robot.kinematics(&x).ok()?.condition_number());
    }
    Some((force, score))
}

/// Stage (b4) for one robot (see [`corridor`]).
pub(super) fn has_corridor(robot: &Robot, path: &StraightPath) -> bool {
    let Ok(kin) = robot.kinematics(&pose(0.0)) else {
        return false;
    };
    corridor::Corridor::new(
        robot,
        path.start,
        path.end,
        (L_MIN, L_MAX),
        F_MAX,
        kin.det().signum(),
    )
    .connects(path.start, path.end)
}
