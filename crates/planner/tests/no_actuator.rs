//! A robot without `actuator` data plans exactly as before the actuator model existed:
//! the evaluations of fixed decision vectors on the shipped robots, with their actuator
//! data removed, are bit-identical to the values recorded before it (commit `794af93`).

mod common;

use planner::{Problem, Task};

fn strip(v: &mut serde_json::Value) {
    let o = v.as_object_mut().unwrap();
    o.remove("actuator");
    for leg in o.get_mut("legs").unwrap().as_array_mut().unwrap() {
        leg.as_object_mut().unwrap().remove("actuator");
    }
}

fn problem(task: &str) -> Problem {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/");
    let mut t = Task::from_file(format!("{root}tasks/{task}.json")).unwrap();
    // The recording predates the workspace box and the 1 % node margin (issue 9): pin the
    // box and margin it was made with, so the comparison isolates the actuator model.
    t.search.kind = Some(planner::SearchBox::Margin);
    t.resolution.node_margin = 0.05;
    // And its 8 control points (`time-optimal.json` has 10 since issue 10's swarm-shape
    // measurement; the other tasks have the default 8).
    t.control_points = 8;
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&t.robot).unwrap()).unwrap();
    strip(&mut v);
    let robot = dynamics::Robot::from_json_str(&v.to_string()).unwrap();
    Problem::new(t, robot).unwrap()
}

#[test]
fn shipped_robots_without_actuator_data_evaluate_bit_identically_to_before() {
    let got = [
        common::fingerprint(&problem("energy"), 7, true),
        common::fingerprint(&problem("mixed-0.6"), 7, true),
        common::fingerprint(&problem("time-optimal"), 7, true),
        common::fingerprint(&problem("hexapod-twist"), 7, true),
    ];
    eprintln!("fingerprints: {got:#018x?}");
    assert_eq!(got, WANT);
}

const WANT: [u64; 4] = [
    0x0d19_ae0d_16b4_5910,
    0xa0af_67fe_b104_a504,
    // Re-recorded when a path with no timing came to be priced by the factor on its
    // force limits that would give it one (`timing/relaxation.rs`, stop 32): all five
    // decisions of `time-optimal` cross the singularity and have no timing (was
    // 0xd655_7605_9d75_ba8a).
    0xc78e_a0e0_54c2_6f16,
    // Re-recorded when the node margin stopped at the ends' values (issue 9,
    // `Problem::tightened_limits`): the twist's goal has a leg within the 5 % margin of
    // `l_max`, so its end nodes were priced before (was 0x7030_12a8_affc_1abb). The other
    // two are still the recording from before the actuator model.
    0x0405_8866_84b8_adad,
];
