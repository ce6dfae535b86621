//! The printed report of the reconstruction and the robot file it writes.

use std::fmt::Write as _;

use anyhow::Result;
use anyhow::{Context, bail};
use dynamics::nalgebra::Vector6;
use dynamics::{Robot, RobotSpec};
use rayon::prelude::*;

use super::enumerate::Enumeration;
use super::setup::{
    Assessment, GRID, L_MAX, L_MIN, PRINTED_FILE, SHOW_RUNNERS_UP, Setup, X0, XF, pose,
};
use super::space::PointSet;

pub(super) fn fmt_vec(v: &Vector6<f64>, decimals: usize) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.decimals$}")).collect();
    format!("[{}]", items.join(", "))
}

pub(super) fn range(v: &Vector6<f64>) -> (f64, f64) {
    (v.min(), v.max())
}

/// The left singular vector of `Jacob` for its smallest singular value: the actuator
/// force pattern that blows up near the singularity, scaled so its largest component is +1.
pub(super) fn singular_force_mode(robot: &Robot, x: &Vector6<f64>) -> Result<Vector6<f64>> {
    let j = robot.kinematics(x)?.jacobian;
    let svd = j.svd(true, false);
    let (k, _) = svd.singular_values.argmin();
    let u = svd.u.context("SVD without U")?;
    let mode: Vector6<f64> = u.column(k).into_owned();
    let big = mode[mode.iamax()];
    Ok(mode / big)
}

/// The two actuators with the largest components of the singular force mode at the first
/// crossing of the straight path (1-based, larger component first), with the mode.
pub(super) fn dominant_pair(robot: &Robot) -> Result<((usize, usize), Vector6<f64>, f64)> {
    let a = Assessment::new(robot)?;
    let s = *a.crossings.first().context("no crossing")?;
    let mode = singular_force_mode(robot, &pose(s))?;
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&i, &j| mode[j].abs().total_cmp(&mode[i].abs()).then(i.cmp(&j)));
    Ok(((order[0] + 1, order[1] + 1), mode, s))
}

