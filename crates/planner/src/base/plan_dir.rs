//! Plan integrity: the record of `trajectory.csv` that `summary.json` carries
//! ([`TrajectoryDigest`]: rows, first and last `t`, bytes, SHA-256 of the bytes) and the one
//! reader of a plan directory ([`read_plan_dir`]) that every reader of one calls (`stewart
//! view`, `stewart retime`, `stewart export`, Python's `stewart.retime`): it refuses a
//! `trajectory.csv` that differs from its record, naming what differs.
//!
//! A summary written before the record (no `trajectory` key) is accepted with a warning
//! ([`PlanDir::warnings`]; the caller shows it): its CSV can only be checked for a last line
//! without its newline, which is refused as possibly truncated.
//!
//! **Architecture Invariant:** the record is computed from the very bytes
//! [`crate::trajectory::to_csv`] writes ([`TrajectoryDigest::of_rows`] streams them into the
//! hash), so a plan's summary and its CSV cannot disagree when both were written whole.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::base::trajectory::{EvaluatedRow, write_header, write_row};

/// The trajectory file of a plan directory.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
/// The summary file of a plan directory.
pub const SUMMARY_FILE: &str = "summary.json";

/// What `summary.json` (`trajectory`) records of the `trajectory.csv` written beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryDigest {
    /// Data rows (the header line not counted).
    pub rows: usize,
    /// `t` of the first row, s (`None` without rows).
    pub t_first: Option<f64>,
    /// `t` of the last row, s (`t_f` but where the inverse dynamics failed there).
    pub t_last: Option<f64>,
    /// Length of the file, bytes.
    pub bytes: u64,
    /// SHA-256 of the file's bytes, lower-case hex (64 digits).
    pub sha256: String,
}

/// A writer that only hashes and counts what goes through it.
struct Hashing {
    hasher: Sha256,
    bytes: u64,
}

impl Write for Hashing {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.hasher.update(buf);
        self.bytes += buf.len() as u64;
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

impl TrajectoryDigest {
    /// The record of the CSV that [`crate::trajectory::to_csv`] makes of `rows`, without
    /// building it (its bytes are streamed into the hash).
    pub fn of_rows(rows: &[EvaluatedRow]) -> Self {
        let mut w = Hashing {
            hasher: Sha256::new(),
            bytes: 0,
        };
        write_header(&mut w).expect("hashing does not fail");
        for r in rows {
            write_row(&mut w, r).expect("hashing does not fail");
        }
        Self {
            rows: rows.len(),
            t_first: rows.first().map(|r| r.row.t),
            t_last: rows.last().map(|r| r.row.t),
            bytes: w.bytes,
            sha256: hex(&w.hasher.finalize()),
        }
    }
}

/// What a CSV's bytes hold, as far as the record goes (see [`scan`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CsvScan {
    /// Non-empty data lines.
    pub(crate) rows: usize,
    /// The first data line's `t` cell (`Err` with the cell's text when it is no number).
    pub(crate) t_first: Option<Result<f64, String>>,
    /// The last data line's `t` cell.
    pub(crate) t_last: Option<Result<f64, String>>,
    /// Length, bytes.
    pub(crate) bytes: u64,
    /// SHA-256, hex.
    pub(crate) sha256: String,
    /// Whether the file is non-empty and its last byte is not a newline: the last line
    /// may have been cut (a writer of this format ends every line with one).
    pub(crate) no_final_newline: bool,
}

/// Scan a trajectory CSV's bytes: count its data lines, read the `t` cells of the first
/// and last, hash it, and see whether it ends with a newline.
///
/// # Errors
/// A message when the file is not UTF-8 text or its header has no `t` column.
pub(crate) fn scan(bytes: &[u8]) -> Result<CsvScan, String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text (byte {})", e.valid_up_to()))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or("empty file (no header line)")?;
    let column = header
        .split(',')
        .position(|h| h.trim() == "t")
        .ok_or_else(|| format!("the header has no `t` column: `{header}`"))?;
    let t_of = |line: &str| {
        let cell = line.split(',').nth(column).unwrap_or("").trim();
        cell.parse::<f64>().map_err(|_| cell.to_string())
    };
    let (mut rows, mut first, mut last) = (0, None, None);
    for line in lines {
        rows += 1;
        if first.is_none() {
            first = Some(line);
        }
        last = Some(line);
    }
    Ok(CsvScan {
        rows,
        t_first: first.map(t_of),
        t_last: last.map(t_of),
        bytes: bytes.len() as u64,
        sha256: hex(&Sha256::digest(bytes)),
        no_final_newline: bytes.last().is_some_and(|&b| b != b'\n'),
    })
}

