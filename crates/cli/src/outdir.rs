//! The output directory of `stewart plan`, replaced as a whole so that `trajectory.csv`
//! and `summary.json` always belong to the same plan.
//!
//! The new files are written (and synced) into a staging directory created beside the
//! target, before anything of the target changes. The staging directory then takes the
//! target's place in one step: on Linux `renameat2(RENAME_EXCHANGE)` swaps the two
//! directories atomically; where the file system cannot exchange, the old directory is
//! renamed aside and the new one renamed into place (two renames: a crash between them
//! leaves the target missing with the old pair intact beside it, never a mixed pair).
//! Because the whole directory is replaced, the target must be new or hold nothing but a
//! previous plan's two files; anything else is refused before the optimisation starts,
//! and so is a target whose parent is not writable (the staging directory is created up
//! front).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

use crate::output;

/// Files a plan directory holds.
pub(crate) const PLAN_FILES: [&str; 2] = [planner::TRAJECTORY_FILE, planner::SUMMARY_FILE];

/// Read a plan directory as every command that reads one does: `trajectory.csv` checked
/// against `summary.json`'s record of it ([`planner::read_plan_dir`]); the warning about
/// a summary without the record goes to standard error.
///
/// # Errors
/// A file missing or unreadable, or a `trajectory.csv` that is not the one recorded,
/// naming what differs.
pub(crate) fn read_plan(dir: &Path) -> Result<planner::PlanDir> {
    let plan =
        planner::read_plan_dir(dir).with_context(|| format!("plan directory {}", dir.display()))?;
    for w in &plan.warnings {
        output::warn(w);
    }
    Ok(plan)
}

/// A staged output directory (removed on drop unless committed).
#[derive(Debug)]
pub(crate) struct StagedDir {
    target: PathBuf,
    staging: Option<tempfile::TempDir>,
}

impl StagedDir {
    /// Check that `target` can be replaced and create the staging directory beside it.
    ///
    /// # Errors
    /// `target` is not a directory, holds other entries than a plan's files, or its
    /// parent cannot be created or written.
    pub(crate) fn prepare(target: &Path) -> Result<Self> {
        let name = target.file_name().with_context(|| {
            format!(
                "--out {} must name a directory (not `.`, `..` or `/`)",
                target.display()
            )
        })?;
        if let Ok(meta) = std::fs::symlink_metadata(target) {
            if !meta.is_dir() {
                bail!("--out {} exists and is not a directory", target.display());
            }
            let mut other = Vec::new();
            for entry in std::fs::read_dir(target)
                .with_context(|| format!("--out {}: cannot list it", target.display()))?
            {
                let entry = entry.with_context(|| format!("listing {}", target.display()))?;
                let file_name = entry.file_name().to_string_lossy().into_owned();
                let is_file = entry.file_type().is_ok_and(|t| t.is_file());
                if !(is_file && PLAN_FILES.contains(&file_name.as_str())) {
                    other.push(file_name);
                }
            }
            if !other.is_empty() {
                other.sort();
                bail!(
                    "--out {} holds {} besides a plan's trajectory.csv and summary.json \
                     (the directory is replaced as a whole): give a new directory or a \
                     previous plan's",
                    target.display(),
                    other
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).with_context(|| {
            format!(
                "--out {}: cannot create {}",
                target.display(),
                parent.display()
            )
        })?;
        let staging = output::like_a_new_file(
            tempfile::Builder::new().prefix(&format!(".{}.stewart-", name.to_string_lossy())),
            0o777,
        )
        .tempdir_in(&parent)
        .with_context(|| {
            format!(
                "--out {}: cannot write in {}",
                target.display(),
                parent.display()
            )
        })?;
        Ok(Self {
            target: target.to_path_buf(),
            staging: Some(staging),
        })
    }

    fn staging(&self) -> &Path {
        self.staging.as_ref().expect("present until commit").path()
    }

    /// Write one file into the staging directory (synced to disk).
    ///
    /// # Errors
    /// Any I/O error, naming the file.
    pub(crate) fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        use std::io::Write;
        let path = self.staging().join(name);
        (|| {
            let mut f = std::fs::File::create(&path)?;
            f.write_all(bytes)?;
            f.sync_all()
        })()
        .with_context(|| format!("writing {} (nothing written to --out)", path.display()))
    }

    /// The end of a command that wrote a result pair: print `text` to standard output,
    /// then commit (so a failing standard output, e.g. a full disk, leaves nothing
    /// written; a reader that went away, `| head`, is no reason to throw the result away),
    /// then, if the dense check found the result infeasible, say so on standard error with
    /// its `violations` and return exit code 3. `what` names the result ("planned
    /// trajectory").
    pub(crate) fn finish(
        self,
        text: &str,
        what: &str,
        feasible: bool,
        violations: &[String],
    ) -> Result<ExitCode> {
        match output::print(text) {
            Err(e) if !output::is_broken_pipe(&e) => return Err(e),
            _ => {}
        }
        self.commit()?;
        if !feasible {
            output::warn(&format!("WARNING: the {what} is NOT feasible:"));
            for v in violations {
                output::warn(&format!("  - {v}"));
            }
            return Ok(ExitCode::from(output::EXIT_INFEASIBLE));
        }
        Ok(ExitCode::SUCCESS)
    }

    /// Put the staged directory in the target's place (see the module docs).
    ///
    /// # Errors
    /// The renames failed; the target is then unchanged.
    pub(crate) fn commit(mut self) -> Result<()> {
        let staging = self.staging.take().expect("present until commit").keep();
        let result = swap_into_place(&staging, &self.target);
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        result.with_context(|| {
            format!(
                "replacing {} (it is unchanged; nothing written)",
                self.target.display()
            )
        })
    }
}

/// Move `staging` to `target`; `staging` is gone afterwards whatever the outcome's kind.
fn swap_into_place(staging: &Path, target: &Path) -> std::io::Result<()> {
    if std::fs::symlink_metadata(target).is_err() {
        return std::fs::rename(staging, target);
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        if renameat_with(CWD, staging, CWD, target, RenameFlags::EXCHANGE).is_ok() {
            // `staging` now holds the previous plan.
            let _ = std::fs::remove_dir_all(staging);
            return Ok(());
        }
    }
    let aside = staging.with_extension("old");
    std::fs::rename(target, &aside)?;
    if let Err(e) = std::fs::rename(staging, target) {
        // Put the previous plan back.
        let _ = std::fs::rename(&aside, target);
        return Err(e);
    }
    let _ = std::fs::remove_dir_all(&aside);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(dir: &Path, name: &str) -> String {
        std::fs::read_to_string(dir.join(name)).unwrap()
    }

    fn old_plan(dir: &Path) -> PathBuf {
        let target = dir.join("out");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("trajectory.csv"), "old trajectory").unwrap();
        std::fs::write(target.join("summary.json"), "old summary").unwrap();
        target
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_second_write_leaves_the_old_pair_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let target = old_plan(dir.path());
        let staged = StagedDir::prepare(&target).unwrap();
        staged.write("trajectory.csv", b"new trajectory").unwrap();
        // A directory in the way of the second file makes its write fail.
        std::fs::create_dir(staged.staging().join("summary.json")).unwrap();
        let err = staged.write("summary.json", b"new summary").unwrap_err();
        assert!(format!("{err:#}").contains("nothing written"), "{err:#}");
        drop(staged);
        assert_eq!(read(&target, "trajectory.csv"), "old trajectory");
        assert_eq!(read(&target, "summary.json"), "old summary");
        // The staging directory is gone too.
        assert_eq!(entries(dir.path()), ["out"]);
    }

