//! The robot as a MuJoCo model (MJCF XML).
//!
//! Tree: `worldbody` holds the base (fixed geoms at the base joints `a_i`), the platform
//! (a free body whose frame is the B frame, origin at its centre of gravity) and six leg
//! chains `legI_lower` (at `a_i`, two hinges = the universal joint) → `legI_upper` (a slide
//! joint along the leg = the actuated prismatic joint). Each chain is closed at the
//! platform joint by a `connect` equality constraint between the site `legI_top` (on the
//! upper segment, `l_i2` along the leg from its origin) and the site `platform_jointI`
//! (at `b_i` on the platform): a ball joint, as in the dynamics model.
//!
//! Joint coordinates: `legI_u1`, `legI_u2` are the universal joint's angles about its first
//! axis (fixed in N) and its second axis (`first_axis × leg`), both zero when the leg points
//! along the robot file's `base_joint.neutral` (or, without one, along its direction at the
//! reference pose); `legI_slide` is the stroke `l_i1 = l_i − l_i2`, m. The XML describes the
//! model at the reference pose (`qpos0` closes every loop).

use dynamics::Robot;
use dynamics::nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3, Vector6};
use geometry::rotation_zyx;
use planner::{LengthMeasure, Limits};
use std::fmt::Write;

use crate::frames::VizError;

/// A leg's base (universal) joint as the robot file mounts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseJoint {
    /// The first axis, a unit vector fixed in N (default `[0, 0, 1]`).
    pub first_axis: Vector3<f64>,
    /// The leg direction at zero joint angles, unit vector in N, if the file gives one.
    pub neutral: Option<Vector3<f64>>,
    /// Bounds (rad) on the two joint angles measured from `neutral`, if given.
    pub max_angles: Option<[f64; 2]>,
}

impl Default for BaseJoint {
    fn default() -> Self {
        BaseJoint {
            first_axis: Vector3::z(),
            neutral: None,
            max_angles: None,
        }
    }
}

/// The base joints' mounting as the model needs it, from the robot's own joints (read
/// and validated once, by the robot loader: unit axes, a neutral direction off the first
/// axis, angle limits only with a neutral direction).
pub fn base_joints(robot: &Robot) -> [BaseJoint; 6] {
    std::array::from_fn(|i| {
        let j = &robot.legs()[i].base_joint;
        BaseJoint {
            first_axis: j.first_axis,
            neutral: j.neutral,
            max_angles: j.max_angles,
        }
    })
}

/// The leg frame of a universal joint with first axis `first_axis` (unit) when the leg
/// points along `direction`: columns x = the unit leg direction, y = `first_axis × x`
/// normalised (the joint's second axis), z = x × y. For `first_axis = [0,0,1]` this is the
/// dynamics crate's `Rz(α) Ry(β)`.
///
/// # Errors
/// [`VizError::Field`] (field `direction`) when the direction is zero, not finite, or
/// within 1e-9 rad of the first axis (the joint's angles are not unique there).
pub fn leg_frame(
    first_axis: &Vector3<f64>,
    direction: &Vector3<f64>,
) -> Result<Matrix3<f64>, VizError> {
    let n = direction.norm();
    let bad = |problem: String| VizError::Field {
        field: "direction".into(),
        problem,
    };
    if !(n.is_finite() && n > 0.0) {
        return Err(bad(format!("{direction:?} has no usable direction")));
    }
    let x = direction / n;
    let y = first_axis.cross(&x);
    if !(y.norm() >= 1e-9) {
        return Err(bad(format!(
            "{:?} is along the universal joint's first axis {:?}",
            x.as_slice(),
            first_axis.as_slice()
        )));
    }
    let y = y.normalize();
    Ok(Matrix3::from_columns(&[x, y, x.cross(&y)]))
}

