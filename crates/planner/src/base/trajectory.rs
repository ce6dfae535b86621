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
    /// Writing the output failed.
    #[error("writing the output: {0}")]
    Output(#[source] std::io::Error),
    /// The file has no data rows.
    #[error("trajectory CSV has no data rows")]
    Empty,
    /// The last line lacks its newline: the file may have been cut (every writer of this
    /// format ends each line with one).
    #[error("its last line (row {row}) has no newline: the file is possibly truncated")]
    PossiblyTruncated {
        /// 1-based data row of the last line.
        row: usize,
    },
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

/// Parse a trajectory CSV holding the columns [`INPUT_COLUMNS`] (found by name, in any
/// order; other columns, such as the outputs of [`output_header`], are ignored). Reads
/// everything into memory; [`TrajectoryReader`] reads one row at a time.
///
/// # Errors
/// [`TrajectoryError`] naming the row and column of the first problem.
pub fn read_trajectory<R: std::io::Read>(reader: R) -> Result<Vec<TrajectoryRow>, TrajectoryError> {
    let rows = TrajectoryReader::new(reader)?.collect::<Result<Vec<_>, _>>()?;
    if rows.is_empty() {
        return Err(TrajectoryError::Empty);
    }
    Ok(rows)
}

/// Reads a trajectory CSV one row at a time (constant memory): an iterator of rows.
/// Columns are found by name as in [`read_trajectory`]; a UTF-8 byte-order mark is
/// skipped. It does not report an empty file: count the rows. A file whose last line
/// lacks its newline ends with [`TrajectoryError::PossiblyTruncated`] after its rows.
#[derive(Debug)]
pub struct TrajectoryReader<R> {
    rdr: csv::Reader<LastByte<R>>,
    /// The end of the input has been seen (and reported if it lacked its newline).
    ended: bool,
    /// Position of each of [`INPUT_COLUMNS`] in the file's records.
    columns: [usize; 19],
    record: csv::StringRecord,
    rows: usize,
}

impl<R: std::io::Read> TrajectoryReader<R> {
    /// Read the header and find the input columns.
    ///
    /// # Errors
    /// [`TrajectoryError::Header`] listing missing, duplicated and unknown columns.
    pub fn new(reader: R) -> Result<Self, TrajectoryError> {
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(LastByte {
                inner: reader,
                last: None,
            });
        let header: Vec<String> = rdr.headers()?.iter().map(str::to_string).collect();
        let mut columns = [0usize; 19];
        let mut missing = Vec::new();
        for (k, name) in INPUT_COLUMNS.iter().enumerate() {
            let at: Vec<usize> = (0..header.len()).filter(|&c| header[c] == *name).collect();
            match at.as_slice() {
                [c] => columns[k] = *c,
                [] => missing.push(*name),
                _ => {
                    return Err(TrajectoryError::Header(format!(
                        "column `{name}` appears {} times",
                        at.len()
                    )));
                }
            }
        }
        if !missing.is_empty() {
            let known = output_header();
            let unknown: Vec<_> = header.iter().filter(|h| !known.contains(h)).collect();
            return Err(TrajectoryError::Header(format!(
                "needs the columns `{}`; missing {missing:?}, unknown {unknown:?}",
                INPUT_COLUMNS.join(","),
            )));
        }
        Ok(Self {
            rdr,
            ended: false,
            columns,
            record: csv::StringRecord::new(),
            rows: 0,
        })
    }

    /// Data rows read so far.
    pub fn rows_read(&self) -> usize {
        self.rows
    }

    fn parse(&self) -> Result<TrajectoryRow, TrajectoryError> {
        let (row, line) = (self.rows, self.rows + 1);
        let mut v = [0.0f64; 19];
        for (k, &c) in self.columns.iter().enumerate() {
            let cell = self.record.get(c).unwrap_or("");
            let cell_error = |problem: String| TrajectoryError::Cell {
                row,
                line,
                column: INPUT_COLUMNS[k].into(),
                problem,
            };
            let value: f64 = cell
                .parse()
                .map_err(|e| cell_error(format!("`{cell}` is not a number ({e})")))?;
            if !value.is_finite() {
                return Err(cell_error(format!("{value} is not finite")));
            }
            v[k] = value;
        }
        Ok(TrajectoryRow {
            t: v[0],
            x: Vector6::from_column_slice(&v[1..7]),
            xd: Vector6::from_column_slice(&v[7..13]),
            xdd: Vector6::from_column_slice(&v[13..19]),
        })
    }
}

/// A reader that remembers the last byte it passed on (the file's last byte at its end).
#[derive(Debug)]
struct LastByte<R> {
    inner: R,
    last: Option<u8>,
}

impl<R: std::io::Read> std::io::Read for LastByte<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 0 {
            self.last = Some(buf[n - 1]);
        }
        Ok(n)
    }
}

