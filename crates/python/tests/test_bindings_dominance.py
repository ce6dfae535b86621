"""``{"time-optimal": {"dominate_uniform": true}}`` from Python: the same plan as the CLI
gives, and never slower nor costlier in energy than the uniform-clock plan."""

import json

import stewart
from pyhelpers import ci_task, run_cli

# The option at a CI budget: coarse timing grids and a small mixed-cost programme (the
# defaults take tens of seconds per plan), two plans (uniform clock, then time-optimal).
TIMING = {"time-optimal": {"dominate_uniform": True, "grid": 40, "final_grid": 150,
                           "mixed_grid": 40, "mixed_levels": 30}}


def test_dominate_uniform_equals_cli_and_is_no_worse(tmp_path, stewart_bin):
    task = ci_task("mixed-0.6", timing=TIMING, refine={"evaluations": 60},
                   search={"basins": 1})
    task_file = tmp_path / "task.json"
    task_file.write_text(json.dumps(task))
    out = tmp_path / "out"
    cli = run_cli(stewart_bin, "plan", str(task_file), "--out", str(out), "--seed", "7",
                  "--quiet", "--threads", "1")
    assert cli.returncode in (0, 3), cli.stderr
    result = stewart.plan(task_file, seed=7, threads=1)
    d = result.summary["dominance"]
    assert d == json.loads((out / "summary.json").read_text())["dominance"]
    assert d["kept"] in ("option plan", "uniform-clock plan")
    # The plan without the option is the first of the two, bit for bit.
    plain = dict(task)
    del plain["timing"]
    uniform = stewart.plan(plain, seed=7, threads=1)
    assert d["uniform_t_f"] == uniform.t[-1] - uniform.t[0]
    assert d["uniform_feasible"] == uniform.feasible
    if d["kept"] == "option plan":
        assert d["option_feasible"] and result.feasible
        assert d["option_t_f"] <= d["uniform_t_f"]
        assert d["option_energy_j"] <= d["uniform_energy_j"]
        assert result.t[-1] - result.t[0] == d["option_t_f"]
    else:
        assert (result.trajectory == uniform.trajectory).all()