/// Angles `(q1, q2)` of the universal joint that turn the zero frame `zero` (a
/// [`leg_frame`]) so that its x axis points along the unit vector `u`:
/// `frame(q) = Rot(a, q1) · zero · Rot(y, q2)`.
fn joint_angles(a: &Vector3<f64>, zero: &Matrix3<f64>, u: &Vector3<f64>) -> (f64, f64) {
    let (x0, z0) = (zero.column(0).into_owned(), zero.column(2).into_owned());
    // a = cx x0 + cz z0 with cz > 0 (a ⟂ y0), so a·u = cos(q2 + atan2(cz, cx)).
    let phi = a.dot(&z0).atan2(a.dot(&x0));
    let q2 = a.dot(u).clamp(-1.0, 1.0).acos() - phi;
    let w = q2.cos() * x0 - q2.sin() * z0;
    let (wp, up) = (w - a * a.dot(&w), u - a * a.dot(u));
    let q1 = a.dot(&wp.cross(&up)).atan2(wp.dot(&up));
    (q1, q2)
}

/// What the robot file alone does not say.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfOptions {
    /// The pose `[px, py, pz, ψ, θ, φ]` the model is written in (its `qpos0`).
    pub reference_pose: Vector6<f64>,
    /// The base joints' mounting, from [`base_joints`].
    pub base_joints: [BaseJoint; 6],
    /// The task's limits: the stroke range of each slide joint (from `l_min`, `l_max`) and
    /// the actuators' `ctrlrange` (±`f_max`). `None`: unlimited.
    pub limits: Option<Limits>,
    /// Integration step, s.
    pub timestep: f64,
    /// Model name.
    pub name: String,
}

