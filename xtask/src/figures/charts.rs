//! Figs. 4–9 and the convergence plot: which series of which plans go in which panel.

use std::path::Path;

use anyhow::{Context, Result};
use planner::CostSpec;
use planner::trajectory::EvaluatedRow;

use super::columns::{Col, POSITION, series, single_csv, write_paths_csv};
use super::common::Run;
use super::plot::{LegendAt, Panel, Series, render};
use super::straight::StraightPath;
use super::table::fmt_num;

/// Top (x–y) and side (x–z) views of some paths, with the straight path and the ends;
/// `legend = false` leaves the legend to another panel.
pub(super) fn path_views(
    paths: &[(String, &[EvaluatedRow])],
    sp: &StraightPath,
    legend: bool,
) -> [Panel; 2] {
    let label = |s: &str| if legend { s.to_string() } else { String::new() };
    let views = [
        ("(a) top view", 1, "py (m)"),
        ("(b) side view", 2, "pz (m)"),
    ];
    views.map(|(caption, axis, y_label)| {
        let mut panel = Panel::new(caption, "px (m)", y_label);
        for (k, (name, rows)) in paths.iter().enumerate() {
            panel = panel.with(Series::line(
                label(name),
                k,
                series(rows, Col::P(0), Col::P(axis)),
            ));
        }
        panel
            .with(Series::reference(
                label("straight path"),
                vec![(sp.x0[0], sp.x0[axis]), (sp.xf[0], sp.xf[axis])],
            ))
            .with(Series::markers(
                label("x_0 (right), x_f (left)"),
                vec![(sp.x0[0], sp.x0[axis]), (sp.xf[0], sp.xf[axis])],
            ))
            .legend(LegendAt::LowerRight)
    })
}

pub(super) fn fig4(out: &Path, constant: &Run, varied: &Run, sp: &StraightPath) -> Result<()> {
    let paths: Vec<(String, &[EvaluatedRow])> = [constant, varied]
        .iter()
        .map(|r| (r.label.to_string(), r.rows.as_slice()))
        .collect();
    let lead: Vec<(Vec<String>, &[EvaluatedRow])> = [constant, varied]
        .iter()
        .map(|r| (vec![r.name.to_string()], r.rows.as_slice()))
        .collect();
    write_paths_csv(&out.join("fig4.csv"), &["plan"], &lead, &POSITION)?;
    render(
        &out.join("fig4.svg"),
        &format!(
            "Fig. 4 — minimum-force paths, t_f = {} s: constant vs varied orientation",
            fmt_num(constant.summary.t_f)
        ),
        &path_views(&paths, sp, true),
        (1, 2),
        (1300, 560),
    )
}

pub(super) fn fig5(out: &Path, varied: &Run) -> Result<()> {
    let cols = [Col::T, Col::Angle(0), Col::Angle(1), Col::Angle(2)];
    single_csv(&out.join("fig5.csv"), &varied.rows, &cols)?;
    let mut panel = Panel::new(
        format!("{} plan", varied.name),
        "t (s)",
        "Euler angle (rad)",
    );
    for (k, name) in [
        "ψ (psi, about z)",
        "θ (theta, about y')",
        "φ (phi, about x'')",
    ]
    .iter()
    .enumerate()
    {
        panel = panel.with(Series::line(
            *name,
            k,
            series(&varied.rows, Col::T, Col::Angle(k)),
        ));
    }
    render(
        &out.join("fig5.svg"),
        "Fig. 5 — orientation along the minimum-force varied-orientation path",
        &[panel],
        (1, 1),
        (1000, 600),
    )
}

