//! Generated tasks for `cargo xtask quality --random N --generator-seed G`: tasks nobody
//! tuned for, to judge the planner's defaults on (issue 36, item 5).
//!
//! For each shipped robot, `N` tasks that state the problem only (robot, start, goal,
//! limits, time, orientation, cost, timing; no search keys). The kinds cycle through
//! [`KINDS`] so that every cost kind, both orientations, fixed and free time and both
//! timings appear in every 10 consecutive tasks of a robot; the poses are drawn uniformly
//! in the robot's reachable box (the box the planner's own search uses for a free control
//! point, `SearchBox::Workspace`) and kept when the planner accepts the task as a user's
//! file: both ends reachable, inside every machine limit (leg lengths, passive joints, leg
//! interference), holdable at rest within `f_max`, with the same `det J` sign — the
//! checks of `Problem::new` — and at least [`Machine::min_move`] m or [`MIN_TURN`] rad
//! apart. The same generator seed gives the same tasks.

use std::path::Path;

use anyhow::{Context, Result, bail};
use dynamics::Robot;
use planner::{Problem, Task};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

/// Starts drawn per task before the generator gives up.
const MAX_DRAWS: usize = 20_000;

/// The smallest rotation between start and goal that counts as a move, rad (≈ 6°).
pub(crate) const MIN_TURN: f64 = 0.1;

/// A shipped robot and the limits its generated tasks use (those of its shipped tasks).
pub(crate) struct Machine {
    /// Short name, the prefix of the generated tasks' names.
    pub(crate) name: &'static str,
    /// Robot file, relative to the workspace root.
    pub(crate) robot: &'static str,
    /// `limits` of the generated tasks (the robot's shipped tasks' limits).
    pub(crate) limits: fn() -> Value,
    /// The smallest translation between start and goal that counts as a move, m.
    pub(crate) min_move: f64,
    /// A shipped task's start: the seed pose of the reachable box.
    pub(crate) home: [f64; 6],
    /// The largest `|ψ|, |θ|, |φ|` drawn, rad: the reachable box allows any angle the
    /// search may pass through (±π on the chapter's machine), where the passive joints'
    /// limits refuse almost every pose.
    pub(crate) max_angle: f64,
}

/// The two shipped robots.
pub(crate) const MACHINES: [Machine; 2] = [
    Machine {
        name: "chapter",
        robot: "data/robots/chapter.json",
        limits: || json!({"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0, "f_max": 2500.0}),
        min_move: 0.3,
        home: [1.6, 0.2, 0.6, 0.0, 0.0, 0.0],
        max_angle: 0.3,
    },
    Machine {
        name: "hexapod",
        robot: "data/robots/hexapod.json",
        limits: || json!({"l_min": 0.90, "l_max": 1.20, "ldot_max": 0.5, "lddot_max": 5.0, "f_max": 6000.0}),
        min_move: 0.1,
        home: [0.0, 0.0, 0.97, 0.0, 0.0, 0.0],
        max_angle: 0.3,
    },
];

/// One generated task's kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Kind {
    /// `"force"`, `"time"`, `"energy"`, or a mixed cost's `μ`.
    pub(crate) cost: CostKind,
    /// Varied (six coordinates) or constant orientation.
    pub(crate) varied: bool,
    /// A free travel time (else fixed).
    pub(crate) free_time: bool,
    /// `"timing": "time-optimal"` (else the uniform clock).
    pub(crate) time_optimal: bool,
}

impl Kind {
    /// `force, constant orientation, fixed time, uniform clock`.
    pub(crate) fn describe(&self) -> String {
        let cost = match self.cost {
            CostKind::Force => "force".to_string(),
            CostKind::Time => "time".to_string(),
            CostKind::Energy => "energy".to_string(),
            CostKind::Mixed(mu) => format!("mixed mu {mu}"),
        };
        format!(
            "{cost}, {} orientation, {} time, {}",
            if self.varied { "varied" } else { "constant" },
            if self.free_time { "free" } else { "fixed" },
            if self.time_optimal {
                "time-optimal timing"
            } else {
                "uniform clock"
            }
        )
    }
}

/// The cost of a generated task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CostKind {
    Force,
    Time,
    Energy,
    Mixed(f64),
}

