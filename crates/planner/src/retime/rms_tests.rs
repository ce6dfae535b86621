//! Tests of the force-capped family (`rms_cap.rs`) and the coarse-to-fine RMS DP
//! (`rms_dp.rs`) on the fixture path of `tests.rs`, rated so that the RMS limit binds.

use super::*;
use crate::base::path_point::PathPoint;
use crate::model::problem::Problem;
use crate::model::problem::path::{path_of, timing_problem, uniform_points};
use crate::model::rms_cap::{self, fastest_capped};
use crate::model::thermal;
use crate::retime::tests::rated_at;
use crate::retime::tests::small_options;

/// The rated problem's grid, path points, timing problem and time-optimal timing (the
/// re-timing's margin, no refinement).
fn optimum(problem: &Problem, decision: &[f64]) -> (Vec<PathPoint>, topp::Problem, topp::Solution) {
    let path = path_of(problem, decision);
    let (grid, points) = uniform_points(problem, &path, small_options().grid).unwrap();
    let tp = timing_problem(problem, &grid, &points, DEFAULT_RETIME_MARGIN).unwrap();
    let fastest = topp::solve(&tp, &topp::Options::default()).unwrap();
    (points, tp, fastest)
}

/// The worst leg RMS force of `sol` slowed uniformly by `k`, on the grid (the trapezoid
/// the family and `thermal.rs` use): forces `c + g/k²`, time `k·T`.
fn grid_rms(points: &[PathPoint], sol: &topp::Solution, k: f64) -> f64 {
    let slowed = topp::Solution {
        x: sol.x.iter().map(|x| x / (k * k)).collect(),
        u: sol.u.iter().map(|u| u / (k * k)).collect(),
        t: sol.t.iter().map(|t| t * k).collect(),
        total_time: sol.total_time * k,
        ..sol.clone()
    };
    rms_cap::mean_squares(points, &slowed)
        .iter()
        .map(|q| q.sqrt())
        .fold(0.0, f64::max)
}

#[test]
fn the_force_capped_family_meets_the_rating_between_the_optimum_and_the_uniform_slow_down() {
    let (problem, decision, _, rating) = rated_at(0.97, &small_options());
    let (points, tp, fastest) = optimum(&problem, &decision);
    let margin = DEFAULT_RETIME_MARGIN;
    let c = fastest_capped(problem.robot(), &tp, &fastest, &points, margin)
        .expect("the rating binds by 3 %");
    // Capping only removes timings and slowing only adds time.
    assert!(
        c.time() >= fastest.total_time,
        "{} < {}",
        c.time(),
        fastest.total_time
    );
    // Meets the (margin-tightened) rating on the grid; 1e-9 relative is rounding of the
    // closed-form slow-down, far below the margin's 1e-3.
    let rms = grid_rms(&points, &c.solution, c.slowdown);
    assert!(
        rms <= rating * (1.0 - margin) * (1.0 + 1e-9),
        "{rms} > {rating}"
    );
    // Strictly faster than slowing the optimum uniformly (a member of the family).
    let k = thermal::thermal_slowdown(problem.robot(), &fastest, &points, 1.0, margin).unwrap();
    assert!(k > 1.0);
    assert!(
        c.time() < fastest.total_time * k,
        "{} vs {}",
        c.time(),
        fastest.total_time * k
    );
}

#[test]
fn a_tighter_rating_never_gives_a_faster_force_capped_timing() {
    let mut last = 0.0;
    for factor in [0.99, 0.97, 0.95, 0.93] {
        let (problem, decision, _, _) = rated_at(factor, &small_options());
        let (points, tp, fastest) = optimum(&problem, &decision);
        let c = fastest_capped(
            problem.robot(),
            &tp,
            &fastest,
            &points,
            DEFAULT_RETIME_MARGIN,
        )
        .expect("the rating binds");
        // β is bisected to 2⁻⁸: a last step of the bisection moves the time by about
        // 0.3 % on this path, while each 2 % step of the rating moves it by several per
        // cent, so 0.5 % cannot hide a reversal.
        assert!(
            c.time() >= last * (1.0 - 5e-3),
            "{factor}: {} < {last}",
            c.time()
        );
        last = c.time();
    }
}

#[test]
fn the_refined_rms_dp_is_never_slower_than_its_coarse_stage() {
    let (problem, decision, _, rating) = rated_at(0.97, &small_options());
    let (points, tp, fastest) = optimum(&problem, &decision);
    let margin = DEFAULT_RETIME_MARGIN;
    let levels = rms_dp::rms_dp_levels(points.len() - 1);
    let run = |refinements| {
        rms_dp::fastest_within_rms(
            &problem,
            &tp,
            &fastest,
            &points,
            margin,
            levels,
            refinements,
        )
        .expect("the DP finds a timing")
    };
    let (coarse, refined) = (run(0), run(rms_dp::REFINEMENTS));
    let t = |d: &rms_dp::RmsTiming| d.solution.total_time * d.slowdown;
    // Each band holds the fastest timing so far, and the fastest of all is kept.
    assert!(
        t(&refined) <= t(&coarse),
        "{} > {}",
        t(&refined),
        t(&coarse)
    );
    // And the bands do buy time: the coarse stage's 200 levels quantise s̈ (rms_dp.rs).
    assert!(
        t(&refined) < t(&coarse) * (1.0 - 1e-3),
        "{} vs {}",
        t(&refined),
        t(&coarse)
    );
    assert!(t(&refined) >= fastest.total_time);
    for d in [&coarse, &refined] {
        let rms = grid_rms(&points, &d.solution, d.slowdown);
        assert!(
            rms <= rating * (1.0 - margin) * (1.0 + 1e-9),
            "{rms} > {rating}"
        );
    }
    assert!(refined.solves > coarse.solves);
}