pub(super) fn fig6(out: &Path, constant: &Run, varied: &Run) -> Result<()> {
    let lead: Vec<(Vec<String>, &[EvaluatedRow])> = [constant, varied]
        .iter()
        .map(|r| (vec![r.name.to_string()], r.rows.as_slice()))
        .collect();
    write_paths_csv(&out.join("fig6.csv"), &["plan"], &lead, &[Col::T, Col::Det])?;
    let sign = |r: &Run| {
        let pos = r.rows.iter().all(|x| x.id.det_jacobian > 0.0);
        let neg = r.rows.iter().all(|x| x.id.det_jacobian < 0.0);
        match (pos, neg) {
            (true, _) => "det > 0 throughout",
            (_, true) => "det < 0 throughout",
            _ => "det CHANGES SIGN",
        }
    };
    let mut panel = Panel::new(
        "|det(Jacob)| on a log scale; ".to_string()
            + &format!(
                "{}: {}, {}: {}",
                constant.label,
                sign(constant),
                varied.label,
                sign(varied)
            ),
        "t (s)",
        "|det(Jacob)| (m³)",
    )
    .log_y()
    .legend(LegendAt::LowerRight);
    for (k, r) in [constant, varied].iter().enumerate() {
        let min = r.summary.check.min_abs_det;
        panel = panel.with(Series::line(
            format!("{} (min {:.2e} at t = {:.1} s)", r.label, min.value, min.t),
            k,
            r.rows
                .iter()
                .map(|x| (x.row.t, x.id.det_jacobian.abs()))
                .collect(),
        ));
    }
    render(
        &out.join("fig6.svg"),
        "Fig. 6 — det(Jacob) along the minimum-force paths",
        &[panel],
        (1, 1),
        (1000, 600),
    )
}

pub(super) fn fig7(out: &Path, stem: &str, r: &Run) -> Result<()> {
    let cols: Vec<Col> = std::iter::once(Col::T).chain((0..6).map(Col::F)).collect();
    single_csv(&out.join(format!("{stem}.csv")), &r.rows, &cols)?;
    let m = r.summary.check.max_force;
    let mut panel = Panel::new(
        format!(
            "{} plan: max |f| = {:.0} N (actuator {}, t = {:.1} s); f_max = {} N",
            r.name,
            m.value,
            m.leg,
            m.t,
            fmt_num(r.problem.task().limits.f_max)
        ),
        "t (s)",
        "actuator force f_i (N)",
    );
    for i in 0..6 {
        panel = panel.with(Series::line(
            format!("f{}", i + 1),
            i,
            series(&r.rows, Col::T, Col::F(i)),
        ));
    }
    render(
        &out.join(format!("{stem}.svg")),
        &format!(
            "Fig. 7{} — actuator forces, minimum force, {}",
            &stem[4..],
            r.label
        ),
        &[panel],
        (1, 1),
        (1000, 600),
    )
}

pub(super) fn fig8(out: &Path, stem: &str, r: &Run) -> Result<()> {
    let cols: Vec<Col> = std::iter::once(Col::T).chain((0..6).map(Col::L)).collect();
    single_csv(&out.join(format!("{stem}.csv")), &r.rows, &cols)?;
    let c = &r.summary.check;
    let lim = r.problem.task().limits;
    let mut panel = Panel::new(
        format!(
            "{} plan: {} {:.3}–{:.3} m, limits {}–{} m",
            r.name,
            match lim.length_applies_to {
                planner::LengthMeasure::Leg => "whole legs l_i",
                planner::LengthMeasure::Stroke => "strokes l_i1",
            },
            c.min_length.value,
            c.max_length.value,
            fmt_num(lim.l_min),
            fmt_num(lim.l_max)
        ),
        "t (s)",
        "leg length l_i (m)",
    );
    for i in 0..6 {
        panel = panel.with(Series::line(
            format!("l{}", i + 1),
            i,
            series(&r.rows, Col::T, Col::L(i)),
        ));
    }
    render(
        &out.join(format!("{stem}.svg")),
        &format!(
            "Fig. 8{} — leg lengths, minimum force, {}",
            &stem[4..],
            r.label
        ),
        &[panel],
        (1, 1),
        (1000, 600),
    )
}

pub(super) fn mu_of(r: &Run) -> f64 {
    match r.problem.task().cost {
        CostSpec::Energy => 0.0,
        CostSpec::Time => 1.0,
        CostSpec::Mixed { mu, .. } => mu,
        CostSpec::Force => f64::NAN,
    }
}

