"""`pbrlang run` under every budget: each stop reported, bad budgets refused cleanly."""

import json

import pytest

from pbrlang.runtime.outcome import Budget
from tests.cli.test_cli import assert_clean_error, pbr


def test_calls_that_never_act_stop_on_fuel(tmp_path):
    prog = tmp_path / "expo.pbr"
    defs = "".join(f"def f{i}() {{ f{i + 1}(); f{i + 1}(); }}\n" for i in range(40))
    prog.write_text(defs + "def f40() { skip; }\nf0();\n")
    r = pbr("run", prog, "--env", "karel-cleanhouse", "--seeds", "1", "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["statuses"] == {"fuel": 1} and rec["budget_stops_by"] == {"fuel": 1}


def test_run_takes_simulator_step_and_time_budgets(tmp_path):
    prog = tmp_path / "spin.pbr"
    prog.write_text("while (frontIsClear()) { turnLeft(); turnRight(); }\n")
    r = pbr("run", prog, "--env", "karel-cleanhouse", "--seeds", "2", "--sim-steps", "9", "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["budget_stops_by"] == {"sim_steps": 2} and rec["total_sim_steps"] == 18
    r = pbr("run", prog, "--env", "karel-cleanhouse", "--seed", "0", "--horizon", "10000000", "--fuel", "10000000",
            "--seconds", "0.2", "--json")
    assert r.returncode == 0, r.stderr
    (episode,) = json.loads(r.stdout)["per_episode"]
    assert episode["status"] == "seconds"


@pytest.mark.parametrize("flag, value", [("--seconds", "nan"), ("--seconds", "inf"), ("--sim-steps", "-3")])
def test_impossible_budgets_are_refused(tmp_path, flag, value):
    prog = tmp_path / "p.pbr"
    prog.write_text("move();\n")
    assert_clean_error(pbr("run", prog, "--env", "karel-cleanhouse", flag, value), "budget")


def test_budget_checks_its_units():
    with pytest.raises(ValueError, match="seconds"):
        Budget(seconds=float("nan")).checked()
    with pytest.raises(ValueError, match="seconds"):
        Budget(seconds=-1.0).checked()
    with pytest.raises(ValueError, match="fuel"):
        Budget(fuel=-1).checked()
    assert Budget(horizon=0, sim_steps=0, seconds=0.0).checked() == Budget(0, None, 64, 0, 0.0)
    assert Budget(sim_steps=5, seconds=1.5).resolve(100) == Budget(100, 1000, 64, 5, 1.5)
