//! Exit codes and checked writes to the terminal: nothing in the CLI uses `print!`, whose
//! failure (a closed pipe, a full disk) panics.

use std::io::Write;

/// The exit-code table, shown by `--help` (the README has the same table).
pub(crate) const EXIT_CODES: &str = "\
Exit codes:
  0  success (also when the reader of standard output goes away, as in `| head`)
  1  error: bad input, I/O failure; nothing was written
  2  usage error (unknown option, missing argument)
  3  `plan` wrote its result, but the dense check found it infeasible
  130  `plan` stopped by Ctrl-C or SIGTERM; nothing was written";

/// Exit code of an error (nothing written).
pub(crate) const EXIT_ERROR: u8 = 1;
/// Exit code of a plan that was written but is infeasible.
pub(crate) const EXIT_INFEASIBLE: u8 = 3;
/// Exit code of a plan stopped by Ctrl-C or SIGTERM (128 + SIGINT, the shell's
/// convention); nothing was written.
pub(crate) const EXIT_INTERRUPTED: u8 = 130;

/// The reader of standard output closed it (`EPIPE`): not an error worth a message.
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed by its reader")]
pub(crate) struct BrokenPipe;

/// Whether an error (or one of its causes) is a closed standard output.
pub(crate) fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.is::<BrokenPipe>())
}

/// Turn an error writing standard output into [`BrokenPipe`] or a message naming it.
pub(crate) fn stdout_error(e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        anyhow::Error::new(BrokenPipe)
    } else {
        anyhow::Error::new(e).context("cannot write to standard output")
    }
}

/// Write `text` to standard output and flush it.
///
/// # Errors
/// [`BrokenPipe`] when the reader has gone, else the I/O error (e.g. a full disk).
pub(crate) fn print(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(stdout_error)
}

/// The report's line on `check.time_scaling` (none when the check has none): how much
/// slower and faster the plan's clock may run within the limits, and, when a clock 1 %
/// slow or fast would break one, a note that points to `limits.clock_tolerance`.
pub(crate) fn time_scaling_lines(check: &planner::DenseCheck) -> String {
    let Some(ts) = &check.time_scaling else {
        return String::new();
    };
    let pct = |k: f64| 100.0 * (k - 1.0);
    let slower = match ts.max_slowdown {
        None => String::from("any slower (every pose can be held at rest within f_max)"),
        Some(k) => format!("{:.2} % slower", pct(k)),
    };
    let mut text = format!(
        "  clock: within the limits up to {slower} and {:.2} % faster",
        pct(ts.max_speedup)
    );
    if let (Some(k), Some(b)) = (ts.max_slowdown, ts.slowdown_bound) {
        text += &format!(
            "; holding still at t = {:.2} s takes {:.0} N (leg {})",
            b.t, b.value, b.leg
        );
        if k < 1.01 {
            text += "\n  NOTE: a clock 1 % slow breaks f_max; \"limits\": {\"clock_tolerance\": 0.01} asks the timing to keep it";
        }
    }
    text.push('\n');
    text
}

/// A line on standard error. A failure to write it is ignored: there is nowhere left to
/// report it, and it must not turn into a panic.
pub(crate) fn warn(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
}

/// Temporary files and directories are private (0600/0700) by default; ours become the
/// user's output, so they get `mode` less the umask, as `File::create` and `create_dir`
/// would give.
pub(crate) fn like_a_new_file<'a, 'b>(
    builder: &'b mut tempfile::Builder<'a, 'a>,
    mode: u32,
) -> &'b mut tempfile::Builder<'a, 'a> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(mode))
    }
    #[cfg(not(unix))]
    {
        let _ = mode;
        builder
    }
}