const fn kind(cost: CostKind, varied: bool, free_time: bool, time_optimal: bool) -> Kind {
    Kind {
        cost,
        varied,
        free_time,
        time_optimal,
    }
}

/// The kinds, in the order tasks cycle through them: every cost kind with both
/// orientations, fixed and free time where the cost allows both (the time cost and the
/// time-optimal timing need a free time), both timings where the cost allows both.
pub(crate) const KINDS: [Kind; 10] = [
    kind(CostKind::Force, false, false, false),
    kind(CostKind::Time, false, true, false),
    kind(CostKind::Energy, true, true, false),
    kind(CostKind::Mixed(0.6), false, true, false),
    kind(CostKind::Time, true, true, true),
    kind(CostKind::Force, true, false, false),
    kind(CostKind::Energy, false, false, false),
    kind(CostKind::Time, true, true, false),
    kind(CostKind::Mixed(0.3), true, true, true),
    kind(CostKind::Time, false, true, true),
];

/// A generated task: its name (`chapter-03`), the task and its JSON text (what
/// `--write-tasks` writes; the robot path in it is absolute).
pub(crate) struct Generated {
    pub(crate) name: String,
    pub(crate) kind: Kind,
    pub(crate) task: Task,
    pub(crate) json: String,
}

/// `n` tasks per shipped robot from `generator_seed` (module docs).
pub(crate) fn tasks(root: &Path, n: usize, generator_seed: u64) -> Result<Vec<Generated>> {
    let mut out = Vec::with_capacity(n * MACHINES.len());
    for (m_index, m) in MACHINES.iter().enumerate() {
        let robot_path = root.join(m.robot);
        let robot = Robot::from_file(&robot_path)
            .with_context(|| format!("robot file {}", robot_path.display()))?;
        let reach = reachable_box(m, &robot_path, &robot)?;
        // One stream per robot: the chapter's tasks do not move when N changes the
        // hexapod's count, and task i does not depend on N.
        let mut rng = ChaCha8Rng::seed_from_u64(generator_seed ^ ((m_index as u64) << 32));
        for i in 0..n {
            let kind = KINDS[i % KINDS.len()];
            let name = format!("{}-{:02}", m.name, i + 1);
            out.push(
                draw(m, &robot_path, &robot, &reach, kind, &mut rng)
                    .with_context(|| format!("generating {name}"))
                    .map(|(task, json)| Generated {
                        name,
                        kind,
                        task,
                        json,
                    })?,
            );
        }
    }
    Ok(out)
}

/// The box of a free control point at varied orientation under `SearchBox::Workspace`
/// (the planner's reachable box of the robot), as `(lower, upper)`.
fn reachable_box(m: &Machine, robot_path: &Path, robot: &Robot) -> Result<([f64; 6], [f64; 6])> {
    let mut goal = m.home;
    goal[2] += 0.01;
    let probe = task_json(
        m,
        robot_path,
        kind(CostKind::Force, true, false, false),
        m.home,
        goal,
        10.0,
    );
    let task = Task::parse(&probe.to_string()).context("the probe task")?;
    let problem = Problem::new(task, robot.clone()).context("the probe task")?;
    let b = problem.bounds();
    let (mut lo, mut hi) = ([0.0; 6], [0.0; 6]);
    for c in 0..6 {
        (lo[c], hi[c]) = (b.lower()[c], b.upper()[c]);
        if c >= 3 {
            (lo[c], hi[c]) = (lo[c].max(-m.max_angle), hi[c].min(m.max_angle));
        }
    }
    Ok((lo, hi))
}