/// The note on a CSV whose last line lacks its newline.
pub const POSSIBLY_TRUNCATED: &str = "its last line has no newline: the file is possibly truncated";

/// What differs between a CSV and its record, one phrase each; empty when they agree.
pub(crate) fn differences(record: &TrajectoryDigest, found: &CsvScan) -> Vec<String> {
    let mut out = Vec::new();
    if record.rows != found.rows {
        out.push(format!(
            "rows: summary.json says {}, the file has {}",
            record.rows, found.rows
        ));
    }
    let show = |t: &Option<Result<f64, String>>| match t {
        None => "none (no rows)".to_string(),
        Some(Ok(v)) => format!("{v} s"),
        Some(Err(cell)) => format!("`{cell}` (not a number)"),
    };
    for (name, want, got) in [
        ("first t", record.t_first, &found.t_first),
        ("last t (t_f)", record.t_last, &found.t_last),
    ] {
        let same = match (want, got) {
            (None, None) => true,
            (Some(w), Some(Ok(g))) => w == *g,
            _ => false,
        };
        if !same {
            out.push(format!(
                "{name}: summary.json says {}, the file has {}",
                show(&want.map(Ok)),
                show(got)
            ));
        }
    }
    if record.bytes != found.bytes {
        out.push(format!(
            "size: summary.json says {} bytes, the file has {}",
            record.bytes, found.bytes
        ));
    }
    if record.sha256 != found.sha256 {
        out.push(format!(
            "checksum: summary.json's sha256 is {}, the file's is {}",
            record.sha256, found.sha256
        ));
    }
    if found.no_final_newline {
        out.push(POSSIBLY_TRUNCATED.into());
    }
    out
}

/// Why a plan directory cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanDirError {
    /// A file cannot be read (missing, unreadable).
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The failure.
        source: std::io::Error,
    },
    /// `summary.json` is no JSON, or its `trajectory` record is malformed.
    #[error("{}: {problem}", path.display())]
    Summary {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// `trajectory.csv` cannot be scanned (not text, no `t` column).
    #[error("{}: {problem}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// `trajectory.csv` is not the file `summary.json` records, or its last line lacks
    /// its newline.
    #[error(
        "{} does not match {}: {}; the plan directory is damaged (plan again, or restore both files)",
        csv.display(), summary.display(), differences.join("; ")
    )]
    Mismatch {
        /// `trajectory.csv`.
        csv: PathBuf,
        /// `summary.json`.
        summary: PathBuf,
        /// What differs (rows, first or last `t`, size, checksum, the final newline).
        differences: Vec<String>,
    },
}

/// A plan directory whose `trajectory.csv` matches its `summary.json`.
#[derive(Debug, Clone)]
pub struct PlanDir {
    /// `summary.json`.
    pub summary: serde_json::Value,
    /// The bytes of `trajectory.csv`.
    pub csv: Vec<u8>,
    /// What the caller should show the user (a summary without the record).
    pub warnings: Vec<String>,
}

