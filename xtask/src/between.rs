//! `cargo xtask between`: the pseudo-cost and the node violations along the straight
//! segment, in decision space, between two plans of one task. A barrier of violations
//! between two optima says that no small-step search links them (docs/log/planner.md,
//! "Archive of the swarm").

use std::path::Path;

use anyhow::{Context, Result, bail};

/// The decision of a plan directory's `summary.json`, read as `stewart retime` reads it
/// ([`planner::retime::PlanSummary`]: the task's control-point count, its fixed ends,
/// then the free points in the task's dimension and a free `t_f`).
fn decision(plan: &Path, problem: &planner::Problem) -> Result<Vec<f64>> {
    let path = plan.join("summary.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let summary = planner::retime::PlanSummary::from_json(problem, &v)
        .with_context(|| format!("{}", path.display()))?;
    Ok(summary.decision)
}

/// Prints `steps + 1` rows `alpha, pseudo_cost, violations by kind` from plan `a`
/// (`alpha = 0`) to plan `b`.
pub(crate) fn run(task: &Path, a: &Path, b: &Path, steps: usize) -> Result<()> {
    if steps == 0 {
        bail!("--steps must be at least 1");
    }
    let problem = planner::load(task).with_context(|| format!("task file {}", task.display()))?;
    let xa = decision(a, &problem)?;
    let xb = decision(b, &problem)?;
    println!("| alpha | pseudo-cost | node violations |");
    println!("|---|---|---|");
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let x: Vec<f64> = xa.iter().zip(&xb).map(|(u, v)| u + t * (v - u)).collect();
        let e = problem.evaluate(&x);
        let violations = serde_json::to_value(e.violations)?;
        let kinds: Vec<String> = violations
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(_, n)| n.as_u64().is_some_and(|n| n > 0))
            .map(|(kind, n)| format!("{kind} {n}"))
            .collect();
        let kinds = if kinds.is_empty() {
            "none".to_string()
        } else {
            kinds.join(", ")
        };
        println!("| {t:.3} | {:.6e} | {kinds} |", e.pseudo_cost);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::workspace_root;

    fn write_plan(dir: &Path, points: &[[f64; 6]], t_f: f64) {
        let v = serde_json::json!({"control_points": points, "t_f": t_f});
        std::fs::write(dir.join("summary.json"), v.to_string()).unwrap();
    }

    #[test]
    fn a_plans_decision_is_its_free_points_in_the_tasks_dimension() {
        let root = workspace_root();
        let task = root.join("data/tasks/force-constant.json");
        let problem = planner::load(&task).unwrap();
        let (s, g) = (
            [1.6, 0.2, 0.6, 0.0, 0.0, 0.0],
            [0.8, 0.1, 0.4, 0.0, 0.0, 0.0],
        );
        let p3 = [1.2, 0.3, 0.9, 0.0, 0.0, 0.0];
        let p4 = [1.0, 0.0, 0.7, 0.0, 0.0, 0.0];
        let dir = tempfile::tempdir().unwrap();
        write_plan(dir.path(), &[s, s, s, p3, p4, g, g, g], 20.0);
        // Constant orientation, fixed time: x, y, z of the two free points only.
        assert_eq!(
            decision(dir.path(), &problem).unwrap(),
            vec![1.2, 0.3, 0.9, 1.0, 0.0, 0.7]
        );
        assert!(run(&task, dir.path(), dir.path(), 2).is_ok());
        assert!(run(&task, dir.path(), dir.path(), 0).is_err());
        // A plan of another shape is refused, naming the file.
        write_plan(dir.path(), &[s, s, s, p3, g, g, g], 20.0);
        let e = format!("{:#}", decision(dir.path(), &problem).unwrap_err());
        assert!(
            e.contains("summary.json") && e.contains("has 7 points"),
            "{e}"
        );
    }
}
