//! `summary.csv`, the printed table and the seed spread (`--seeds N`, `seeds.csv`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use planner::Summary;

use super::common::{PLANS, load};

/// One line of `summary.csv` / `seeds.csv`.
#[derive(Debug, Clone)]
pub(super) struct Line {
    pub(super) plan: String,
    pub(super) seed: u64,
    pub(super) feasible: bool,
    pub(super) cost_kind: String,
    pub(super) cost: f64,
    pub(super) unit: &'static str,
    pub(super) penalty: f64,
    /// `λ` of the mixed cost, J/s.
    pub(super) lambda: Option<f64>,
    pub(super) t_f: f64,
    pub(super) force_integral: f64,
    pub(super) actuator_energy: f64,
    pub(super) literal_energy: f64,
    pub(super) max_f: planner::Extreme,
    pub(super) min_det: planner::Extreme,
    pub(super) sign_changes: usize,
    pub(super) min_length: f64,
    pub(super) max_length: f64,
    pub(super) iterations: usize,
    pub(super) evaluations: u64,
    pub(super) stop: String,
    pub(super) wall_s: f64,
    pub(super) violations: String,
}

impl Line {
    pub(super) fn of(plan: &str, s: &Summary) -> Self {
        let unit = match s.cost.kind.as_str() {
            "force" => "N·s",
            "time" => "s",
            _ => "J",
        };
        Line {
            plan: plan.into(),
            seed: s.seed,
            feasible: s.feasible,
            cost_kind: s.cost.kind.clone(),
            cost: s.cost.value,
            unit,
            penalty: s.cost.penalty,
            lambda: s.cost.lambda,
            t_f: s.t_f,
            force_integral: s.cost.force_integral_ns,
            actuator_energy: s.cost.actuator_energy_j,
            literal_energy: s.cost.literal_energy_j,
            max_f: s.check.max_force,
            min_det: s.check.min_abs_det,
            sign_changes: s.check.det_sign_changes,
            min_length: s.check.min_length.value,
            max_length: s.check.max_length.value,
            iterations: s.optimizer.iterations,
            evaluations: s.optimizer.evaluations,
            stop: format!("{:?}", s.optimizer.stop_reason),
            wall_s: s.optimizer.wall_time_s,
            violations: s.violations.join("; "),
        }
    }
}

pub(super) const SUMMARY_HEADER: [&str; 25] = [
    "plan",
    "seed",
    "feasible",
    "cost_kind",
    "cost",
    "cost_unit",
    "penalty",
    "lambda_J_per_s",
    "t_f_s",
    "force_integral_Ns",
    "actuator_energy_J",
    "literal_energy_J",
    "max_abs_f_N",
    "max_abs_f_leg",
    "max_abs_f_t_s",
    "min_abs_det_m3",
    "min_abs_det_t_s",
    "det_sign_changes",
    "min_length_m",
    "max_length_m",
    "iterations",
    "evaluations",
    "stop_reason",
    "wall_time_s",
    "violations",
];

pub(super) fn write_summary(path: &Path, lines: &[Line]) -> Result<()> {
    let write = || -> Result<()> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(SUMMARY_HEADER)?;
        for l in lines {
            w.write_record([
                l.plan.clone(),
                l.seed.to_string(),
                l.feasible.to_string(),
                l.cost_kind.clone(),
                l.cost.to_string(),
                l.unit.to_string(),
                l.penalty.to_string(),
                l.lambda.map(|v| v.to_string()).unwrap_or_default(),
                l.t_f.to_string(),
                l.force_integral.to_string(),
                l.actuator_energy.to_string(),
                l.literal_energy.to_string(),
                l.max_f.value.to_string(),
                l.max_f.leg.to_string(),
                l.max_f.t.to_string(),
                l.min_det.value.to_string(),
                l.min_det.t.to_string(),
                l.sign_changes.to_string(),
                l.min_length.to_string(),
                l.max_length.to_string(),
                l.iterations.to_string(),
                l.evaluations.to_string(),
                l.stop.clone(),
                format!("{:.3}", l.wall_s),
                l.violations.clone(),
            ])?;
        }
        w.flush()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}

/// Short number: up to four significant decimals, no trailing zeros.
pub(super) fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        return format!("{v:.3e}");
    }
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

pub(super) fn table(lines: &[Line]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<15} {:>4} {:>8} {:>14} {:>8} {:>11} {:>11} {:>12} {:>5} {:>7}",
        "plan",
        "seed",
        "feasible",
        "cost",
        "t_f (s)",
        "max|f| (N)",
        "min|det|",
        "E_act (J)",
        "iter",
        "wall(s)"
    );
    for l in lines {
        let _ = writeln!(
            s,
            "{:<15} {:>4} {:>8} {:>14} {:>8.3} {:>11.1} {:>11.3e} {:>12.1} {:>5} {:>7.2}",
            l.plan,
            l.seed,
            if l.feasible { "yes" } else { "NO" },
            format!("{} {}", fmt_cost(l.cost), l.unit),
            l.t_f,
            l.max_f.value,
            l.min_det.value,
            l.actuator_energy,
            l.iterations,
            l.wall_s
        );
    }
    s
}

pub(super) fn spread(root: &Path, quick: bool, seeds: u64) -> Result<Vec<Line>> {
    let mut lines = Vec::new();
    for (name, _) in PLANS {
        for seed in 1..=seeds {
            let problem = load(root, name, quick, Some(seed))?;
            eprintln!("planning {name} with seed {seed}");
            let plan = planner::plan(&problem, |_: &planner::Progress| {})
                .with_context(|| format!("planning {name} with seed {seed}"))?;
            lines.push(Line::of(name, &plan.summary(&problem)));
        }
    }
    Ok(lines)
}

pub(super) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Cost with a precision that suits its size.
pub(super) fn fmt_cost(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.4}")
    }
}

/// Min / median / max of `t_f` and cost over the feasible seeds of each plan.
pub(super) fn spread_table(lines: &[Line]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "spread over seeds (t_f and cost over the feasible seeds only):\n{:<15} {:>8} {:>26} {:>34}",
        "plan", "feasible", "t_f (s) min / median / max", "cost min / median / max"
    );
    for (name, _) in PLANS {
        let group: Vec<&Line> = lines.iter().filter(|l| l.plan == name).collect();
        let ok: Vec<&&Line> = group.iter().filter(|l| l.feasible).collect();
        if ok.is_empty() {
            let _ = writeln!(s, "{name:<15} {:>8}", format!("0/{}", group.len()));
            continue;
        }
        let mut tf: Vec<f64> = ok.iter().map(|l| l.t_f).collect();
        let mut cost: Vec<f64> = ok.iter().map(|l| l.cost).collect();
        let med_tf = median(&mut tf);
        let med_cost = median(&mut cost);
        let _ = writeln!(
            s,
            "{:<15} {:>8} {:>26} {:>34}",
            name,
            format!("{}/{}", ok.len(), group.len()),
            format!("{:.3} / {:.3} / {:.3}", tf[0], med_tf, tf[tf.len() - 1]),
            format!(
                "{} / {} / {} {}",
                fmt_cost(cost[0]),
                fmt_cost(med_cost),
                fmt_cost(cost[cost.len() - 1]),
                ok[0].unit
            ),
        );
    }
    s
}
