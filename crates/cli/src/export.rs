//! `stewart export`: a plan resampled at a controller's rate (its own timing, no
//! re-timing; `resample.rs`), written as a ROS-style joint trajectory (`ros-json`,
//! `ros-yaml`) or a CSV (`csv`, SI or mm/deg). The formats, field by field, are in
//! docs/guide.md ("Exporting a plan for a controller").
//!
//! The file is written into a temporary file beside `--out` and renamed over it once
//! complete: a failure leaves no half-written output.

use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use planner::retime::PlanSummary;
use planner::trajectory::EvaluatedRow;
use serde::{Deserialize, Serialize};

use crate::outdir::read_plan;
use crate::output;
use crate::resample::{Method, resample};

/// The file formats of `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Format {
    /// One JSON object holding two `trajectory_msgs/JointTrajectory`-like messages,
    /// `legs` and `task`.
    RosJson,
    /// Two YAML documents: the legs' message, then the task coordinates'.
    RosYaml,
    /// One CSV row per sample: time, pose, rates, accelerations, legs, forces.
    Csv,
}

/// The units of `--units`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Units {
    /// m, rad, s, N.
    Si,
    /// mm, degrees, s, N.
    MmDeg,
}

/// `builtin_interfaces/Duration` (and `Time`): whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct RosTime {
    /// Whole seconds.
    pub(crate) sec: i32,
    /// Nanoseconds, `0 ≤ nanosec < 10⁹`.
    pub(crate) nanosec: u32,
}

impl RosTime {
    /// `t` seconds rounded to the nanosecond.
    fn of(t: f64) -> Self {
        let ns = (t * 1e9).round() as u64;
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RosHeader {
    /// Zero: the trajectory starts when the controller is given it.
    pub(crate) stamp: RosTime,
    /// `base`: the robot's fixed N frame.
    pub(crate) frame_id: String,
}

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RosPoint {
    /// Leg lengths (m) or pose `[px, py, pz, ψ, θ, φ]` (m, rad).
    pub(crate) positions: Vec<f64>,
    /// Their rates.
    pub(crate) velocities: Vec<f64>,
    /// Their accelerations.
    pub(crate) accelerations: Vec<f64>,
    /// The legs' actuator forces, N (empty for the task coordinates).
    pub(crate) effort: Vec<f64>,
    /// The sample's time from the start.
    pub(crate) time_from_start: RosTime,
}

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RosTrajectory {
    /// The message header.
    pub(crate) header: RosHeader,
    /// `leg1 … leg6` or `px, py, pz, psi, theta, phi`.
    pub(crate) joint_names: Vec<String>,
    /// One point per sample.
    pub(crate) points: Vec<RosPoint>,
}

/// The `ros-json` document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RosExport {
    /// `stewart export ros-json`.
    pub(crate) format: String,
    /// The plan directory.
    pub(crate) source_plan: String,
    /// `SI: m, rad, s, N (REP 103)`.
    pub(crate) units: String,
    /// The sampling rate, Hz.
    pub(crate) rate_hz: f64,
    /// The plan's travel time, s (the last point's time, before rounding to ns).
    pub(crate) t_f: f64,
    /// How the samples were made (exact or interpolated).
    pub(crate) sampling: String,
    /// The six legs.
    pub(crate) legs: RosTrajectory,
    /// The six task coordinates.
    pub(crate) task: RosTrajectory,
}

/// Task coordinate names, in the order of the pose.
const TASK_NAMES: [&str; 6] = ["px", "py", "pz", "psi", "theta", "phi"];

fn message(rows: &[EvaluatedRow], legs: bool) -> RosTrajectory {
    let v = |x: &dynamics::nalgebra::Vector6<f64>| x.iter().copied().collect::<Vec<f64>>();
    RosTrajectory {
        header: RosHeader {
            stamp: RosTime { sec: 0, nanosec: 0 },
            frame_id: "base".into(),
        },
        joint_names: if legs {
            (1..=6).map(|i| format!("leg{i}")).collect()
        } else {
            TASK_NAMES.iter().map(|s| s.to_string()).collect()
        },
        points: rows
            .iter()
            .map(|r| {
                let (p, d, a, e) = if legs {
                    (
                        v(&r.id.lengths),
                        v(&r.id.rates),
                        v(&r.id.accelerations),
                        v(&r.id.forces),
                    )
                } else {
                    (v(&r.row.x), v(&r.row.xd), v(&r.row.xdd), Vec::new())
                };
                RosPoint {
                    positions: p,
                    velocities: d,
                    accelerations: a,
                    effort: e,
                    time_from_start: RosTime::of(r.row.t),
                }
            })
            .collect(),
    }
}

/// The CSV header in `units`: time, pose, rates, accelerations, leg lengths, rates,
/// accelerations and forces, each name with its unit.
pub(crate) fn csv_header(units: Units) -> Vec<String> {
    let (len, ang) = match units {
        Units::Si => ("m", "rad"),
        Units::MmDeg => ("mm", "deg"),
    };
    let mut h = vec!["t_s".to_string()];
    for (prefix, per) in [("", ""), ("v", "_s"), ("a", "_s2")] {
        for (k, name) in TASK_NAMES.iter().enumerate() {
            let unit = if k < 3 { len } else { ang };
            h.push(format!("{prefix}{name}_{unit}{per}"));
        }
    }
    for (prefix, per) in [("l", ""), ("ldot", "_s"), ("lddot", "_s2")] {
        for i in 1..=6 {
            h.push(format!("{prefix}{i}_{len}{per}"));
        }
    }
    for i in 1..=6 {
        h.push(format!("f{i}_N"));
    }
    h
}

/// A unit conversion of one number.
type Convert = fn(f64) -> f64;

/// One CSV row's numbers in `units` (see [`csv_header`]).
fn csv_cells(r: &EvaluatedRow, units: Units) -> Vec<f64> {
    let (len_scale, to_ang): (f64, Convert) = match units {
        Units::Si => (1.0, |v| v),
        Units::MmDeg => (1e3, f64::to_degrees),
    };
    let to_len = |v: f64| v * len_scale;
    let mut c = vec![r.row.t];
    for x in [&r.row.x, &r.row.xd, &r.row.xdd] {
        c.extend((0..6).map(|k| if k < 3 { to_len(x[k]) } else { to_ang(x[k]) }));
    }
    for x in [&r.id.lengths, &r.id.rates, &r.id.accelerations] {
        c.extend(x.iter().map(|&v| to_len(v)));
    }
    c.extend(r.id.forces.iter().copied());
    c
}

/// Write `v` as `trajectory.csv` does: shortest round-trip digits, an exponent outside
/// `[1e-5, 1e16)`.
fn write_number(w: &mut impl Write, v: f64) -> std::io::Result<()> {
    let a = v.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(w, "{v:e}")
    } else {
        write!(w, "{v}")
    }
}

