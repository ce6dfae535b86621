//! A robot without joint mountings, joint limits or leg radii plans exactly as before they
//! existed: the pseudo-cost of fixed decision vectors is bit-identical to the values
//! recorded with commit `3bdf78a` on the chapter robot as it then shipped (now
//! `data/robots/chapter-no-spin.json`).

mod common;

use planner::{Problem, Task};

fn problem(task: &str) -> Problem {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/");
    let mut t = Task::from_file(format!("{root}tasks/{task}.json")).unwrap();
    t.robot = format!("{root}robots/{ROBOT}").into();
    // The settings of the recording (the search box and node margin whose defaults changed
    // with the continuous-feasibility work): the evaluation itself must not have changed.
    t.search.kind = Some(planner::SearchBox::Margin);
    t.resolution.node_margin = 0.05;
    // ... and the time plan's t_f priced as the decision's coordinate (the closed-form
    // travel time came later, and changes the time cost's evaluation on purpose).
    t.search.closed_form_time = false;
    let robot = dynamics::Robot::from_file(&t.robot).unwrap();
    Problem::new(t, robot).unwrap()
}

#[test]
fn robot_without_joint_fields_evaluates_bit_identically_to_before() {
    let got = [
        common::fingerprint(&problem("force-constant"), 5, false),
        common::fingerprint(&problem("force-varied"), 5, false),
        common::fingerprint(&problem("time"), 5, false),
    ];
    eprintln!("fingerprints: {got:#018x?}");
    assert_eq!(got, WANT);
}

const ROBOT: &str = "chapter-no-spin.json";
const WANT: [u64; 3] = [
    0x7206_23ca_ec4d_f9d4,
    0xf57a_db43_b966_84da,
    0x35b7_d9eb_f4f0_d78d,
];