pub(super) fn fig9(out: &Path, runs: &[Run], sp: &StraightPath) -> Result<()> {
    let labelled: Vec<(String, &[EvaluatedRow])> = runs
        .iter()
        .map(|r| {
            (
                format!("{}, t_f = {:.3} s", r.label, r.summary.t_f),
                r.rows.as_slice(),
            )
        })
        .collect();
    let lead: Vec<(Vec<String>, &[EvaluatedRow])> = runs
        .iter()
        .map(|r| {
            (
                vec![
                    r.name.to_string(),
                    mu_of(r).to_string(),
                    r.summary.t_f.to_string(),
                ],
                r.rows.as_slice(),
            )
        })
        .collect();
    write_paths_csv(
        &out.join("fig9.csv"),
        &["plan", "mu", "t_f_s"],
        &lead,
        &POSITION,
    )?;
    let [top, side] = path_views(&labelled, sp, false);
    let mut timed = Panel::new(
        "(c) px against time (top and side views: dashed = straight path, dots = ends)",
        "t (s)",
        "px (m)",
    );
    for (k, (label, rows)) in labelled.iter().enumerate() {
        timed = timed.with(Series::line(
            label.clone(),
            k,
            series(rows, Col::T, Col::P(0)),
        ));
    }
    render(
        &out.join("fig9.svg"),
        "Fig. 9 — paths for the mixed cost μ·λ·t_f + (1 − μ)·E, from μ = 0 (energy) to μ = 1 (time)",
        &[top, side, timed],
        (1, 3),
        (1800, 560),
    )
}

/// `(iteration, best)` at the iterations where the best changes, and the ends: the same
/// line as every point, in far fewer SVG coordinates.
pub(super) fn steps(history: &[f64]) -> Vec<(f64, f64)> {
    let n = history.len();
    (0..n)
        .filter(|&k| {
            k == 0 || k + 1 == n || history[k] != history[k - 1] || history[k + 1] != history[k]
        })
        .map(|k| (k as f64, history[k]))
        .collect()
}

pub(super) fn cost_unit(cost: &CostSpec) -> &'static str {
    match cost {
        CostSpec::Force => "N·s",
        CostSpec::Time => "s",
        CostSpec::Energy | CostSpec::Mixed { .. } => "J",
    }
}

pub(super) fn convergence(out: &Path, runs: &[Run]) -> Result<()> {
    let write = || -> Result<()> {
        let path = out.join("convergence.csv");
        let mut w = csv::Writer::from_path(&path)?;
        w.write_record(["plan", "iteration", "best_pseudo_cost", "unit"])?;
        for r in runs {
            let unit = cost_unit(&r.problem.task().cost);
            for (k, c) in r.plan.history.iter().enumerate() {
                w.write_record([r.name, &k.to_string(), &c.to_string(), unit])?;
            }
        }
        w.flush()?;
        Ok(())
    };
    write().context("cannot write convergence.csv")?;
    // Panels by cost unit: force (N·s), energy and mixed (J), time (s).
    let group = |c: &CostSpec| match c {
        CostSpec::Force => 0,
        CostSpec::Energy | CostSpec::Mixed { .. } => 1,
        CostSpec::Time => 2,
    };
    let groups = [
        ("(a) minimum force", "best pseudo-cost (N·s)"),
        ("(b) energy and mixed", "best pseudo-cost (J)"),
        ("(c) minimum time", "best pseudo-cost (s)"),
    ];
    let panels: Vec<Panel> = groups
        .iter()
        .enumerate()
        .map(|(g, (caption, y_label))| {
            let mut p = Panel::new(*caption, "iteration (0 = initial swarm)", *y_label).log_y();
            for (k, r) in runs
                .iter()
                .filter(|r| group(&r.problem.task().cost) == g)
                .enumerate()
            {
                p = p.with(Series::line(
                    format!(
                        "{} ({})",
                        r.name,
                        fmt_num(r.plan.history.last().copied().unwrap_or(f64::NAN))
                    ),
                    k,
                    steps(&r.plan.history),
                ));
            }
            p
        })
        .collect();
    render(
        &out.join("convergence.svg"),
        "Convergence — best pseudo-cost (cost + penalties of Eq. 31) per PSO iteration",
        &panels,
        (1, 3),
        (1800, 560),
    )
}

// ---------------------------------------------------------------------------------------
// Summary and spread over seeds.
