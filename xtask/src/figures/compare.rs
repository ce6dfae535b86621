//! What the chapter reports (its Figs. 3–9, as listed in the reading guide) beside what our
//! plans give, for `comparison.csv` and the table of `docs/reproduction.md`.
//!
//! Every "ours" value is computed here from the plans' dense samples
//! (`resolution.check_samples`) and summaries; nothing is typed in by hand except the
//! chapter's own statements.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use planner::trajectory::EvaluatedRow;

use super::charts::mu_of;
use super::common::Run;
use super::straight::StraightPath;
use super::table::Line;

/// One comparison line.
#[derive(Debug, Clone)]
pub(super) struct Item {
    /// The chapter's figure.
    pub(super) figure: &'static str,
    /// What is compared.
    pub(super) quantity: String,
    /// What the chapter reports.
    pub(super) chapter: String,
    /// What we get.
    pub(super) ours: String,
}

fn item(figure: &'static str, quantity: &str, chapter: &str, ours: String) -> Item {
    Item {
        figure,
        quantity: quantity.into(),
        chapter: chapter.into(),
        ours,
    }
}

/// `(value, t)` of the largest `|f_leg|`.
fn peak_force(rows: &[EvaluatedRow], leg: usize) -> (f64, f64) {
    rows.iter()
        .map(|r| (r.id.forces[leg].abs(), r.row.t))
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// `(value, t)` of the smallest interior local minimum of `|det|` (ends excluded).
fn interior_det_minimum(rows: &[EvaluatedRow]) -> Option<(f64, f64)> {
    let d: Vec<f64> = rows.iter().map(|r| r.id.det_jacobian.abs()).collect();
    (1..d.len().saturating_sub(1))
        .filter(|&k| d[k] <= d[k - 1] && d[k] <= d[k + 1])
        .map(|k| (d[k], rows[k].row.t))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Mean leg length over samples and legs, m.
fn mean_length(rows: &[EvaluatedRow]) -> f64 {
    let sum: f64 = rows.iter().map(|r| r.id.lengths.sum()).sum();
    sum / (6 * rows.len()).max(1) as f64
}

/// The chapter's `t_f` for a plan of Fig. 9.
fn chapter_tf(name: &str) -> Option<&'static str> {
    match name {
        "energy" => Some("20.01 s"),
        "mixed-0.3" => Some("7.758 s"),
        "mixed-0.6" => Some("6.083 s"),
        "mixed-0.8" => Some("6.075 s"),
        "time" => Some("5.85 s"),
        _ => None,
    }
}

/// The constant-orientation optimum re-evaluated with the exact universal-joint leg spin
/// (the robot file neglects it, as the chapter's Eq. 7 does): the largest `|f_i|` with
/// either model, and how close each leg comes to vertical (the first axis of its
/// universal joint, where the spin is singular).
fn leg_spin_check(r: &Run) -> Result<String> {
    use dynamics::LegSpin;
    let robot = r.problem.robot();
    let exact = planner::Problem::new(
        r.problem.task().clone(),
        robot.clone().with_leg_spin(LegSpin::UniversalJoint),
    )?;
    let n = r.problem.task().resolution.check_samples;
    let (rows, failed) = planner::sample(&exact, &r.plan.decision, n);
    let check = planner::check(&exact, &rows, failed);
    let (mut closest, mut leg, mut at) = (f64::INFINITY, 0, 0.0);
    for row in &r.plan.rows {
        let kin = robot.kinematics(&row.row.x)?;
        for (i, g) in kin.legs.iter().enumerate() {
            let angle = g.unit.z.abs().min(1.0).acos().to_degrees();
            if angle < closest {
                (closest, leg, at) = (angle, i + 1, row.row.t);
            }
        }
    }
    let m = check.max_force;
    let n0 = r.summary.check.max_force;
    Ok(format!(
        "{:?} in the robot file: max |f_i| {:.0} N (leg {}, t = {:.2} s); exact U-joint spin: \
         {:.0} N (leg {}, t = {:.2} s), {} singular samples, feasible {}; \
         closest leg to vertical: leg {leg}, {closest:.2}° at t = {at:.2} s",
        robot.leg_spin(),
        n0.value,
        n0.leg,
        n0.t,
        m.value,
        m.leg,
        m.t,
        check.singular_samples,
        yes(check.feasible)
    ))
}

/// The comparison; `spread` holds the `--seeds` reruns, if any.
pub(super) fn items(sp: &StraightPath, runs: &[Run], spread: &[Line]) -> Result<Vec<Item>> {
    let mut v = Vec::new();
    v.push(item(
        "3",
        "det(Jacob) along the straight constant-orientation path",
        "reaches zero (the path crosses a singularity)",
        format!(
            "changes sign {} times, at s = {}",
            sp.crossings.len(),
            sp.crossings
                .iter()
                .map(|s| format!("{s:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ));
    let (c, w) = (&runs[0], &runs[1]);
    v.push(item(
        "4",
        "minimum-force paths, t_f = 20 s, constant vs varied orientation",
        "differ",
        format!(
            "differ (Fig. 4); feasible: {} / {}",
            yes(c.summary.feasible),
            yes(w.summary.feasible)
        ),
    ));
    for r in [c, w] {
        let m = r.summary.check.min_abs_det;
        v.push(item(
            "6",
            &format!("det(Jacob) along the {} path", r.label),
            "never reaches zero",
            format!(
                "{} sign changes; min |det| = {:.3e} m³ at t = {:.2} s (det at start {:.3e})",
                r.summary.check.det_sign_changes, m.value, m.t, r.summary.check.det_start
            ),
        ));
    }
    let (rc, rw) = (&c.plan.rows, &w.plan.rows);
    if rc.len() == rw.len() && rc.iter().zip(rw).all(|(a, b)| a.row.t == b.row.t) {
        let ratio: Vec<(f64, f64)> = rc
            .iter()
            .zip(rw)
            .map(|(a, b)| (a.id.det_jacobian.abs() / b.id.det_jacobian.abs(), a.row.t))
            .collect();
        let max =
            ratio.iter().copied().fold(
                (f64::NEG_INFINITY, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        let min = ratio
            .iter()
            .copied()
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
        let geo = (ratio.iter().map(|r| r.0.ln()).sum::<f64>() / ratio.len() as f64).exp();
        v.push(item(
            "6",
            "|det| constant / |det| varied at the same t",
            "about one order of magnitude apart",
            format!(
                "ratio {:.2} (t = {:.2} s) to {:.2} (t = {:.2} s), geometric mean {:.2}; ratio of the minima {:.2}",
                min.0,
                min.1,
                max.0,
                max.1,
                geo,
                c.summary.check.min_abs_det.value / w.summary.check.min_abs_det.value
            ),
        ));
    }
    let peaks: Vec<String> = (0..6)
        .map(|i| {
            let (f, t) = peak_force(rc, i);
            format!("f{}: {:.0} N at {:.2} s", i + 1, f, t)
        })
        .collect();
    let dip = interior_det_minimum(rc)
        .map(|(d, t)| format!("; interior minimum of |det| {d:.3e} m³ at t = {t:.2} s"))
        .unwrap_or_default();
    v.push(item(
        "7a",
        "largest |f_i| on the constant-orientation path (time)",
        "actuators 2 and 3 peak near t = 6 s",
        format!("{}{dip}", peaks.join(", ")),
    ));
    v.push(item(
        "7",
        "forces, constant → varied orientation",
        "varying the orientation lowers the forces",
        format!(
            "∫Σ|f_i| dt {:.0} → {:.0} N·s; max |f_i| {:.0} → {:.0} N",
            c.summary.cost.force_integral_ns,
            w.summary.cost.force_integral_ns,
            c.summary.check.max_force.value,
            w.summary.check.max_force.value
        ),
    ));
    v.push(item(
        "8",
        "leg lengths, constant → varied orientation",
        "varying the orientation needs longer legs",
        format!(
            "max l_i {:.3} → {:.3} m (at t = {:.2} / {:.2} s); max per leg [{}] → [{}] m; mean l_i {:.3} → {:.3} m; min l_i {:.3} → {:.3} m",
            c.summary.check.max_length.value,
            w.summary.check.max_length.value,
            c.summary.check.max_length.t,
            w.summary.check.max_length.t,
            per_leg_max(&c.summary),
            per_leg_max(&w.summary),
            mean_length(rc),
            mean_length(rw),
            c.summary.check.min_length.value,
            w.summary.check.min_length.value
        ),
    ));
    for r in &runs[2..] {
        let Some(chapter) = chapter_tf(r.name) else {
            continue;
        };
        let mut ours = format!(
            "{:.3} s (seed {}, {})",
            r.summary.t_f,
            r.summary.seed,
            if r.summary.feasible {
                "feasible"
            } else {
                "NOT feasible"
            }
        );
        let group: Vec<&Line> = spread.iter().filter(|l| l.plan == r.name).collect();
        if !group.is_empty() {
            let feasible: Vec<f64> = group.iter().filter(|l| l.feasible).map(|l| l.t_f).collect();
            let (lo, hi) = feasible
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                    (a.min(t), b.max(t))
                });
            let seeds = group.iter().map(|l| l.seed).collect::<Vec<_>>();
            let _ = write!(
                ours,
                "; seeds {}–{}: {} feasible, t_f {:.3}–{:.3} s",
                seeds.first().copied().unwrap_or(0),
                seeds.last().copied().unwrap_or(0),
                feasible.len(),
                lo,
                hi
            );
        }
        v.push(item("9", &format!("t_f, μ = {}", mu_of(r)), chapter, ours));
    }
    let trend: Vec<String> = runs[2..]
        .iter()
        .map(|r| {
            format!(
                "μ = {}: t_f {:.2} s, E_act {:.0} J, mean Σ|f_i| {:.0} N, max |f_i| {:.0} N",
                mu_of(r),
                r.summary.t_f,
                r.summary.cost.actuator_energy_j,
                r.summary.cost.force_integral_ns / r.summary.t_f,
                r.summary.check.max_force.value
            )
        })
        .collect();
    v.push(item(
        "9",
        "energy and forces against speed",
        "the faster paths cost more energy and larger forces",
        trend.join("; "),
    ));
    let literal: Vec<f64> = runs
        .iter()
        .map(|r| r.summary.cost.literal_energy_j)
        .collect();
    let (lo, hi) = literal
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &e| {
            (a.min(e), b.max(e))
        });
    let robot = c.problem.robot();
    let task = c.problem.task();
    let dv =
        robot.potential_energy(&task.goal.into())? - robot.potential_energy(&task.start.into())?;
    v.push(item(
        "9",
        "Eq. 20 taken literally, ∫fᵀl̇ dt, over all seven plans",
        "(the chapter's energy cost)",
        format!(
            "{lo:.2} to {hi:.2} J for every plan; V(x_f) − V(x_0) = {dv:.2} J (actuator energy ∫Σ|f_i l̇_i| dt is used instead)"
        ),
    ));
    v.push(item(
        "–",
        "leg-spin model on the constant-orientation optimum",
        "no spin about the leg axes (Eq. 7)",
        leg_spin_check(c)?,
    ));
    Ok(v)
}

fn per_leg_max(s: &planner::Summary) -> String {
    s.check
        .length_range_per_leg
        .iter()
        .map(|r| format!("{:.2}", r[1]))
        .collect::<Vec<_>>()
        .join(", ")
}

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "NO" }
}

/// Write `comparison.csv`.
pub(super) fn write(path: &Path, items: &[Item]) -> Result<()> {
    let write = || -> Result<()> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(["figure", "quantity", "chapter", "ours"])?;
        for i in items {
            w.write_record([i.figure, &i.quantity, &i.chapter, &i.ours])?;
        }
        w.flush()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}

/// The comparison as a Markdown table.
pub(super) fn markdown(items: &[Item]) -> String {
    let mut s = String::from("| Fig. | quantity | chapter | ours |\n|---|---|---|---|\n");
    // `|` inside a cell (|det|, |f_i|) would end it.
    let cell = |t: &str| t.replace('|', "\\|");
    for i in items {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            i.figure,
            cell(&i.quantity),
            cell(&i.chapter),
            cell(&i.ours)
        );
    }
    s
}
