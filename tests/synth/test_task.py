"""Task files: parsed into a typed dataclass; every mistake is a positioned error."""

import pytest

from pbrlang.domains.base import make
from pbrlang.lang.errors import PbrError
from pbrlang.lang.signature import Signature, SkillSig
from pbrlang.synth.task import Task, check_task, load_task

GOOD = """
env = "karel-fourcorners"
sketch = "while (not present(marker)) { ??C1 } ??C2"
actions = ["move", "turnLeft", "put(marker)", "return"]
predicates = ["frontIsClear", "present(marker)"]
lambda = 0.1
train_seeds = 3
time_budget_s = 5

[env_args]
size = 12
"""


def write(tmp_path, text, name="t.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_task(tmp_path):
    task = load_task(write(tmp_path, GOOD))
    assert isinstance(task, Task)
    assert (task.env, task.lam, task.train_seeds, task.env_args, task.name) == ("karel-fourcorners", 0.1, 3, {"size": 12}, "t")
    sig = make("karel-fourcorners").signature
    check_task(task, sig)
    assert task.ground_actions(sig) == (("move", ()), ("turnLeft", ()), ("put", ("marker",)), ("return", ()))
    assert task.predicate_mask(sig) == 0b1001


def test_mcts_keys(tmp_path):
    task = load_task(write(tmp_path, 'env = "karel-harvester"\ncp = 1\nsim_candidates = 50\nleading_hole = true\ncost_only = true\n'))
    assert (task.cp, task.sim_candidates, task.leading_hole, task.cost_only, task.max_loops) == (1, 50, True, True, 3)


@pytest.mark.parametrize(
    "text, fragments",
    [
        ('env = "karel-harvester"\nlamda = 0.1\n', ["t.toml:2:1", "unknown key 'lamda'", "allowed keys:", "lambda"]),
        ('env = "karel-harvester"\ntrain_seeds = "five"\n', ["t.toml:2:1", "'train_seeds' must be an integer"]),
        ('env = "karel-harvester"\nthreshold = true\n', ["'threshold' must be a number"]),
        ('env = "karel-harvester"\ntrain_seeds = 0\n', ["at least 1"]),
        ('sketch = "??C"\n', ["missing key 'env'"]),
        ('env = "karel-harvester"\nsketch = \n', ["t.toml:2", "TOML syntax error"]),
        ('env = "karel-harvester"\nactions = ["move", 3]\n', ["list of strings"]),
        ('env = "karel-harvester"\nleading_hole = 1\n', ["t.toml:2:1", "'leading_hole' must be true or false"]),
        ('env = "karel-harvester"\nmcts_batch = 0\n', ["'mcts_batch' must be at least 1"]),
        ('env = "karel-harvester"\nvalidation_env_args = 12\n', ["'validation_env_args' must be a table"]),
        ('env = "karel-harvester"\nmax_loops = -1\n', ["'max_loops' must be at least 0"]),
        ('env = "karel-harvester"\nrestart_candidates = -5\n', ["t.toml:2:1", "'restart_candidates' must be at least 0"]),
        ('env = "karel-harvester"\nvalidation_envs = [1]\n', ["t.toml:2:1", "'validation_envs' must be a list of domain ids"]),
        ('env = "karel-harvester"\nrestart_growth = 0.5\n', ["t.toml:2:1", "'restart_growth' must be at least 1"]),
        ('env = "karel-harvester"\nrestart_schedule = "fast"\n', ["t.toml:2:1", "'restart_schedule' must be \"geometric\" or \"luby\""]),
        ('env = "karel-harvester"\nmcts_backup = "median"\n', ["t.toml:2:1", "'mcts_backup' must be \"mean\" or \"max\""]),
        ('env = "karel-harvester"\nmcts_stall = 0\n', ["t.toml:2:1", "'mcts_stall' must be in (0, 1]"]),
        ('env = "karel-harvester"\nnested_loops = 1\n', ["t.toml:2:1", "'nested_loops'"]),
    ],
)
def test_bad_task_files(tmp_path, text, fragments):
    with pytest.raises(PbrError) as e:
        load_task(write(tmp_path, text))
    msg = e.value.render()
    for f in fragments:
        assert f in msg


def test_unknown_names_against_the_domain(tmp_path):
    sig = make("karel-harvester").signature
    task = load_task(write(tmp_path, 'env = "karel-harvester"\nactions = ["move", "jump"]\n'))
    with pytest.raises(PbrError) as e:
        check_task(task, sig)
    assert "unknown action 'jump'" in e.value.render() and "t.toml:2:1" in e.value.render()
    task = load_task(write(tmp_path, 'env = "karel-harvester"\npredicates = ["present(key)"]\n'))
    with pytest.raises(PbrError) as e:
        check_task(task, sig)
    assert "unknown predicate 'present(key)'" in e.value.render()


def test_shipped_task_files_load():
    from pathlib import Path

    from pbrlang.synth.curriculum import is_curriculum

    files = sorted(f for f in (Path(__file__).parents[2] / "tasks").rglob("*.toml") if not is_curriculum(f))
    assert len(files) >= 6
    for f in files:
        task = load_task(f)
        check_task(task, make(task.env, **task.env_args).signature)


def test_validation_envs_must_exist_and_share_the_signature(tmp_path):
    sig = make("karel-harvester").signature
    task = load_task(write(tmp_path, 'env = "karel-harvester"\nvalidation_envs = ["karel-maze"]\n'))
    assert task.validation_envs == ("karel-maze",)
    check_task(task, sig)
    check_task(task, Signature(sig.types, sig.predicates, sig.skills + (SkillSig("proc_1"),)))  # a library's
    for env, message in (("karel-nowhere", "unknown domain 'karel-nowhere'"),
                         ("minigrid-doorkey", "has another signature than karel-harvester")):
        task = load_task(write(tmp_path, f'env = "karel-harvester"\nvalidation_envs = ["{env}"]\n'))
        with pytest.raises(PbrError) as e:
            check_task(task, sig)
        assert message in e.value.render() and "t.toml:2:1" in e.value.render()
