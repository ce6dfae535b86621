//! The trajectory CSV format shared by `stewart inverse-dynamics` and `stewart plan`.

use dynamics::nalgebra::Vector6;
use dynamics::{DynamicsError, InverseDynamics, Robot};

/// Input columns, in order: time, pose, pose rates, pose accelerations (SI, radians).
pub const INPUT_COLUMNS: [&str; 19] = [
    "t", "px", "py", "pz", "psi", "theta", "phi", "vpx", "vpy", "vpz", "vpsi", "vtheta", "vphi",
    "apx", "apy", "apz", "apsi", "atheta", "aphi",
];

/// One state of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// Time, s.
    pub t: f64,
    /// Pose `x = [p; ψ θ φ]`.
    pub x: Vector6<f64>,
    /// `ẋ`.
    pub xd: Vector6<f64>,
    /// `ẍ`.
    pub xdd: Vector6<f64>,
}

/// A row together with its inverse dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluatedRow {
    /// The state.
    pub row: TrajectoryRow,
    /// Forces, leg lengths, rates, accelerations and `det(Jacob)`.
    pub id: InverseDynamics,
}

/// Errors reading a trajectory or evaluating it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    /// The CSV could not be read or parsed.
    #[error("trajectory CSV: {0}")]
    Csv(#[from] csv::Error),
    /// The header is not the expected one.
    #[error("trajectory CSV header: {0}")]
    Header(String),
    /// A cell is not a finite number.
    #[error("row {row} (line {line}), column `{column}`: {problem}")]
    Cell {
        /// 1-based data row.
        row: usize,
        /// 1-based line in the file.
        line: usize,
        /// Column name.
        column: String,
        /// What is wrong.
        problem: String,
    },
    /// The file has no data rows.
    #[error("trajectory CSV has no data rows")]
    Empty,
    /// Inverse dynamics failed at a row (singular Jacobian, etc.).
    #[error("row {row} (t = {t} s): {source}")]
    Dynamics {
        /// 1-based data row.
        row: usize,
        /// Its time.
        t: f64,
        /// The failure.
        source: DynamicsError,
    },
}

/// Parse a trajectory CSV with the header [`INPUT_COLUMNS`] (exactly those columns, in that
/// order).
///
/// # Errors
/// [`TrajectoryError`] naming the row and column of the first problem.
pub fn read_trajectory<R: std::io::Read>(reader: R) -> Result<Vec<TrajectoryRow>, TrajectoryError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let header: Vec<String> = rdr.headers()?.iter().map(str::to_string).collect();
    if header != INPUT_COLUMNS {
        let missing: Vec<_> = INPUT_COLUMNS
            .iter()
            .filter(|c| !header.iter().any(|h| h == *c))
            .collect();
        let unknown: Vec<_> = header
            .iter()
            .filter(|h| !INPUT_COLUMNS.contains(&h.as_str()))
            .collect();
        return Err(TrajectoryError::Header(format!(
            "expected `{}`; missing {missing:?}, unknown {unknown:?}{}",
            INPUT_COLUMNS.join(","),
            if missing.is_empty() && unknown.is_empty() {
                " (order differs)"
            } else {
                ""
            }
        )));
    }
    let mut rows = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec?;
        let (row, line) = (k + 1, k + 2);
        let mut v = [0.0f64; 19];
        for (c, cell) in rec.iter().enumerate() {
            let value: f64 = cell.parse().map_err(|e| TrajectoryError::Cell {
                row,
                line,
                column: INPUT_COLUMNS[c].into(),
                problem: format!("`{cell}` is not a number ({e})"),
            })?;
            if !value.is_finite() {
                return Err(TrajectoryError::Cell {
                    row,
                    line,
                    column: INPUT_COLUMNS[c].into(),
                    problem: format!("{value} is not finite"),
                });
            }
            v[c] = value;
        }
        rows.push(TrajectoryRow {
            t: v[0],
            x: Vector6::from_column_slice(&v[1..7]),
            xd: Vector6::from_column_slice(&v[7..13]),
            xdd: Vector6::from_column_slice(&v[13..19]),
        });
    }
    if rows.is_empty() {
        return Err(TrajectoryError::Empty);
    }
    Ok(rows)
}

/// Inverse dynamics of every row.
///
/// # Errors
/// [`TrajectoryError::Dynamics`] naming the first row that fails (e.g. singular).
pub fn evaluate(
    robot: &Robot,
    rows: &[TrajectoryRow],
) -> Result<Vec<EvaluatedRow>, TrajectoryError> {
    rows.iter()
        .enumerate()
        .map(|(k, r)| {
            robot
                .inverse_dynamics(&r.x, &r.xd, &r.xdd)
                .map(|id| EvaluatedRow { row: *r, id })
                .map_err(|source| TrajectoryError::Dynamics {
                    row: k + 1,
                    t: r.t,
                    source,
                })
        })
        .collect()
}

/// Output header: the input columns, then `l1..l6, ldot1..ldot6, lddot1..lddot6,
/// f1..f6, detj`.
pub fn output_header() -> Vec<String> {
    let mut h: Vec<String> = INPUT_COLUMNS.iter().map(|s| s.to_string()).collect();
    for prefix in ["l", "ldot", "lddot", "f"] {
        for i in 1..=6 {
            h.push(format!("{prefix}{i}"));
        }
    }
    h.push("detj".into());
    h
}

/// Render evaluated rows as CSV text with [`output_header`]. Numbers use Rust's shortest
/// round-trip representation, so reading them back gives the same `f64`.
pub fn to_csv(rows: &[EvaluatedRow]) -> String {
    let mut out = output_header().join(",");
    out.push('\n');
    for r in rows {
        let mut cells: Vec<f64> = vec![r.row.t];
        cells.extend(
            r.row
                .x
                .iter()
                .chain(r.row.xd.iter())
                .chain(r.row.xdd.iter()),
        );
        cells.extend(
            r.id.lengths
                .iter()
                .chain(r.id.rates.iter())
                .chain(r.id.accelerations.iter()),
        );
        cells.extend(r.id.forces.iter());
        cells.push(r.id.det_jacobian);
        let line: Vec<String> = cells.iter().map(|v| format!("{v}")).collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}