pub(super) fn report(setup: &Setup, e: &Enumeration, total: f64) -> Result<(String, RobotSpec)> {
    let space = &setup.space;
    let mut out = String::new();
    let w = &mut out;
    writeln!(
        w,
        "# Sign reconstruction of the chapter's example robot (Section 4.1)"
    )?;
    writeln!(w, "printed magnitudes: {PRINTED_FILE}")?;
    let zeros: Vec<String> = ["a", "b"]
        .iter()
        .enumerate()
        .flat_map(|(set, name)| {
            let pts = if set == 0 {
                &setup.printed.base_points
            } else {
                &setup.printed.platform_points
            };
            (0..6).flat_map(move |i| {
                (0..3)
                    .filter(move |&c| pts[i][c] == 0.0)
                    .map(move |c| format!("{name}{}.{}", i + 1, ['x', 'y', 'z'][c]))
            })
        })
        .collect();
    writeln!(
        w,
        "varying: signs of the x, y, z components of a_i and b_i, {} components \
         (zero magnitude, no sign: {}) -> {} candidates",
        space.slots().len(),
        zeros.join(", "),
        space.count()
    )?;
    writeln!(
        w,
        "fixed: magnitudes, masses, inertias, gravity, end poses; path x(s) = (1-s) x_0 + s x_f, \
         x_0 = {:?}, x_f = {:?}",
        X0, XF
    )?;
    writeln!(
        w,
        "slot order (code bit {} .. bit 0): {}",
        space.slots().len() - 1,
        {
            let names: Vec<String> = space.slots().iter().map(ToString::to_string).collect();
            names.join(" ")
        }
    )?;
    writeln!(w)?;
    writeln!(w, "## Stages")?;
    writeln!(
        w,
        "| stage | survivors | of which also {L_MIN} <= l_i - {} <= {L_MAX} m at both ends (stroke reading) | time (s) |",
        setup.upper_length
    )?;
    writeln!(w, "|---|---:|---:|---:|")?;
    for (name, count, stroke, t) in &e.stages {
        writeln!(w, "| {name} | {count} | {stroke} | {t:.2} |")?;
    }
    writeln!(
        w,
        "final survivors with every leg at least l_i2 = {} m long (l_i1 >= 0) at both ends: {}",
        setup.upper_length, e.nonnegative_strokes
    )?;
    let (z_clear, z_force, z_final) = e.z_as_printed;
    writeln!(
        w,
        "with every z component as printed: {z_clear} survive (b2), the smallest largest \
         static end force among them is {} N, and {z_final} survive every stage",
        z_force.map_or("-".to_string(), |f| format!("{f:.1}"))
    )?;
    writeln!(w)?;

    let Some(&(winner, best)) = e.ranked.first() else {
        bail!("no candidate survives the criteria\n{out}");
    };
    writeln!(w, "## Selection")?;
    writeln!(
        w,
        "rule: maximise min(1/cond(Jacob(x_0)), 1/cond(Jacob(x_f))); ties: smallest code \
         (lexicographically first sign string, + before -)"
    )?;
    let within = |frac: f64| {
        e.ranked
            .iter()
            .filter(|r| r.1 >= best * (1.0 - frac))
            .count()
    };
    let ties = e.ranked.iter().filter(|r| r.1 == best).count();
    writeln!(
        w,
        "survivors: {}; runners-up tied exactly with the winner: {}, within 5% of its score: {}, within 10%: {}",
        e.ranked.len(),
        ties - 1,
        within(0.05) - 1,
        within(0.10) - 1
    )?;
    writeln!(w, "| rank | code | signs | max end cond | crossing s |")?;
    writeln!(w, "|---:|---:|---|---:|---|")?;
    for (rank, &(code, score)) in e.ranked.iter().take(SHOW_RUNNERS_UP + 1).enumerate() {
        let robot = Robot::new(setup.spec(code))?;
        let a = Assessment::new(&robot)?;
        let s: Vec<String> = a.crossings.iter().map(|s| format!("{s:.4}")).collect();
        writeln!(
            w,
            "| {} | {code} | `{}` | {:.2} | {} |",
            rank + 1,
            space.sign_string(code),
            1.0 / score,
            s.join(", ")
        )?;
    }
    // Informative only: the chapter says actuators 2 and 3 peak where the planned
    // constant-orientation path is nearest to a singular manifold.
    let pairs: Vec<(u32, f64, (usize, usize))> = e
        .ranked
        .par_iter()
        .map(|&(c, score)| {
            let robot = Robot::new(setup.spec(c))?;
            Ok((c, score, dominant_pair(&robot)?.0))
        })
        .collect::<Result<_>>()?;
    let two_three: Vec<&(u32, f64, (usize, usize))> = pairs
        .iter()
        .filter(|p| matches!(p.2, (2, 3) | (3, 2)))
        .collect();
    write!(
        w,
        "not used for the choice: survivors whose singular force mode at the crossing is \
         dominated by actuators 2 and 3: {}",
        two_three.len()
    )?;
    match two_three.first() {
        Some(&&(c, score, _)) => writeln!(
            w,
            "; the best-conditioned of them: code {c} `{}`, max end cond {:.2}, rank {}",
            space.sign_string(c),
            1.0 / score,
            1 + e
                .ranked
                .iter()
                .position(|r| r.0 == c)
                .unwrap_or(usize::MAX - 1)
        )?,
        None => writeln!(w)?,
    }
    writeln!(w)?;

    if let Some((c, score)) = e.unfiltered_pick {
        let robot = Robot::new(setup.spec(c))?;
        let a = Assessment::new(&robot)?;
        let forces = a.ends.iter().map(|e| e.forces.amax()).fold(0.0, f64::max);
        let ratio = a
            .ends
            .iter()
            .map(|e| e.det.abs())
            .fold(f64::INFINITY, f64::min)
            / a.max_abs_det();
        writeln!(
            w,
            "without (b2) and (b3) the rule would pick code {c} `{}` (max end cond {:.2}): \
             its largest static end force is {forces:.1} N and its smaller end abs(det) is \
             {ratio:.3} of the path's max",
            space.sign_string(c),
            1.0 / score
        )?;
    }
    let printed = Robot::new(setup.printed.clone())?;
    let pk = [pose(0.0), pose(1.0)].map(|x| printed.kinematics(&x));
    let (k0, k1) = (
        pk[0].as_ref().map_err(Clone::clone)?,
        pk[1].as_ref().map_err(Clone::clone)?,
    );
    writeln!(
        w,
        "for comparison, the signs as printed (code 0): det(x_0) = {:.4e}, det(x_f) = {:.4e}, \
         cond {:.2} and {:.2}, no sign change along the path",
        k0.det(),
        k1.det(),
        k0.condition_number(),
        k1.condition_number()
    )?;
    writeln!(w)?;

    let spec = setup.spec(winner);
    let robot = Robot::new(spec.clone())?;
    let a = Assessment::new(&robot)?;
    let violations = a.violations();
    if !violations.is_empty() {
        bail!(
            "the winner fails the crate-side check (fast path and crate disagree): {}",
            violations.join("; ")
        );
    }
    writeln!(
        w,
        "## Chosen robot: code {winner}, signs `{}`",
        space.sign_string(winner)
    )?;
    writeln!(w, "| i | a_i (N frame, m) | b_i (B frame, m) |")?;
    writeln!(w, "|---:|---|---|")?;
    let signed = |p: &[f64; 3], set: PointSet, i: usize| {
        let items: Vec<String> = (0..3)
            .map(|c| {
                let varies = space
                    .slots()
                    .iter()
                    .any(|s| s.set == set && s.leg == i && s.axis == c);
                let v = if varies {
                    format!("{:+}", p[c])
                } else {
                    format!("{}", p[c])
                };
                v.replace('-', "−")
            })
            .collect();
        format!("({})", items.join(", "))
    };
    for i in 0..6 {
        writeln!(
            w,
            "| {} | {} | {} |",
            i + 1,
            signed(&spec.base_points[i], PointSet::Base, i),
            signed(&spec.platform_points[i], PointSet::Platform, i)
        )?;
    }
    writeln!(
        w,
        "(signed entries vary; unsigned ones are zero magnitudes)"
    )?;
    writeln!(w)?;
    writeln!(w, "## Straight constant-orientation path")?;
    let ((first, second), mode, _) = dominant_pair(&robot)?;
    for s in &a.crossings {
        let x = pose(*s);
        writeln!(
            w,
            "det(Jacob) = 0 at s = {s:.6}, pose {} (det there {:.3e})",
            fmt_vec(&x, 4),
            robot.kinematics(&x)?.det()
        )?;
    }
    writeln!(
        w,
        "singular force mode at the first crossing (left null vector of Jacob, largest = 1): \
         {}; dominant actuators {first} and {second}",
        fmt_vec(&mode, 3),
    )?;
    writeln!(
        w,
        "max |det| on the {}-point grid: {:.4e}",
        GRID + 1,
        a.max_abs_det()
    )?;
    writeln!(w)?;
    writeln!(w, "## End poses")?;
    writeln!(
        w,
        "| end | det(Jacob) | cond(Jacob) | abs(det) / max abs(det) | l_i range (m) | l_i1 = l_i - {} range (m) | static forces f (N) |",
        setup.upper_length
    )?;
    writeln!(w, "|---|---:|---:|---:|---|---|---|")?;
    for (name, end) in ["x_0", "x_f"].iter().zip(&a.ends) {
        let (lmin, lmax) = range(&end.lengths);
        let (smin, smax) = range(&end.strokes);
        writeln!(
            w,
            "| {name} = {} | {:.4e} | {:.2} | {:.3} | {lmin:.3} .. {lmax:.3} | {smin:.3} .. {smax:.3} | {} |",
            fmt_vec(&end.x, 1),
            end.det,
            end.cond,
            end.det.abs() / a.max_abs_det(),
            fmt_vec(&end.forces, 1)
        )?;
    }
    writeln!(w)?;
    writeln!(
        w,
        "total time {total:.1} s on {} threads",
        rayon::current_num_threads()
    )?;
    Ok((out, spec))
}
