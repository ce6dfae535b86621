//! Plan integrity as a user meets it: a plan directory whose `trajectory.csv` is not the
//! file its `summary.json` records (cut, edited) is refused by every command that reads
//! one, naming what differs, and nothing is written; an intact plan, and an older one
//! without the record, are read.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{root, small_plan, stderr, stewart, summary};

/// Rows of the small plans: the default 2001, the case of the issue (cut after 5 000
/// bytes, 6 of 2001 rows are left).
const ISSUE_ROWS: usize = 2001;

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn run(args: &[&str]) -> Output {
    stewart().args(args).output().unwrap()
}

/// `stewart view` and `stewart retime` of `plan`: their outputs and whether they exist.
fn view_and_retime(task: &Path, plan: &Path, out: &Path) -> [(Output, bool); 2] {
    std::fs::create_dir_all(out).unwrap();
    let html = out.join("view.html");
    let retimed = out.join("retimed");
    let v = run(&["view", p(plan), "--task", p(task), "--out", p(&html)]);
    let r = run(&[
        "retime",
        p(plan),
        "--task",
        p(task),
        "--out",
        p(&retimed),
        "--grid",
        "100",
    ]);
    [(v, html.exists()), (r, retimed.exists())]
}

/// A copy of `plan` whose trajectory.csv went through `edit`.
fn damaged(plan: &Path, name: &str, edit: impl Fn(&mut Vec<u8>)) -> PathBuf {
    let d = plan.with_file_name(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::copy(plan.join("summary.json"), d.join("summary.json")).unwrap();
    let mut csv = std::fs::read(plan.join("trajectory.csv")).unwrap();
    edit(&mut csv);
    std::fs::write(d.join("trajectory.csv"), csv).unwrap();
    d
}

#[test]
fn a_cut_or_edited_trajectory_is_refused_and_an_intact_one_read() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan) = small_plan(dir.path(), "chapter.json", ISSUE_ROWS);
    let record = summary(&plan)["trajectory"].clone();
    assert_eq!(record["rows"], 2001, "{record}");

    // The issue's case: cut after 5 000 bytes.
    let cut = damaged(&plan, "cut", |csv| csv.truncate(5000));
    let rows_left = std::fs::read_to_string(cut.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let out = dir.path().join("out-cut");
    for (o, written) in view_and_retime(&task, &cut, &out) {
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(!written, "{err}");
        for part in [
            format!("rows: summary.json says 2001, the file has {rows_left}"),
            "last t (t_f): summary.json says".into(),
            "size: summary.json says".into(),
            "checksum".into(),
            "possibly truncated".into(),
        ] {
            assert!(err.contains(&part), "{part}: {err}");
        }
    }

    // One digit changed in the middle, same length: only the checksum differs.
    let edited = damaged(&plan, "edited", |csv| {
        let mid = csv.len() / 2;
        let at = mid + csv[mid..].iter().position(u8::is_ascii_digit).unwrap();
        csv[at] = if csv[at] == b'3' { b'4' } else { b'3' };
    });
    let out = dir.path().join("out-edited");
    for (o, written) in view_and_retime(&task, &edited, &out) {
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(!written, "{err}");
        assert!(err.contains("checksum") && !err.contains("rows:"), "{err}");
    }

    // The intact plan is read by both; the re-timing's own directory is a plan directory
    // with its record too.
    let out = dir.path().join("out-intact");
    let [(v, html), (r, retimed)] = view_and_retime(&task, &plan, &out);
    assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
    assert!(html);
    // 3: written but infeasible on the dense check (a tiny-budget path); still written.
    assert!(matches!(r.status.code(), Some(0 | 3)), "{}", stderr(&r));
    assert!(retimed);
    let again = run(&[
        "view",
        p(&out.join("retimed")),
        "--task",
        p(&task),
        "--out",
        p(&out.join("retimed.html")),
    ]);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert!(!stderr(&again).contains("warning"), "{}", stderr(&again));
}

#[test]
fn a_summary_without_the_record_is_read_with_a_warning_unless_the_csv_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    let (task, plan) = small_plan(dir.path(), "chapter.json", ISSUE_ROWS);
    let old = damaged(&plan, "old", |_| {});
    let mut s = summary(&old);
    s.as_object_mut().unwrap().remove("trajectory");
    std::fs::write(old.join("summary.json"), s.to_string()).unwrap();
    let html = dir.path().join("old.html");
    let o = run(&["view", p(&old), "--task", p(&task), "--out", p(&html)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning") && stderr(&o).contains("no `trajectory` record"),
        "{}",
        stderr(&o)
    );
    // Without the record a cut is still found by the missing newline.
    let csv = std::fs::read(old.join("trajectory.csv")).unwrap();
    std::fs::write(old.join("trajectory.csv"), &csv[..5000]).unwrap();
    std::fs::remove_file(&html).unwrap();
    let o = run(&["view", p(&old), "--task", p(&task), "--out", p(&html)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("possibly truncated"), "{}", stderr(&o));
    assert!(!html.exists());
}

#[test]
fn inverse_dynamics_refuses_a_csv_cut_mid_line_and_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (_, plan) = small_plan(dir.path(), "chapter.json", ISSUE_ROWS);
    let robot = root().join("data/robots/chapter.json");
    let csv = std::fs::read(plan.join("trajectory.csv")).unwrap();
    let cut = dir.path().join("cut.csv");
    std::fs::write(&cut, &csv[..5000]).unwrap();
    let o = run(&[
        "inverse-dynamics",
        "--robot",
        p(&robot),
        "--trajectory",
        p(&cut),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("possibly truncated"), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let out = dir.path().join("id.csv");
    let o = run(&[
        "inverse-dynamics",
        "--robot",
        p(&robot),
        "--trajectory",
        p(&cut),
        "--out",
        p(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.exists());
    // A free-standing CSV needs no summary: the whole file is evaluated.
    let whole = dir.path().join("whole.csv");
    std::fs::write(&whole, &csv).unwrap();
    let o = run(&[
        "inverse-dynamics",
        "--robot",
        p(&robot),
        "--trajectory",
        p(&whole),
        "--out",
        p(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 2002);
}