/// A number as MJCF text: round-trip exact, without long runs of zeros.
fn num(x: f64) -> String {
    if x.abs() < 1e-15 {
        "0".into()
    } else if x.abs() < 1e-4 || x.abs() >= 1e9 {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

fn quat(r: &Matrix3<f64>) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    format!("{} {} {} {}", num(q.w), num(q.i), num(q.j), num(q.k))
}

/// `fullinertia` order: Ixx Iyy Izz Ixy Ixz Iyz.
fn full_inertia(i: &Matrix3<f64>) -> String {
    format!(
        "{} {} {} {} {} {}",
        num(i[(0, 0)]),
        num(i[(1, 1)]),
        num(i[(2, 2)]),
        num(i[(0, 1)]),
        num(i[(0, 2)]),
        num(i[(1, 2)])
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "- -")
}

/// The MJCF XML of `robot` (see the module docs for the tree and the joint coordinates).
///
/// # Errors
/// [`VizError::Field`] when a leg at the reference pose lies along its universal joint's
/// first axis, or an option is not finite/positive.
pub fn mjcf(robot: &Robot, opts: &MjcfOptions) -> Result<String, VizError> {
    if !(opts.timestep.is_finite() && opts.timestep > 0.0) {
        return Err(VizError::Field {
            field: "timestep".into(),
            problem: format!("must be positive, got {}", opts.timestep),
        });
    }
    let x = &opts.reference_pose;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(VizError::Field {
            field: "reference pose".into(),
            problem: "is not finite".into(),
        });
    }
    let p = Vector3::new(x[0], x[1], x[2]);
    let r = rotation_zyx(x[3], x[4], x[5]);
    let base = robot.base_points();
    let plat = robot.platform_points();
    let legs = robot.legs();
    // Drawing sizes only (geoms carry no mass: inertias are explicit).
    let span = base
        .iter()
        .chain(plat.iter())
        .map(|v| v.norm())
        .fold(0.0, f64::max)
        .max(0.1);
    let radius = 0.02 * span;

    let mut s = String::new();
    let w = &mut s;
    let g = robot.gravity();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        w,
        "<mujoco model=\"{}\">\n  \
<!-- Written by `stewart export-mjcf` (crate stewart-viz); see docs/mujoco.md. SI units, radians.\n       \
Joint coordinates: legI_u1/legI_u2 = universal-joint angles about its first axis (fixed in N)\n       \
and second axis (first_axis x leg), zero along base_joint.neutral (or the leg's direction at\n       \
the reference pose); legI_slide = stroke l_i1 = l_i - l_i2. qpos0 is the reference pose\n       \
[{}], where every loop is closed. Actuator legI: force f_i along the leg (f_i > 0 extends). -->",
        xml_escape(&opts.name),
        x.iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        w,
        "  <!-- inertiafromgeom=false: every body's mass, centre of gravity and inertia come from the\n       \
robot file (<inertial>); the geoms are drawings only. -->\n  \
<compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>"
    );
    let _ = writeln!(
        w,
        "  <!-- RK4 at {} s: the plan is smooth and slow next to this step, so a fourth-order\n       \
explicit method follows it closely; there is no joint damping or contact that would\n       \
call for an implicit integrator. Contacts are off: legs, base and platform are\n       \
idealised and may pass through each other, as in the dynamics model. -->\n  \
<option timestep=\"{}\" integrator=\"RK4\" gravity=\"{}\">\n    <flag contact=\"disable\"/>\n  </option>",
        opts.timestep,
        opts.timestep,
        v3(g)
    );
    let _ = writeln!(
        w,
        "  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>\n  \
<default><geom contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.65 1\"/></default>\n  <worldbody>\n    \
<light name=\"sun\" pos=\"{} {} {}\" dir=\"0 0 -1\" directional=\"true\"/>",
        p.x,
        p.y,
        p.z + 3.0 * span
    );
    for (i, a) in base.iter().enumerate() {
        let _ = writeln!(
            w,
            "    <geom name=\"base_joint{}\" type=\"sphere\" pos=\"{}\" size=\"{}\" rgba=\"0.3 0.3 0.35 1\"/>",
            i + 1,
            v3(a),
            1.5 * radius
        );
    }
    // Platform: free body in the B frame.
    let _ = writeln!(
        w,
        "    <body name=\"platform\" pos=\"{}\" quat=\"{}\">\n      <freejoint name=\"platform\"/>\n      \
<inertial pos=\"0 0 0\" mass=\"{}\" fullinertia=\"{}\"/>",
        v3(&p),
        quat(&r),
        robot.platform_mass(),
        full_inertia(robot.platform_inertia())
    );
    for (i, b) in plat.iter().enumerate() {
        let next = &plat[(i + 1) % 6];
        let _ = writeln!(
            w,
            "      <geom name=\"platform_edge{}\" type=\"capsule\" fromto=\"{} {}\" size=\"{}\" rgba=\"0.2 0.45 0.8 1\"/>\n      \
<site name=\"platform_joint{}\" pos=\"{}\" size=\"{}\"/>",
            i + 1,
            v3(b),
            v3(next),
            radius,
            i + 1,
            v3(b),
            1.2 * radius
        );
    }
    let _ = writeln!(w, "    </body>");
    for (i, ((a, b), leg)) in base.iter().zip(plat).zip(legs).enumerate() {
        let bj = &opts.base_joints[i];
        let d = p + r * b - a;
        let leg_no = i + 1;
        let frame = leg_frame(&bj.first_axis, &d).map_err(|e| VizError::Field {
            field: format!("legs[{i}]"),
            problem: format!("at the reference pose: {e}"),
        })?;
        let l = d.norm();
        let l2 = leg.upper_length;
        let stroke = l - l2;
        let zero = match bj.neutral {
            Some(n) => leg_frame(&bj.first_axis, &n)?,
            None => frame,
        };
        let (r1, r2) = joint_angles(&bj.first_axis, &zero, &(d / l));
        let (r1, r2, stroke_text) = (num(r1), num(r2), num(stroke));
        let a_local = frame.transpose() * bj.first_axis;
        let range = |k: usize| match bj.max_angles {
            Some(m) => format!(" range=\"{} {}\"", -m[k], m[k]),
            None => String::new(),
        };
        let (lo, up) = (&leg.lower, &leg.upper);
        let _ = writeln!(
            w,
            "    <body name=\"leg{leg_no}_lower\" pos=\"{}\" quat=\"{}\">\n      \
<joint name=\"leg{leg_no}_u1\" type=\"hinge\" axis=\"{}\" ref=\"{r1}\"{}/>\n      \
<joint name=\"leg{leg_no}_u2\" type=\"hinge\" axis=\"0 1 0\" ref=\"{r2}\"{}/>\n      \
<inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>\n      \
<geom name=\"leg{leg_no}_lower\" type=\"capsule\" fromto=\"0 0 0 {} 0 0\" size=\"{}\" rgba=\"0.85 0.55 0.2 1\"/>",
            v3(a),
            quat(&frame),
            v3(&a_local),
            range(0),
            range(1),
            v3(&lo.com),
            lo.mass,
            full_inertia(&lo.inertia_com),
            0.5 * l,
            1.3 * radius
        );
        let slide_range = match &opts.limits {
            Some(lim) => {
                let off = match lim.length_applies_to {
                    LengthMeasure::Leg => l2,
                    LengthMeasure::Stroke => 0.0,
                };
                format!(" range=\"{} {}\"", lim.l_min - off, lim.l_max - off)
            }
            None => String::new(),
        };
        let _ = writeln!(
            w,
            "      <body name=\"leg{leg_no}_upper\" pos=\"{stroke_text} 0 0\">\n        \
<joint name=\"leg{leg_no}_slide\" type=\"slide\" axis=\"1 0 0\" ref=\"{stroke_text}\"{slide_range}/>\n        \
<inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>\n        \
<geom name=\"leg{leg_no}_upper\" type=\"capsule\" fromto=\"0 0 0 {l2} 0 0\" size=\"{}\" rgba=\"0.9 0.8 0.3 1\"/>\n        \
<site name=\"leg{leg_no}_top\" pos=\"{l2} 0 0\" size=\"{}\"/>\n      </body>\n    </body>",
            v3(&up.com),
            up.mass,
            full_inertia(&up.inertia_com),
            0.8 * radius,
            1.2 * radius
        );
    }
    let _ = writeln!(
        w,
        "  </worldbody>\n  \
<!-- The loops: a ball joint at each platform joint, a connect constraint between two sites.\n       \
MuJoCo's constraints are soft: with the default solimp (impedance 0.9-0.95) 5-10 % of the\n       \
unconstrained acceleration leaks through, which at a rest pose of the chapter robot moves\n       \
the platform at 0.47 m/s^2 under the plan's own static forces. solimp 0.9999 (the\n       \
largest MuJoCo allows) cuts that below 5e-4 m/s^2. solref time constant = 4 steps: MuJoCo\n       \
needs at least 2 steps for a stable constraint; 4 pulls drift back within a few ms. -->\n  <equality>"
    );
    let solref = 4.0 * opts.timestep;
    for i in 1..=6 {
        let _ = writeln!(
            w,
            "    <connect name=\"leg{i}_platform\" site1=\"leg{i}_top\" site2=\"platform_joint{i}\" solref=\"{solref} 1\" solimp=\"0.9999 0.9999 0.001\"/>"
        );
    }
    let _ = writeln!(w, "  </equality>\n  <actuator>");
    for i in 1..=6 {
        let ctrl = match &opts.limits {
            Some(lim) => format!(" ctrlrange=\"{} {}\"", -lim.f_max, lim.f_max),
            None => String::new(),
        };
        let _ = writeln!(
            w,
            "    <motor name=\"leg{i}\" joint=\"leg{i}_slide\" gear=\"1\"{ctrl}/>"
        );
    }
    let _ = writeln!(w, "  </actuator>\n</mujoco>");
    Ok(s)
}