    #[test]
    fn commit_replaces_both_files_and_leaves_nothing_beside() {
        let dir = tempfile::tempdir().unwrap();
        let target = old_plan(dir.path());
        let staged = StagedDir::prepare(&target).unwrap();
        staged.write("trajectory.csv", b"new trajectory").unwrap();
        staged.write("summary.json", b"new summary").unwrap();
        // Until the commit, the old pair is what a reader sees.
        assert_eq!(read(&target, "summary.json"), "old summary");
        staged.commit().unwrap();
        assert_eq!(read(&target, "trajectory.csv"), "new trajectory");
        assert_eq!(read(&target, "summary.json"), "new summary");
        assert_eq!(entries(dir.path()), ["out"]);
        assert_eq!(entries(&target), ["summary.json", "trajectory.csv"]);
    }

    #[test]
    fn a_new_target_is_created_with_its_parents() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a/b/out");
        let staged = StagedDir::prepare(&target).unwrap();
        staged.write("summary.json", b"s").unwrap();
        staged.write("trajectory.csv", b"t").unwrap();
        staged.commit().unwrap();
        assert_eq!(read(&target, "summary.json"), "s");
        assert_eq!(entries(&dir.path().join("a/b")), ["out"]);
    }

    #[test]
    fn a_target_holding_other_files_or_unwritable_is_refused_up_front() {
        let dir = tempfile::tempdir().unwrap();
        let target = old_plan(dir.path());
        std::fs::write(target.join("notes.txt"), "mine").unwrap();
        let err = format!("{:#}", StagedDir::prepare(&target).unwrap_err());
        assert!(err.contains("`notes.txt`"), "{err}");
        // A plan file name that is a directory is not a plan's file either.
        let other = dir.path().join("other");
        std::fs::create_dir_all(other.join("summary.json")).unwrap();
        let err = format!("{:#}", StagedDir::prepare(&other).unwrap_err());
        assert!(err.contains("`summary.json`"), "{err}");
        // /proc refuses new directories even to root.
        let err = format!(
            "{:#}",
            StagedDir::prepare(Path::new("/proc/stewart-out")).unwrap_err()
        );
        assert!(err.contains("cannot write in /proc"), "{err}");
        let err = format!("{:#}", StagedDir::prepare(Path::new(".")).unwrap_err());
        assert!(err.contains("must name a directory"), "{err}");
    }
}
