"""A plan directory is read only when its ``trajectory.csv`` is the file its
``summary.json`` records: ``stewart.retime(PLAN_DIR, ...)`` refuses a cut or edited one
with a message naming what differs, as ``stewart retime`` does."""

import json
import shutil

import pytest

import stewart
from pyhelpers import REPO, ci_task, run_cli

NO_SPIN = REPO / "data" / "robots" / "chapter-no-spin.json"


@pytest.fixture(scope="module")
def planned(tmp_path_factory, stewart_bin):
    """The shipped minimum-time task (CI budget, 201 rows) planned by the CLI."""
    root = tmp_path_factory.mktemp("integrity")
    task = root / "task.json"
    task.write_text(json.dumps(ci_task("time", robot=str(NO_SPIN))))
    plan = root / "plan"
    cli = run_cli(stewart_bin, "plan", str(task), "--out", str(plan), "--seed", "7",
                  "--quiet", "--threads", "1")
    assert cli.returncode in (0, 3), cli.stderr
    return {"root": root, "task": task, "dir": plan}


def copy_with(planned, name, edit_csv=None, edit_summary=None):
    """A copy of the plan directory with its CSV bytes or summary dict edited."""
    d = planned["root"] / name
    shutil.copytree(planned["dir"], d)
    if edit_csv is not None:
        path = d / "trajectory.csv"
        path.write_bytes(edit_csv(path.read_bytes()))
    if edit_summary is not None:
        s = json.loads((d / "summary.json").read_text())
        edit_summary(s)
        (d / "summary.json").write_text(json.dumps(s))
    return d


def test_an_intact_plan_dir_is_read(planned):
    summary = json.loads((planned["dir"] / "summary.json").read_text())
    assert summary["trajectory"]["rows"] == 201
    r = stewart.retime(planned["dir"], planned["task"], grid=100)
    assert r.t[-1] == r.summary["t_f"]
    assert r.summary["trajectory"]["rows"] == len(r.t)


def test_a_truncated_plan_dir_raises_naming_what_differs(planned):
    d = copy_with(planned, "cut", edit_csv=lambda b: b[:5000])
    with pytest.raises(stewart.RetimeError) as err:
        stewart.retime(d, planned["task"], grid=100)
    msg = str(err.value)
    for part in ("rows: summary.json says 201", "last t (t_f)", "checksum", "possibly truncated"):
        assert part in msg, msg


def test_an_edit_of_the_same_length_is_caught_by_the_checksum(planned):
    def edit(b):
        mid = len(b) // 2
        at = mid + next(i for i, c in enumerate(b[mid:]) if chr(c).isdigit())
        digit = b"4" if b[at:at + 1] == b"3" else b"3"
        return b[:at] + digit + b[at + 1:]

    d = copy_with(planned, "edited", edit_csv=edit)
    with pytest.raises(stewart.RetimeError, match="checksum") as err:
        stewart.retime(d, planned["task"], grid=100)
    assert "rows:" not in str(err.value)


def test_a_summary_without_the_record_warns_and_a_missing_csv_is_named(planned):
    d = copy_with(planned, "old", edit_summary=lambda s: s.pop("trajectory"))
    with pytest.warns(UserWarning, match="no `trajectory` record"):
        stewart.retime(d, planned["task"], grid=100)
    (d / "trajectory.csv").unlink()
    with pytest.raises(FileNotFoundError, match="trajectory.csv"):
        stewart.retime(d, planned["task"], grid=100)
