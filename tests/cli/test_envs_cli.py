"""``pbrlang envs`` lists domains by group with their other names; ``--env`` accepts stock
simulator ids, and an unknown id gets a short error with close matches."""

from __future__ import annotations

from pbrlang.cli import main
from pbrlang.domains.base import aliases, registered


def test_envs_lists_the_tasks_first_then_curriculum_steps_validation_worlds_and_other_names(capsys):
    assert main(["envs"]) == 0
    text = capsys.readouterr().out
    headings = ["tasks", "curriculum steps", "validation worlds", "other names"]
    at = [next(i for i, line in enumerate(text.splitlines()) if line.startswith(h)) for h in headings]
    assert at == sorted(at)
    lines = text.splitlines()
    for s in registered():
        row = next(i for i, line in enumerate(lines) if line.startswith(f"│ {s.id} "))
        group = {"task": 0, "curriculum": 1, "validation": 2}[s.group]
        assert at[group] < row < (at + [len(lines)])[group + 1], s.id
    for a in aliases():
        assert any(line.startswith(f"│ {a.id} ") and a.domain in line for line in lines[at[3]:]), a.id
    assert "MiniGrid-DoorKey-8x8-v0" in text and "minigrid-doorkey size=8" in text


def test_an_unknown_env_gets_close_matches_and_a_pointer_to_envs(capsys, tmp_path):
    prog = tmp_path / "p.pbr"
    prog.write_text("move();\n")
    assert main(["run", str(prog), "--env", "minigrid-doorky"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and len(err) < 300, err
    assert "unknown env 'minigrid-doorky'; did you mean minigrid-doorkey," in err
    assert "`pbrlang envs`" in err
    assert main(["envs", "--show", "qqqqqqqqqqqq"]) == 2
    assert "did you mean" not in capsys.readouterr().err


def test_a_stock_minigrid_id_runs(capsys, tmp_path):
    prog = tmp_path / "p.pbr"
    prog.write_text("while (frontIsClear()) { move(); }\n")
    assert main(["run", str(prog), "--env", "MiniGrid-DoorKey-8x8-v0", "--seeds", "2", "--json"]) == 0
    assert '"mean_reward"' in capsys.readouterr().out
    assert main(["envs", "--show", "MiniGrid-DoorKey-5x5-v0"]) == 0
    assert capsys.readouterr().out.startswith("// minigrid-doorkey size=5: horizon 250 skill calls")