fn read(path: &Path) -> Result<Vec<u8>, PlanDirError> {
    std::fs::read(path).map_err(|source| PlanDirError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Read `dir/summary.json` and `dir/trajectory.csv` and check the CSV against the
/// summary's `trajectory` record (see the module docs).
///
/// # Errors
/// [`PlanDirError`]: a file missing or unreadable, a malformed summary or record, or a
/// CSV that differs from its record ([`PlanDirError::Mismatch`] lists every difference).
pub fn read_plan_dir(dir: &Path) -> Result<PlanDir, PlanDirError> {
    let summary_path = dir.join(SUMMARY_FILE);
    let csv_path = dir.join(TRAJECTORY_FILE);
    let text = read(&summary_path)?;
    let summary: serde_json::Value =
        serde_json::from_slice(&text).map_err(|e| PlanDirError::Summary {
            path: summary_path.clone(),
            problem: format!("not JSON: {e}"),
        })?;
    let csv = read(&csv_path)?;
    let found = scan(&csv).map_err(|problem| PlanDirError::Csv {
        path: csv_path.clone(),
        problem,
    })?;
    let mut warnings = Vec::new();
    let differences = match summary.get("trajectory") {
        Some(v) => {
            let record: TrajectoryDigest =
                serde_json::from_value(v.clone()).map_err(|e| PlanDirError::Summary {
                    path: summary_path.clone(),
                    problem: format!("`trajectory`: {e}"),
                })?;
            differences(&record, &found)
        }
        None => {
            warnings.push(format!(
                "warning: {} has no `trajectory` record (written before plan integrity \
                 checks): {} is used unchecked",
                summary_path.display(),
                csv_path.display()
            ));
            if found.no_final_newline {
                vec![POSSIBLY_TRUNCATED.to_string()]
            } else {
                Vec::new()
            }
        }
    };
    if !differences.is_empty() {
        return Err(PlanDirError::Mismatch {
            csv: csv_path,
            summary: summary_path,
            differences,
        });
    }
    Ok(PlanDir {
        summary,
        csv,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::trajectory::{TrajectoryRow, to_csv};
    use dynamics::InverseDynamics;
    use dynamics::nalgebra::Vector6;

    fn rows(n: usize) -> Vec<EvaluatedRow> {
        (0..n)
            .map(|k| {
                let t = 0.1 * k as f64;
                let v = Vector6::from_fn(|i, _| (i as f64 + 1.0) * t.sin() + 1e-7);
                EvaluatedRow {
                    row: TrajectoryRow {
                        t,
                        x: v,
                        xd: v * 2.0,
                        xdd: v * 3.0,
                    },
                    id: InverseDynamics {
                        forces: v * 1e3,
                        lengths: v,
                        rates: v,
                        accelerations: v,
                        det_jacobian: -0.25,
                        pivot_ratio: 0.5,
                    },
                }
            })
            .collect()
    }

    fn write_dir(dir: &Path, rows: &[EvaluatedRow]) {
        let summary =
            serde_json::json!({ "t_f": 1.0, "trajectory": TrajectoryDigest::of_rows(rows) });
        std::fs::write(dir.join(SUMMARY_FILE), summary.to_string()).unwrap();
        std::fs::write(dir.join(TRAJECTORY_FILE), to_csv(rows)).unwrap();
    }

    #[test]
    fn the_record_of_rows_is_the_record_of_the_bytes_written() {
        let r = rows(50);
        let d = TrajectoryDigest::of_rows(&r);
        let s = scan(to_csv(&r).as_bytes()).unwrap();
        assert!(differences(&d, &s).is_empty(), "{:?}", differences(&d, &s));
        assert_eq!((d.rows, d.t_last), (50, Some(0.1 * 49.0)));
        assert_eq!(d.sha256.len(), 64);
    }

    #[test]
    fn an_intact_dir_is_read_and_a_cut_or_edited_one_refused_naming_what_differs() {
        let dir = tempfile::tempdir().unwrap();
        let r = rows(200);
        write_dir(dir.path(), &r);
        let ok = read_plan_dir(dir.path()).unwrap();
        assert!(ok.warnings.is_empty());
        assert_eq!(ok.csv, to_csv(&r).into_bytes());
        // Cut mid-row.
        let csv = to_csv(&r).into_bytes();
        std::fs::write(dir.path().join(TRAJECTORY_FILE), &csv[..5000]).unwrap();
        let e = read_plan_dir(dir.path()).unwrap_err().to_string();
        for part in [
            "rows: summary.json says 200",
            "last t (t_f)",
            "checksum",
            "possibly truncated",
        ] {
            assert!(e.contains(part), "{part}: {e}");
        }
        // One digit changed, same length: only the checksum tells.
        let mut edited = csv.clone();
        let at = edited.len() / 2;
        let at = at + edited[at..].iter().position(u8::is_ascii_digit).unwrap();
        edited[at] = if edited[at] == b'1' { b'2' } else { b'1' };
        std::fs::write(dir.path().join(TRAJECTORY_FILE), &edited).unwrap();
        let e = read_plan_dir(dir.path()).unwrap_err();
        let PlanDirError::Mismatch { differences, .. } = &e else {
            panic!("{e}")
        };
        assert_eq!(differences.len(), 1, "{e}");
        assert!(differences[0].starts_with("checksum"), "{e}");
    }

    #[test]
    fn a_summary_without_the_record_is_accepted_with_a_warning_unless_cut() {
        let dir = tempfile::tempdir().unwrap();
        let csv = to_csv(&rows(10));
        std::fs::write(dir.path().join(SUMMARY_FILE), r#"{"t_f": 1.0}"#).unwrap();
        std::fs::write(dir.path().join(TRAJECTORY_FILE), &csv).unwrap();
        let ok = read_plan_dir(dir.path()).unwrap();
        assert!(
            ok.warnings[0].contains("no `trajectory` record"),
            "{:?}",
            ok.warnings
        );
        std::fs::write(dir.path().join(TRAJECTORY_FILE), &csv[..csv.len() - 3]).unwrap();
        let e = read_plan_dir(dir.path()).unwrap_err().to_string();
        assert!(e.contains("possibly truncated"), "{e}");
        std::fs::remove_file(dir.path().join(TRAJECTORY_FILE)).unwrap();
        let e = read_plan_dir(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("cannot read") && e.contains(TRAJECTORY_FILE),
            "{e}"
        );
    }
}