fn write_csv(w: &mut impl Write, rows: &[EvaluatedRow], units: Units) -> Result<()> {
    writeln!(w, "{}", csv_header(units).join(","))?;
    for r in rows {
        for (k, v) in csv_cells(r, units).into_iter().enumerate() {
            if k > 0 {
                w.write_all(b",")?;
            }
            write_number(w, v)?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Run the command.
pub(crate) fn run(
    plan_dir: &Path,
    task: &Path,
    format: Format,
    rate_hz: f64,
    out: &Path,
    units: Units,
) -> Result<ExitCode> {
    if format != Format::Csv && units != Units::Si {
        bail!("--units mm-deg is for --format csv: ROS messages are in SI units (m, rad; REP 103)");
    }
    let problem = planner::load(task).with_context(|| format!("in task {}", task.display()))?;
    let dir = read_plan(plan_dir)?;
    let plan = PlanSummary::from_json(&problem, &dir.summary)
        .with_context(|| format!("in {}", plan_dir.join(planner::SUMMARY_FILE).display()))?;
    let (rows, method) = resample(&problem, &dir, &plan, rate_hz)?;
    if method == Method::InterpolatedRows {
        output::warn(&format!(
            "note: {} holds no timing to sample exactly (a time-optimal plan's timing comes \
             from the planner's stages): samples between its rows are interpolated ({})",
            plan_dir.display(),
            method.name()
        ));
    }
    let target_dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let tmp = output::like_a_new_file(tempfile::Builder::new().prefix(".stewart-export-"), 0o666)
        .tempfile_in(target_dir)
        .with_context(|| {
            format!(
                "--out {}: cannot write in {}",
                out.display(),
                target_dir.display()
            )
        })?;
    let mut w = BufWriter::new(tmp);
    let source = plan_dir.display().to_string();
    let t_f = plan.t_f;
    match format {
        Format::Csv => write_csv(&mut w, &rows, units)?,
        Format::RosJson => {
            let doc = RosExport {
                format: "stewart export ros-json".into(),
                source_plan: source.clone(),
                units: "SI: m, rad, s, N (REP 103)".into(),
                rate_hz,
                t_f,
                sampling: method.name().into(),
                legs: message(&rows, true),
                task: message(&rows, false),
            };
            serde_json::to_writer_pretty(&mut w, &doc)?;
            w.write_all(b"\n")?;
        }
        Format::RosYaml => {
            writeln!(
                w,
                "# stewart export ros-yaml of {source}: SI units (m, rad, s, N; REP 103), \
                 {rate_hz} Hz, t_f = {t_f} s\n# sampling: {}\n# document 1: the six legs, \
                 document 2: the six task coordinates (trajectory_msgs/JointTrajectory)",
                method.name()
            )?;
            for legs in [true, false] {
                w.write_all(b"---\n")?;
                serde_norway::to_writer(&mut w, &message(&rows, legs))?;
            }
        }
    }
    let tmp = w
        .into_inner()
        .map_err(|e| e.into_error())
        .with_context(|| format!("writing {}", out.display()))?;
    tmp.as_file()
        .sync_all()
        .with_context(|| format!("writing {}", out.display()))?;
    tmp.persist(out)
        .map_err(|e| e.error)
        .with_context(|| format!("writing {}", out.display()))?;
    output::print(&format!(
        "export: {} samples at {rate_hz} Hz over t_f = {t_f} s ({}) -> {}\n",
        rows.len(),
        method.name(),
        out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}