/// Draw poses until the planner accepts the task: a start the planner accepts on its own
/// (as both ends of a task), then a goal far enough from it with which the pair is
/// accepted.
fn draw(
    m: &Machine,
    robot_path: &Path,
    robot: &Robot,
    reach: &([f64; 6], [f64; 6]),
    kind: Kind,
    rng: &mut ChaCha8Rng,
) -> Result<(Task, String)> {
    let (lo, hi) = reach;
    let accepted = |start: [f64; 6], goal: [f64; 6], t: f64| -> Result<Option<(Task, Value)>> {
        let json = task_json(m, robot_path, kind, start, goal, t);
        let task = match Task::parse(&json.to_string()) {
            Ok(t) => t,
            Err(e) => bail!("a generated task does not parse: {e}\n{json}"),
        };
        Ok(Problem::new(task.clone(), robot.clone())
            .is_ok()
            .then_some((task, json)))
    };
    let mut last = String::from("no start the planner accepts");
    for _ in 0..MAX_DRAWS {
        let start: [f64; 6] = std::array::from_fn(|c| rng.random_range(lo[c]..=hi[c]));
        let start = start.map(round);
        if accepted(start, start, 10.0)?.is_none() {
            continue;
        }
        for _ in 0..MAX_GOALS {
            let mut goal: [f64; 6] = std::array::from_fn(|c| rng.random_range(lo[c]..=hi[c]));
            if !kind.varied {
                goal[3..].copy_from_slice(&start[3..]);
            }
            let goal = goal.map(round);
            let moved = (0..3)
                .map(|c| (goal[c] - start[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            let turned = (3..6)
                .map(|c| (goal[c] - start[c]).abs())
                .fold(0.0, f64::max);
            if moved < m.min_move && turned < MIN_TURN {
                continue;
            }
            let t = travel_time(robot, &start, &goal, &(m.limits)());
            match accepted(start, goal, t)? {
                Some((task, json)) => return Ok((task, serde_json::to_string_pretty(&json)?)),
                None => last = "no goal the planner accepts with the last start".into(),
            }
        }
    }
    bail!("no valid task in {MAX_DRAWS} starts: {last}")
}

/// Goals drawn per accepted start before a new start is drawn.
const MAX_GOALS: usize = 200;

/// Poses are written with 4 decimals (0.1 mm, 0.006°), so the task file is the task.
fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// A travel time for the move: twice the bang-bang rest-to-rest time of the leg that
/// moves most (`l̇_max`, `l̈_max`), rounded up to 0.5 s and at least 1 s — a fixed time a
/// plan can keep with room; a free time ranges over `[t/20, 4t]`.
fn travel_time(robot: &Robot, start: &[f64; 6], goal: &[f64; 6], limits: &Value) -> f64 {
    let lengths = |x: &[f64; 6]| {
        robot
            .kinematics(&nalgebra::Vector6::from(*x))
            .map(|k| k.legs.iter().map(|l| l.length).collect::<Vec<_>>())
            .unwrap_or_default()
    };
    let (a, b) = (lengths(start), lengths(goal));
    let dl = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let v = limits["ldot_max"].as_f64().unwrap_or(1.0);
    let acc = limits["lddot_max"].as_f64().unwrap_or(1.0);
    // Bang-bang: triangular when the peak speed stays under v, trapezoidal otherwise.
    let bang = if dl * acc <= v * v {
        2.0 * (dl / acc).sqrt()
    } else {
        dl / v + v / acc
    };
    ((2.0 * bang) * 2.0).ceil().max(2.0) / 2.0
}

/// The task file of a generated task (robot path absolute).
fn task_json(
    m: &Machine,
    robot_path: &Path,
    kind: Kind,
    start: [f64; 6],
    goal: [f64; 6],
    t: f64,
) -> Value {
    let cost = match kind.cost {
        CostKind::Force => json!("force"),
        CostKind::Time => json!("time"),
        CostKind::Energy => json!("energy"),
        CostKind::Mixed(mu) => json!({"mixed": {"mu": mu}}),
    };
    let time = if kind.free_time {
        // Wide enough that no optimum sits on a bound the generator chose: no motion is
        // faster than the bang-bang time of the leg that moves most, about t/4.
        json!({"free": {"min": t / 20.0, "max": 4.0 * t}})
    } else {
        json!({"fixed": t})
    };
    let mut v = json!({
        "robot": robot_path.display().to_string(),
        "start": start,
        "goal": goal,
        "limits": (m.limits)(),
        "time": time,
        "orientation": if kind.varied { "varied" } else { "constant" },
        "cost": cost,
        "seed": 1,
    });
    if kind.time_optimal {
        v["timing"] = json!("time-optimal");
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::workspace_root;

    /// Twenty tasks per robot (two cycles of the kinds).
    fn twenty(seed: u64) -> Vec<Generated> {
        tasks(&workspace_root(), 20, seed).unwrap()
    }

    #[test]
    fn generated_tasks_are_valid_apart_and_cover_every_kind() {
        let all = twenty(11);
        assert_eq!(all.len(), 40);
        for g in &all {
            // What a user's file goes through: the text parses and the planner accepts
            // it (reachable ends inside every machine limit, holdable, one det sign).
            let reparsed = Task::parse(&g.json).unwrap();
            let robot = Robot::from_file(&reparsed.robot).unwrap();
            let p =
                Problem::new(reparsed, robot.clone()).unwrap_or_else(|e| panic!("{}: {e}", g.name));
            // The same det sign at both ends, independently of Problem::new.
            let det = |x: [f64; 6]| {
                robot
                    .inverse_dynamics(
                        &nalgebra::Vector6::from(x),
                        &nalgebra::Vector6::zeros(),
                        &nalgebra::Vector6::zeros(),
                    )
                    .unwrap()
                    .det_jacobian
            };
            assert_eq!(
                det(g.task.start).signum(),
                det(g.task.goal).signum(),
                "{}",
                g.name
            );
            assert_eq!(det(g.task.start).signum(), p.det_sign(), "{}", g.name);
            let m = MACHINES
                .iter()
                .find(|m| g.name.starts_with(m.name))
                .unwrap();
            let moved = (0..3)
                .map(|c| (g.task.goal[c] - g.task.start[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            let turned = (3..6)
                .map(|c| (g.task.goal[c] - g.task.start[c]).abs())
                .fold(0.0, f64::max);
            // The rounding to 1e-4 can move a pose by 5e-5 per coordinate.
            assert!(
                moved >= m.min_move - 1e-3 || turned >= MIN_TURN - 1e-3,
                "{}",
                g.name
            );
            // No search keys: the task states the problem only.
            let v: Value = serde_json::from_str(&g.json).unwrap();
            for key in [
                "search",
                "optimizer",
                "refine",
                "control_points",
                "resolution",
            ] {
                assert!(v.get(key).is_none(), "{} sets {key}", g.name);
            }
        }
        for m in &MACHINES {
            let mine: Vec<&Generated> = all.iter().filter(|g| g.name.starts_with(m.name)).collect();
            let has = |f: &dyn Fn(&Kind) -> bool| mine.iter().any(|g| f(&g.kind));
            assert!(has(&|k| k.cost == CostKind::Force));
            assert!(has(&|k| k.cost == CostKind::Time));
            assert!(has(&|k| k.cost == CostKind::Energy));
            assert!(has(&|k| matches!(k.cost, CostKind::Mixed(_))));
            assert!(has(&|k| k.varied) && has(&|k| !k.varied));
            assert!(has(&|k| k.free_time) && has(&|k| !k.free_time));
            assert!(has(&|k| k.time_optimal) && has(&|k| !k.time_optimal));
            // Varied-orientation tasks do turn, so the two orientations differ in kind.
            assert!(mine.iter().any(|g| g.kind.varied
                && (3..6).any(|c| (g.task.goal[c] - g.task.start[c]).abs() > 1e-3)));
        }
    }

    #[test]
    fn the_generator_seed_decides_the_tasks() {
        let a = tasks(&workspace_root(), 3, 5).unwrap();
        let b = tasks(&workspace_root(), 3, 5).unwrap();
        let c = tasks(&workspace_root(), 3, 6).unwrap();
        let texts = |v: &[Generated]| v.iter().map(|g| g.json.clone()).collect::<Vec<_>>();
        assert_eq!(texts(&a), texts(&b));
        assert_ne!(texts(&a), texts(&c));
        // Task i does not depend on N: the first three of twenty are these three.
        let longer = tasks(&workspace_root(), 5, 5).unwrap();
        let firsts: Vec<String> = longer
            .iter()
            .filter(|g| !g.name.ends_with("-04") && !g.name.ends_with("-05"))
            .map(|g| g.json.clone())
            .collect();
        assert_eq!(firsts, texts(&a));
    }
}
