//! `cargo xtask signs [--check]`: reconstruct the minus signs the chapter's example robot
//! (Section 4.1) lost in text extraction, and write `data/robots/chapter-no-spin.json`.
//!
//! The candidates are all sign assignments of the printed magnitudes (x, y and z) of the
//! base points `a_i` and platform points `b_i` (see [`space`]); the end poses, masses and
//! inertias are fixed as printed. A candidate survives when
//! - (a) `det(Jacob)` changes sign strictly inside the straight constant-orientation path
//!   from `x_0` to `x_f` (the chapter's Fig. 3) **and has the same sign at both ends**, so
//!   it changes sign twice. With opposite end signs every path between the end poses
//!   would cross a singularity and the chapter's singularity-free optimum (Figs. 4, 6)
//!   could not exist,
//! - (b1) both end poses have every leg within `l_min ≤ l_i ≤ l_max` (whole leg),
//! - (c) the kinematics succeeds at every pose of a 65-point grid along the path (no leg of
//!   zero length or vertical) and the sampled `det` confirms the sign change,
//! - (b2) `|det|` at both ends is at least [`END_DET_FRACTION`](setup::END_DET_FRACTION) of the largest `|det|`
//!   on that grid (the ends are clearly off zero on Fig. 3's scale),
//! - (b3) the robot file validates and the static actuator forces at both ends are within
//!   `f_max` (at a rest-to-rest end the forces are the static ones, so Eq. 25 must hold
//!   there or no feasible path exists),
//! - (b4) on a 5 cm grid over the planner's default search box, poses with the ends'
//!   `det` sign, legs within the limits and static forces within `f_max` join the two
//!   ends at constant orientation (see [`corridor`]): otherwise the chapter's
//!   constant-orientation minimum-force path at `t_f = 20 s` (slow, so nearly static)
//!   could not exist.
//!
//! Among the survivors the one with the best-conditioned ends wins: the largest
//! `min(1/cond(Jacob(x_0)), 1/cond(Jacob(x_f)))`, ties broken by the smallest code (the
//! lexicographically first sign string, `+` before `−`). Stage (a) is decided exactly from
//! four determinants per candidate, because `det(Jacob) Π l_i` is a cubic along a straight
//! translation ([`scan::cubic_crosses`]); everything the selection and the report use is
//! computed by the `dynamics` crate.

mod corridor;
mod enumerate;
mod progress;
mod report;
mod scan;
mod setup;
mod space;

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use dynamics::RobotSpec;

use crate::json;
use crate::paths::workspace_root;
use enumerate::enumerate;
use progress::Progress;
use report::report;
use setup::{OUTPUT_FILE, Setup, points_of};

/// Run the reconstruction; with `check`, verify the file in the repository instead of
/// writing it.
pub(crate) fn run(check: bool) -> Result<ExitCode> {
    let t = Instant::now();
    let setup = Setup::load()?;
    let e = enumerate(&setup, &Progress::stderr());
    let (text, spec) = report(&setup, &e, t.elapsed().as_secs_f64())?;
    print!("{text}");
    let json = json::to_string_compact_arrays(&spec)?;
    let file = workspace_root().join(OUTPUT_FILE);
    let current = std::fs::read_to_string(&file).ok();
    if check {
        return Ok(if current.as_deref() == Some(json.as_str()) {
            println!("check: {OUTPUT_FILE} matches the reconstruction");
            ExitCode::SUCCESS
        } else {
            if let Some(text) = &current {
                match serde_json::from_str::<RobotSpec>(text)
                    .ok()
                    .and_then(|spec| points_of(&spec).ok())
                    .and_then(|(a, b)| setup.space.encode(&a, &b))
                {
                    Some(code) => eprintln!(
                        "{OUTPUT_FILE} holds candidate {code} `{}`",
                        setup.space.sign_string(code)
                    ),
                    None => eprintln!(
                        "{OUTPUT_FILE} is not a sign assignment of the printed magnitudes"
                    ),
                }
            }
            eprintln!(
                "check FAILED: {OUTPUT_FILE} {} the reconstruction; run `cargo xtask signs`",
                if current.is_some() {
                    "differs from"
                } else {
                    "is missing, expected"
                }
            );
            ExitCode::FAILURE
        });
    }
    if current.as_deref() == Some(json.as_str()) {
        println!("{OUTPUT_FILE} is up to date");
    } else {
        std::fs::write(&file, json).with_context(|| format!("writing {}", file.display()))?;
        println!("wrote {OUTPUT_FILE}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::setup::*;
    use super::*;
    use dynamics::Robot;
    use enumerate::has_corridor;
    use scan::cubic_crosses;

    fn shipped() -> Robot {
        Robot::from_file(workspace_root().join(OUTPUT_FILE)).unwrap()
    }

    #[test]
    fn shipped_robot_satisfies_the_selection_criteria() {
        let robot = shipped();
        let a = Assessment::new(&robot).unwrap();
        assert_eq!(a.violations(), Vec::<String>::new());
        // Crossing strictly inside, away from the grid ends.
        assert!(a.crossings.iter().all(|&s| s > 0.0 && s < 1.0));
        // Into the other sign and back: the ends share a sign, so a singularity-free path
        // between them can exist (Figs. 4, 6).
        assert_eq!(a.crossings.len(), 2);
        assert_eq!(a.ends[0].det.signum(), a.ends[1].det.signum());
        // det really is (numerically) zero there and of opposite signs around it.
        let s = a.crossings[0];
        let d = |s: f64| robot.kinematics(&pose(s)).unwrap().det();
        assert!(d(s - 1e-3).signum() != d(s + 1e-3).signum());
        assert!(d(s).abs() < 1e-9 * a.max_abs_det());
        // Ends within the whole-leg limits and well away from singular.
        for end in &a.ends {
            assert!(end.lengths.min() >= L_MIN && end.lengths.max() <= L_MAX);
            assert!(end.forces.amax() <= F_MAX);
            assert!(end.cond.is_finite() && end.cond < 1e3);
        }
    }

    #[test]
    fn shipped_robot_has_a_static_corridor_and_the_printed_one_does_not_cross() {
        let setup = Setup::load().unwrap();
        assert!(has_corridor(&shipped(), &setup.path));
        // The same grid with a force bound no pose can meet is closed.
        let robot = shipped();
        let c = corridor::Corridor::new(
            &robot,
            setup.path.start,
            setup.path.end,
            (L_MIN, L_MAX),
            1.0,
            -1.0,
        );
        assert_eq!(c.open_count(), 0);
        assert!(!c.connects(setup.path.start, setup.path.end));
    }

    #[test]
    fn shipped_robot_is_a_sign_assignment_of_the_printed_one() {
        let setup = Setup::load().unwrap();
        let spec = shipped().spec().clone();
        let (base, platform) = points_of(&spec).unwrap();
        let code = setup
            .space
            .encode(&base, &platform)
            .expect("only signs may differ from the printed robot");
        assert_eq!(setup.spec(code), spec);
        assert!(setup.ends_within(code, 0.0));
    }

    #[test]
    fn printed_robot_fails_the_crossing_criterion() {
        let printed = Robot::from_file(workspace_root().join(PRINTED_FILE)).unwrap();
        let a = Assessment::new(&printed).unwrap();
        assert!(a.crossings.is_empty());
        assert!(
            a.violations()
                .iter()
                .any(|v| v.contains("does not change sign"))
        );
        let setup = Setup::load().unwrap();
        let (base, platform) = setup.space.apply(0);
        assert!(!cubic_crosses(&base, &platform, &setup.path));
    }
}