impl<R: std::io::Read> Iterator for TrajectoryReader<R> {
    type Item = Result<TrajectoryRow, TrajectoryError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.rdr.read_record(&mut self.record) {
            Ok(false) => {
                let cut = self.rdr.get_ref().last.is_some_and(|b| b != b'\n');
                if self.ended || !cut {
                    return None;
                }
                self.ended = true;
                Some(Err(TrajectoryError::PossiblyTruncated { row: self.rows }))
            }
            Err(e) => Some(Err(e.into())),
            Ok(true) => {
                self.rows += 1;
                Some(self.parse())
            }
        }
    }
}

/// Read a trajectory CSV, evaluate each row and write it with [`output_header`] as it
/// goes: one row in memory at a time. Returns the number of rows.
///
/// # Errors
/// As [`read_trajectory`] and [`evaluate`] (the first failing row, or
/// [`TrajectoryError::Empty`]); [`TrajectoryError::Output`] when writing fails. Rows before
/// a failure have been written.
pub fn evaluate_stream<R: std::io::Read, W: std::io::Write>(
    robot: &Robot,
    reader: R,
    mut writer: W,
) -> Result<usize, TrajectoryError> {
    let rows = TrajectoryReader::new(reader)?;
    write_header(&mut writer).map_err(TrajectoryError::Output)?;
    let mut n = 0;
    for (k, row) in rows.enumerate() {
        let row = row?;
        let evaluated = evaluate_row(robot, k + 1, &row)?;
        write_row(&mut writer, &evaluated).map_err(TrajectoryError::Output)?;
        n += 1;
    }
    if n == 0 {
        return Err(TrajectoryError::Empty);
    }
    writer.flush().map_err(TrajectoryError::Output)?;
    Ok(n)
}

fn evaluate_row(
    robot: &Robot,
    row_number: usize,
    r: &TrajectoryRow,
) -> Result<EvaluatedRow, TrajectoryError> {
    robot
        .inverse_dynamics(&r.x, &r.xd, &r.xdd)
        .map(|id| EvaluatedRow { row: *r, id })
        .map_err(|source| TrajectoryError::Dynamics {
            row: row_number,
            t: r.t,
            source,
        })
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
        .map(|(k, r)| evaluate_row(robot, k + 1, r))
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

/// Render evaluated rows as CSV text with [`output_header`] (see [`write_row`] for the
/// number format).
pub fn to_csv(rows: &[EvaluatedRow]) -> String {
    let mut out = Vec::new();
    write_header(&mut out).expect("writing to memory");
    for r in rows {
        write_row(&mut out, r).expect("writing to memory");
    }
    String::from_utf8(out).expect("the CSV is ASCII")
}

/// Write the [`output_header`] line.
///
/// # Errors
/// The writer's error.
pub fn write_header<W: std::io::Write>(w: &mut W) -> std::io::Result<()> {
    writeln!(w, "{}", output_header().join(","))
}

/// Write one evaluated row as a CSV line. Numbers use Rust's shortest round-trip
/// representation, so reading them back gives the same `f64`; magnitudes outside
/// `[1e-5, 1e16)` are written with an exponent (`1.5e20`) instead of hundreds of digits.
///
/// # Errors
/// The writer's error.
pub fn write_row<W: std::io::Write>(w: &mut W, r: &EvaluatedRow) -> std::io::Result<()> {
    let cells = std::iter::once(r.row.t)
        .chain(r.row.x.iter().copied())
        .chain(r.row.xd.iter().copied())
        .chain(r.row.xdd.iter().copied())
        .chain(r.id.lengths.iter().copied())
        .chain(r.id.rates.iter().copied())
        .chain(r.id.accelerations.iter().copied())
        .chain(r.id.forces.iter().copied())
        .chain(std::iter::once(r.id.det_jacobian));
    for (k, v) in cells.enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        let a = v.abs();
        if a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(w, "{v:e}")?;
        } else {
            write!(w, "{v}")?;
        }
    }
    w.write_all(b"\n")
}
