//! `cargo xtask jerk-figure`: `l̈` and the leg forces over time of a bang-bang re-timing
//! beside a jerk-limited one of the same path (two `stewart retime` output directories).

use std::path::Path;

use anyhow::{Context, Result, ensure};

use super::plot::{LegendAt, Panel, Series, render};

/// Columns `t`, `lddot1..6`, `f1..6` of a `trajectory.csv`.
fn read(dir: &Path) -> Result<Vec<[f64; 13]>> {
    let path = dir.join("trajectory.csv");
    let mut r =
        csv::Reader::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
    let head = r.headers()?.clone();
    let mut names = vec!["t".to_string()];
    names.extend((1..=6).map(|i| format!("lddot{i}")));
    names.extend((1..=6).map(|i| format!("f{i}")));
    let idx: Vec<usize> = names
        .iter()
        .map(|n| {
            head.iter()
                .position(|h| h == n)
                .with_context(|| format!("{}: no column `{n}`", path.display()))
        })
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        let mut row = [0.0; 13];
        for (k, &j) in idx.iter().enumerate() {
            row[k] = rec[j]
                .parse()
                .with_context(|| format!("{}: `{}` is not a number", path.display(), &rec[j]))?;
        }
        out.push(row);
    }
    ensure!(out.len() >= 2, "{}: fewer than 2 rows", path.display());
    Ok(out)
}

/// Draw the 2 × 2 figure (rows: `l̈`, `f`; columns: `bang`, `jerk`) to `out`.
pub(crate) fn run(bang: &Path, jerk: &Path, out: &Path) -> Result<()> {
    let (a, b) = (read(bang)?, read(jerk)?);
    let panel = |rows: &[[f64; 13]], what: &str, first: usize, unit: &str, name: &str| {
        let mut p =
            Panel::new(format!("{what}: {name}"), "t (s)", unit).legend(LegendAt::LowerRight);
        // At most ~500 points per series (every k-th row), so the SVG stays small; the
        // bang-bang steps last many rows, so they stay visible.
        let k = rows.len().div_ceil(500).max(1);
        for leg in 0..6 {
            let pts = rows
                .iter()
                .step_by(k)
                .map(|r| (r[0], r[first + leg]))
                .collect();
            p = p.with(Series::line(format!("leg {}", leg + 1), leg, pts));
        }
        p
    };
    let panels = [
        panel(&a, "bang-bang", 1, "lddot (m/s^2)", "leg accelerations"),
        panel(&b, "jerk-limited", 1, "lddot (m/s^2)", "leg accelerations"),
        panel(&a, "bang-bang", 7, "f (N)", "leg forces"),
        panel(&b, "jerk-limited", 7, "f (N)", "leg forces"),
    ];
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    render(
        out,
        "Re-timed time plan: bang-bang optimum vs jerk-limited",
        &panels,
        (2, 2),
        (1400, 900),
    )
}
