//! `data/quality/reference.csv`: the best pseudo-cost found so far per task (and
//! control-point / Simpson variant), so the default-budget table can be measured against
//! it without re-running the 10× budget (`cargo xtask quality --factor 1 --reference
//! FILE`). `--update-reference FILE` lowers a row when a feasible run of this invocation
//! beats it (rows only ever go down) and records the budget, seed and commit that found
//! it.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};

use super::outcome::Run;

/// A group: task, control points, Simpson intervals.
pub(crate) type Key = (String, usize, usize);

/// One row of the reference file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Best {
    pub(crate) cost: f64,
    pub(crate) factor: u32,
    pub(crate) seed: u64,
    pub(crate) commit: String,
}

/// The reference bests by group.
pub(crate) type Reference = BTreeMap<Key, Best>;

const HEADER: [&str; 7] = [
    "task",
    "control_points",
    "simpson_intervals",
    "best_pseudo_cost",
    "budget_factor",
    "seed",
    "commit",
];

/// Read a reference file; a missing file is an empty reference only when `missing_ok`.
pub(crate) fn read(path: &Path, missing_ok: bool) -> Result<Reference> {
    if missing_ok && !path.exists() {
        return Ok(Reference::new());
    }
    let mut r = csv::Reader::from_path(path)
        .with_context(|| format!("reading reference {}", path.display()))?;
    let header: Vec<String> = r.headers()?.iter().map(str::to_string).collect();
    if header != HEADER {
        bail!(
            "reference {}: header must be {}, got {}",
            path.display(),
            HEADER.join(","),
            header.join(",")
        );
    }
    let mut out = Reference::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("reference {} row {}", path.display(), line + 1))?;
        let field = |k: usize| rec.get(k).unwrap_or_default();
        let num = |k: usize| -> Result<f64> {
            field(k).parse().with_context(|| {
                format!(
                    "reference {} row {}: {} is not a number: {:?}",
                    path.display(),
                    line + 1,
                    HEADER[k],
                    field(k)
                )
            })
        };
        let cost = num(3)?;
        if !cost.is_finite() {
            bail!(
                "reference {} row {}: best_pseudo_cost must be finite",
                path.display(),
                line + 1
            );
        }
        out.insert(
            (field(0).to_string(), num(1)? as usize, num(2)? as usize),
            Best {
                cost,
                factor: num(4)? as u32,
                seed: num(5)? as u64,
                commit: field(6).to_string(),
            },
        );
    }
    Ok(out)
}

/// Lower the reference's rows with the feasible runs that beat them; returns how many
/// rows changed or were added.
pub(crate) fn update(reference: &mut Reference, runs: &[Run], commit: &str) -> usize {
    let mut changed = 0;
    for r in runs.iter().filter(|r| r.feasible && r.cost.is_finite()) {
        let key = (r.task.clone(), r.control_points, r.simpson);
        if reference.get(&key).is_none_or(|b| r.cost < b.cost) {
            reference.insert(
                key,
                Best {
                    cost: r.cost,
                    factor: r.factor,
                    seed: r.seed,
                    commit: commit.to_string(),
                },
            );
            changed += 1;
        }
    }
    changed
}

/// The file's text (rows sorted by group; costs in full precision).
pub(crate) fn to_csv(reference: &Reference) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(HEADER)?;
    for ((task, cp, si), b) in reference {
        w.write_record([
            task.clone(),
            cp.to_string(),
            si.to_string(),
            format!("{:e}", b.cost),
            b.factor.to_string(),
            b.seed.to_string(),
            b.commit.clone(),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// `git rev-parse --short HEAD` of the workspace, with `+dirty` for uncommitted changes;
/// `unknown` without git.
pub(crate) fn commit(root: &Path) -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short", "HEAD"]) {
        Some(h) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty { format!("{h}+dirty") } else { h }
        }
        None => "unknown".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(task: &str, seed: u64, cost: f64, feasible: bool) -> Run {
        Run {
            task: task.into(),
            control_points: 8,
            simpson: 8,
            factor: 10,
            seed,
            feasible,
            cost,
            swarm_cost: cost,
            refine_cost: cost,
            wall_s: 1.0,
            refine_wall_s: 0.1,
            time_optimal: false,
            violations: String::new(),
        }
    }

    #[test]
    fn rows_only_go_down_and_round_trip() {
        let mut r = Reference::new();
        let runs = [
            run("a", 1, 5.0, true),
            run("a", 2, 4.0, true),
            run("a", 3, 3.0, false), // infeasible: never a reference
            run("b", 1, 7.0, true),
        ];
        assert_eq!(update(&mut r, &runs, "abc"), 3);
        let a = &r[&("a".to_string(), 8, 8)];
        assert_eq!((a.cost, a.seed, a.commit.as_str()), (4.0, 2, "abc"));
        // A worse run changes nothing, a better one lowers the row.
        assert_eq!(update(&mut r, &[run("a", 4, 4.5, true)], "def"), 0);
        assert_eq!(update(&mut r, &[run("b", 5, 6.5, true)], "def"), 1);
        assert_eq!(r[&("b".to_string(), 8, 8)].cost, 6.5);

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("reference.csv");
        std::fs::write(&path, to_csv(&r).unwrap()).unwrap();
        assert_eq!(read(&path, false).unwrap(), r);
        assert!(read(&dir.path().join("none.csv"), true).unwrap().is_empty());
        assert!(read(&dir.path().join("none.csv"), false).is_err());
        std::fs::write(&path, "task,cost\na,1\n").unwrap();
        let e = read(&path, false).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        std::fs::write(
            &path,
            format!("{}\na,8,8,cheap,10,1,abc\n", HEADER.join(",")),
        )
        .unwrap();
        let e = format!("{:#}", read(&path, false).unwrap_err());
        assert!(e.contains("best_pseudo_cost"), "{e}");
    }
}
