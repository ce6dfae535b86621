//! The CSV files behind the figures: which column of a sampled trajectory goes where.

use std::path::Path;

use anyhow::{Context, Result};
use planner::trajectory::EvaluatedRow;

/// A column of a sampled trajectory.
#[derive(Debug, Clone, Copy)]
pub(super) enum Col {
    T,
    P(usize),
    Angle(usize),
    L(usize),
    F(usize),
    Det,
}

impl Col {
    pub(super) fn name(self) -> String {
        match self {
            Col::T => "t_s".into(),
            Col::P(i) => format!("p{}_m", ["x", "y", "z"][i]),
            Col::Angle(i) => format!("{}_rad", ["psi", "theta", "phi"][i]),
            Col::L(i) => format!("l{}_m", i + 1),
            Col::F(i) => format!("f{}_N", i + 1),
            Col::Det => "det_jacob_m3".into(),
        }
    }

    pub(super) fn of(self, r: &EvaluatedRow) -> f64 {
        match self {
            Col::T => r.row.t,
            Col::P(i) => r.row.x[i],
            Col::Angle(i) => r.row.x[3 + i],
            Col::L(i) => r.id.lengths[i],
            Col::F(i) => r.id.forces[i],
            Col::Det => r.id.det_jacobian,
        }
    }
}

pub(super) const POSITION: [Col; 4] = [Col::T, Col::P(0), Col::P(1), Col::P(2)];

pub(super) fn series(rows: &[EvaluatedRow], x: Col, y: Col) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (x.of(r), y.of(r))).collect()
}

pub(super) fn write_csv(
    path: &Path,
    header: &[&str],
    rows: impl Iterator<Item = Vec<f64>>,
) -> Result<()> {
    let write = || -> Result<()> {
        let mut w = csv::Writer::from_path(path)?;
        w.write_record(header)?;
        for r in rows {
            w.write_record(r.iter().map(f64::to_string))?;
        }
        w.flush()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}

/// One CSV for several paths: leading text columns per path (`lead`), then `cols`.
pub(super) fn write_paths_csv(
    path: &Path,
    lead: &[&str],
    paths: &[(Vec<String>, &[EvaluatedRow])],
    cols: &[Col],
) -> Result<()> {
    let write = || -> Result<()> {
        let mut w = csv::Writer::from_path(path)?;
        let header: Vec<String> = lead
            .iter()
            .map(|s| s.to_string())
            .chain(cols.iter().map(|c| c.name()))
            .collect();
        w.write_record(&header)?;
        for (fields, rows) in paths {
            for r in rows.iter() {
                w.write_record(
                    fields
                        .iter()
                        .cloned()
                        .chain(cols.iter().map(|c| c.of(r).to_string())),
                )?;
            }
        }
        w.flush()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write {}", path.display()))
}

pub(super) fn single_csv(path: &Path, rows: &[EvaluatedRow], cols: &[Col]) -> Result<()> {
    let header: Vec<String> = cols.iter().map(|c| c.name()).collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(
        path,
        &header,
        rows.iter().map(|r| cols.iter().map(|c| c.of(r)).collect()),
    )
}

// ---------------------------------------------------------------------------------------
// Figs. 4–9.
