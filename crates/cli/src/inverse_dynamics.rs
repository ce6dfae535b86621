//! `stewart inverse-dynamics`: forces, leg lengths, rates and accelerations along a
//! trajectory CSV, streamed row by row (constant memory).

use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use planner::trajectory::{TrajectoryError, evaluate_stream};

use crate::output;

/// Run the command.
pub(crate) fn run(robot_path: &Path, trajectory: &Path, out: Option<&Path>) -> Result<ExitCode> {
    let robot = dynamics::Robot::from_file(robot_path)
        .with_context(|| format!("robot file {}", robot_path.display()))?;
    let mut file = std::fs::File::open(trajectory)
        .with_context(|| format!("cannot open {}", trajectory.display()))?;
    let context = || format!("in {}", trajectory.display());
    // A cut file is refused before any row is printed. (The reader finds it too at the
    // end, for input that cannot be looked at up front, such as a pipe.)
    if last_byte(&mut file).is_some_and(|b| b != b'\n') {
        bail!(
            "in {}: its last line has no newline: the file is possibly truncated",
            trajectory.display()
        );
    }
    let input = BufReader::new(file);
    match out {
        Some(path) => {
            // The output goes to a temporary file beside `path`, renamed over it only when
            // every row succeeded: an error leaves nothing (and an unwritable --out is
            // found before any row is read).
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let tmp = output::like_a_new_file(
                tempfile::Builder::new().prefix(".stewart-inverse-dynamics-"),
                0o666,
            )
            .tempfile_in(dir)
            .with_context(|| {
                format!(
                    "--out {}: cannot write in {}",
                    path.display(),
                    dir.display()
                )
            })?;
            let mut writer = BufWriter::new(tmp);
            evaluate_stream(&robot, input, &mut writer).with_context(context)?;
            let tmp = writer
                .into_inner()
                .map_err(|e| e.into_error())
                .with_context(|| format!("writing {}", path.display()))?;
            tmp.as_file()
                .sync_all()
                .with_context(|| format!("writing {}", path.display()))?;
            tmp.persist(path)
                .map_err(|e| e.error)
                .with_context(|| format!("writing {}", path.display()))?;
        }
        None => {
            // Rows are printed as they are evaluated; an error stops the output (exit 1)
            // after the rows before it.
            let stdout = std::io::stdout().lock();
            let mut writer = BufWriter::new(stdout);
            match evaluate_stream(&robot, input, &mut writer) {
                Ok(_) => {}
                Err(TrajectoryError::Output(e)) => return Err(output::stdout_error(e)),
                Err(e) => {
                    // Show the rows before the error, then the error.
                    let _ = writer.flush();
                    return Err(e).with_context(context);
                }
            }
            writer.flush().map_err(output::stdout_error)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The last byte of a regular, non-empty file, the file left at its start; `None` for an
/// empty file or one that cannot seek (a pipe), left as it was.
fn last_byte(file: &mut std::fs::File) -> Option<u8> {
    let meta = file.metadata().ok()?;
    if !meta.is_file() || meta.len() == 0 {
        return None;
    }
    let mut b = [0u8; 1];
    file.seek(SeekFrom::End(-1)).ok()?;
    let read = file.read_exact(&mut b);
    file.seek(SeekFrom::Start(0)).ok()?;
    read.ok().map(|()| b[0])
}
