//! The trajectory CSV reader and the streaming evaluation.

use std::cell::Cell;
use std::io::{Read, Write};
use std::rc::Rc;

use dynamics::Robot;
use planner::trajectory::{INPUT_COLUMNS, TrajectoryReader, evaluate_stream, read_trajectory};

const ROBOT: &str = include_str!("../../../data/robots/chapter-as-printed.json");
const ROW: &str = "1.2,0.15,0.5,0.05,-0.05,0.1,0.01,0,0,0,0,0,0,0.02,0,0,0,0";

/// Produces a header and `rows` rows on demand, checking that the output keeps up.
struct LazyRows {
    produced: Rc<Cell<usize>>,
    written: Rc<Cell<usize>>,
    rows: usize,
    pending: Vec<u8>,
}

/// Counts the lines written, as they arrive.
struct CountingSink(Rc<Cell<usize>>);

impl Write for CountingSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let lines = buf.iter().filter(|&&b| b == b'\n').count();
        self.0.set(self.0.get() + lines);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The reader may run ahead of the writer by this many rows (the CSV reader's buffer
/// holds ~8 KiB, about 150 of these rows); a reader that collected everything first
/// would be 20 000 rows ahead.
const MAX_LAG: usize = 1000;

impl Read for LazyRows {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            let k = self.produced.get();
            if k > self.rows {
                return Ok(0);
            }
            // Output lines so far: the header plus the rows evaluated.
            let evaluated = self.written.get().saturating_sub(1);
            assert!(
                k <= evaluated + MAX_LAG + 1,
                "row {k} requested with only {evaluated} rows written: not streaming"
            );
            self.pending = if k == 0 {
                format!("{}\n", INPUT_COLUMNS.join(",")).into_bytes()
            } else {
                format!("{},{ROW}\n", k as f64 * 1e-3).into_bytes()
            };
            self.produced.set(k + 1);
        }
        let n = buf.len().min(self.pending.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

#[test]
fn evaluation_streams_rows_through_in_constant_memory() {
    let robot = Robot::from_json_str(ROBOT).unwrap();
    let (produced, written) = (Rc::new(Cell::new(0)), Rc::new(Cell::new(0)));
    let input = LazyRows {
        produced: produced.clone(),
        written: written.clone(),
        rows: 20_000,
        pending: Vec::new(),
    };
    let n = evaluate_stream(&robot, input, CountingSink(written.clone())).unwrap();
    assert_eq!(n, 20_000);
    assert_eq!(produced.get(), 20_001);
    assert_eq!(written.get(), 20_001);
}

#[test]
fn columns_are_found_by_name_and_extra_ones_ignored() {
    // Columns reversed, plus an output column and an unrelated one.
    let mut names: Vec<&str> = INPUT_COLUMNS.to_vec();
    names.reverse();
    let values: Vec<String> = (0..19)
        .rev()
        .map(|k| format!("{}", k as f64 * 0.01))
        .collect();
    let text = format!(
        "{},f1,note\n{},123,hello\n",
        names.join(","),
        values.join(",")
    );
    let rows = read_trajectory(text.as_bytes()).unwrap();
    assert_eq!(rows[0].t, 0.0);
    assert_eq!(rows[0].x[0], 0.01);
    assert_eq!(rows[0].xdd[5], 0.18);
    // Missing and duplicated columns are named.
    let e = read_trajectory("t,px\n0,1\n".as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing") && e.contains("\"py\""), "{e}");
    let dup = format!("{},t\n", INPUT_COLUMNS.join(","));
    let e = TrajectoryReader::new(dup.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`t` appears 2 times"), "{e}");
    // A byte-order mark before the header is skipped.
    let bom = format!("\u{feff}{}\n0,{ROW}\n", INPUT_COLUMNS.join(","));
    assert_eq!(read_trajectory(bom.as_bytes()).unwrap().len(), 1);
}

#[test]
fn a_last_line_without_its_newline_is_reported_as_possibly_truncated() {
    let robot = Robot::from_json_str(ROBOT).unwrap();
    let header = INPUT_COLUMNS.join(",");
    let whole = format!("{header}\n0,{ROW}\n0.1,{ROW}\n");
    assert_eq!(read_trajectory(whole.as_bytes()).unwrap().len(), 2);
    // Cut after a complete number of the last row: every cell still parses.
    let cut = &whole[..whole.len() - 1];
    let e = read_trajectory(cut.as_bytes()).unwrap_err().to_string();
    assert!(
        e.contains("row 2") && e.contains("possibly truncated"),
        "{e}"
    );
    let e = evaluate_stream(&robot, cut.as_bytes(), &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("possibly truncated"), "{e}");
}

#[test]
fn huge_values_are_written_with_an_exponent_and_overflow_is_out_of_range() {
    let robot = Robot::from_json_str(ROBOT).unwrap();
    let header = INPUT_COLUMNS.join(",");
    let text = format!("{header}\n1e-7,{ROW}\n");
    let mut out = Vec::new();
    evaluate_stream(&robot, text.as_bytes(), &mut out).unwrap();
    let out = String::from_utf8(out).unwrap();
    assert!(out.lines().nth(1).unwrap().starts_with("1e-7,"), "{out}");
    // Accelerations of 1e306 m/s² overflow the forces: said so, with the row.
    let huge = ROW.replace(",0.02,", ",1e306,");
    let text = format!("{header}\n0,{huge}\n");
    let e = evaluate_stream(&robot, text.as_bytes(), &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("row 1") && e.contains("out of range"), "{e}");
    assert!(!e.contains("singular"), "{e}");
}
