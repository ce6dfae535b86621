//! `stewart fk`: the platform pose of six leg lengths (forward kinematics), on the branch
//! of a seed pose.
//!
//! Units as everywhere in the CLI (and `export-mjcf --pose`): m and rad. The lengths are
//! the whole legs `l_i`, base joint centre to platform joint centre (the `l1..l6`
//! columns of `trajectory.csv`), not the strokes.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result};
use dynamics::ForwardKinematicsError;
use dynamics::nalgebra::Vector6;

use crate::output;

/// Run the command.
pub(crate) fn run(
    robot_path: &Path,
    lengths: &[f64],
    near: &[f64],
    json: bool,
) -> Result<ExitCode> {
    let robot = dynamics::Robot::from_file(robot_path)
        .with_context(|| format!("in robot {}", robot_path.display()))?;
    anyhow::ensure!(
        near.len() == 6,
        "--near: expected six numbers px,py,pz,psi,theta,phi (m, rad), got {}",
        near.len()
    );
    let seed = Vector6::from_column_slice(near);
    let fk = robot.forward_kinematics(lengths, &seed).map_err(|e| {
        // Say which option holds the bad value; a failure to solve is about both.
        let option = match e {
            ForwardKinematicsError::WrongCount { .. }
            | ForwardKinematicsError::NonFiniteLength { .. }
            | ForwardKinematicsError::NonPositiveLength { .. } => "--lengths",
            ForwardKinematicsError::NonFiniteSeed { .. }
            | ForwardKinematicsError::SingularSeed { .. } => "--near",
            _ => "--lengths from --near",
        };
        anyhow::Error::new(e).context(format!("{option} on robot {}", robot_path.display()))
    })?;
    let pose: [f64; 6] = fk.pose.into();
    let text = if json {
        let value = serde_json::json!({
            "pose": pose,
            "residual": fk.residual,
            "iterations": fk.iterations,
            "det_jacobian": fk.det_jacobian,
            "pivot_ratio": fk.pivot_ratio,
        });
        format!("{value}\n")
    } else {
        // `{:?}` prints the shortest text that reads back to the same f64.
        format!(
            "pose: px {:?} m, py {:?} m, pz {:?} m, psi {:?} rad, theta {:?} rad, phi {:?} rad\n\
             residual: {:e} m (largest |l_i(pose) - l_i|)\n\
             iterations: {}\n\
             det(Jacob): {:e} (the seed's sign), pivot ratio {:.3e}\n",
            pose[0],
            pose[1],
            pose[2],
            pose[3],
            pose[4],
            pose[5],
            fk.residual,
            fk.iterations,
            fk.det_jacobian,
            fk.pivot_ratio
        )
    };
    output::print(&text)?;
    Ok(ExitCode::SUCCESS)
}
