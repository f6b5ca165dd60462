"""Task files: tables and presets parsed into a typed dataclass; every mistake is a positioned error."""

import dataclasses
from pathlib import Path

import pytest

from pbrlang.domains.base import make
from pbrlang.lang.errors import PbrError
from pbrlang.lang.signature import Signature, SkillSig
from pbrlang.synth.curriculum import is_curriculum, load_curriculum
from pbrlang.synth.presets import PRESETS
from pbrlang.synth.task import KEYS, NAME, Task, check_task, load_task, locate, override
from tests.cli.test_cli import assert_clean_error, pbr

TASKS = Path(__file__).parents[2] / "tasks"
GOOD = """
env = "karel-fourcorners"
sketch = "while (not present(marker)) { ??C1 } ??C2"
actions = ["move", "turnLeft", "put(marker)", "return"]
predicates = ["frontIsClear", "present(marker)"]

[env_args]
size = 12

[search]
lambda = 0.1
train_seeds = 3
time_budget_s = 5
"""


def write(tmp_path, text, name="t.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def error(tmp_path, text, name="t.toml"):
    with pytest.raises(PbrError) as e:
        load_task(write(tmp_path, text, name))
    return e.value.render()


def test_good_task(tmp_path):
    task = load_task(write(tmp_path, GOOD))
    assert isinstance(task, Task)
    assert (task.env, task.lam, task.train_seeds, task.env_args, task.name) == ("karel-fourcorners", 0.1, 3, {"size": 12}, "t")
    sig = make("karel-fourcorners").signature
    check_task(task, sig)
    assert task.ground_actions(sig) == (("move", ()), ("turnLeft", ()), ("put", ("marker",)), ("return", ()))
    assert task.predicate_mask(sig) == 0b1001


def test_each_table_sets_its_fields(tmp_path):
    task = load_task(write(tmp_path, """env = "karel-harvester"
horizon = 50
[mcts]
cp = 1
sim_candidates = 50
leading_hole = true
batch = 4
backup = "max"
stall = 0.5
[search]
cost_only = true
[restarts]
candidates = 100
growth = 1
schedule = "luby"
parallel = false
[validation]
seeds = 7
envs = ["karel-maze"]
[validation.env_args]
size = 10
[output]
eval_seeds = 30
dir = "elsewhere"
"""))
    assert (task.cp, task.sim_candidates, task.leading_hole, task.mcts_batch, task.mcts_backup, task.mcts_stall) == \
        (1, 50, True, 4, "max", 0.5)
    assert (task.cost_only, task.max_loops, task.horizon) == (True, 3, 50)
    assert (task.restart_candidates, task.restart_growth, task.restart_schedule, task.parallel_restarts) == \
        (100, 1, "luby", False)
    assert (task.validation_seeds, task.validation_envs, task.validation_env_args) == (7, ("karel-maze",), {"size": 10})
    assert (task.eval_seeds, task.out_dir) == (30, "elsewhere")
    dotted = load_task(write(tmp_path, 'env = "karel-harvester"\nmcts.cp = 1\noutput.eval_seeds = 30\n'))
    assert (dotted.cp, dotted.eval_seeds) == (1, 30)  # TOML's dotted keys say the same


def test_every_field_but_path_has_a_key():
    assert set(KEYS) == {f.name for f in dataclasses.fields(Task)} - {"path"}
    assert len({(k.table, k.name) for k in KEYS.values()}) == len(KEYS)


@pytest.mark.parametrize(
    "text, fragments",
    [
        ('env = "karel-harvester"\nlamda = 0.1\n', ["t.toml:2:1", "unknown key 'lamda'", "did you mean 'search.lambda'?"]),
        ('env = "karel-harvester"\n[search]\ntrain_seeds = "five"\n',
         ["t.toml:3:1", "'search.train_seeds' must be an integer from 1 to 1_000, not str 'five'"]),
        ('env = "karel-harvester"\nthreshold = true\n', ["t.toml:2:1", "'threshold' must be a number in (0, 1]"]),
        ('env = "karel-harvester"\n[search]\ntrain_seeds = 0\n', ["t.toml:3:1", "from 1 to 1_000, not 0"]),
        ('sketch = "??C"\n', ["missing key 'env'"]),
        ('env = "karel-harvester"\nsketch = \n', ["t.toml:2", "TOML syntax error"]),
        ('env = "karel-harvester"\nactions = ["move", 3]\n', ["t.toml:2:1", "list of names or calls"]),
        ('env = "karel-harvester"\nactions = ["move("]\n', ["t.toml:2:1", "'move(' is neither"]),
        ('env = "karel-harvester"\n[mcts]\nleading_hole = 1\n', ["t.toml:3:1", "'mcts.leading_hole' must be true or false"]),
        ('env = "karel-harvester"\n[mcts]\nbatch = 0\n', ["t.toml:3:1", "'mcts.batch' must be an integer from 1 to 1_024"]),
        ('env = "karel-harvester"\n[validation]\nenv_args = 12\n', ["t.toml:3:1", "'validation.env_args' must be a table"]),
        ('env = "karel-harvester"\n[mcts]\nmax_loops = -1\n', ["t.toml:3:1", "'mcts.max_loops' must be an integer from 0 to 10"]),
        ('env = "karel-harvester"\n[restarts]\ncandidates = -5\n', ["t.toml:3:1", "'restarts.candidates' must be an integer from 0"]),
        ('env = "karel-harvester"\n[validation]\nenvs = [1]\n', ["t.toml:3:1", "'validation.envs' must be a list of domain ids"]),
        ('env = "karel-harvester"\n[restarts]\ngrowth = 0.5\n', ["t.toml:3:1", "'restarts.growth' must be a number in [1, 100]"]),
        ('env = "karel-harvester"\n[restarts]\nschedule = "fast"\n', ["t.toml:3:1", "'restarts.schedule' must be \"geometric\" or \"luby\""]),
        ('env = "karel-harvester"\n[mcts]\nbackup = "median"\n', ["t.toml:3:1", "'mcts.backup' must be \"mean\" or \"max\""]),
        ('env = "karel-harvester"\n[mcts]\nstall = 0\n', ["t.toml:3:1", "'mcts.stall' must be a number in (0, 1]"]),
        ('env = "karel-harvester"\nsearch = 3\n', ["t.toml:2:1", "'search' must be a table ([search])"]),
        ('env = "karel-harvester"\n[search]\nbudget = 3\n', ["t.toml:3:1", "unknown key 'budget' in [search]",
                                                               "allowed keys in [search]:", "time_budget_s"]),
        ('env = "karel-harvester"\n[serach]\ncp = 1\n', ["t.toml:2:1", "unknown key 'serach'", "tables: [search]"]),
        ('env = "karel-harvester"\npreset = "karl"\n', ["t.toml:2:1", "unknown preset str 'karl'", "presets: karel"]),
        ('env = "karel-harvester"\nhorizon = ' + "9" * 5000 + "\n", ["t.toml", "TOML syntax error: Exceeds the limit"]),
        ('env = "karel-harvester"\npreset = ["karel"]\n', ["t.toml:2:1", "unknown preset list ['karel']"]),
        ('env = "karel-harvester"\n' + "#" * (1 << 20), ["not a task file: larger than 1 MiB"]),
    ],
)
def test_bad_task_files(tmp_path, text, fragments):
    msg = error(tmp_path, text)
    for f in fragments:
        assert f in msg, msg


@pytest.mark.parametrize(
    "text, fragments",
    [
        ('env = "karel-harvester"\nlambda = 0.1\n', ["t.toml:2:1", "'lambda' belongs in [search]", "allowed keys in [search]:"]),
        ('env = "karel-harvester"\ntrain_seeds = 3\n', ["t.toml:2:1", "'train_seeds' belongs in [search]"]),
        ('env = "karel-harvester"\nrestart_candidates = 20000\n',
         ["t.toml:2:1", "'restart_candidates' belongs in [restarts] as 'candidates'"]),
        ('env = "karel-harvester"\nvalidation_seeds = 200\n', ["'validation_seeds' belongs in [validation] as 'seeds'"]),
        ('env = "karel-harvester"\nout_dir = "out"\n', ["'out_dir' belongs in [output] as 'dir'"]),
        ('env = "karel-harvester"\nmcts_stall = 0.8\n', ["'mcts_stall' belongs in [mcts] as 'stall'"]),
        ('env = "karel-harvester"\n[search]\ncp = 0.2\n', ["t.toml:3:1", "'cp' belongs in [mcts]"]),
        ('[search]\nenv = "karel-harvester"\n', ["t.toml:2:1", "'env' belongs at the top of the file, before any table"]),
    ],
)
def test_a_key_of_the_flat_layout_is_told_where_it_moved(tmp_path, text, fragments):
    msg = error(tmp_path, text)
    for f in fragments:
        assert f in msg, msg


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("threshold = -1", "'threshold' must be a number in (0, 1], not -1"),
        ("threshold = 2.0", "'threshold' must be a number in (0, 1], not 2.0"),
        ("threshold = 0", "not 0"),
        ("actions = []", "'actions' must be a non-empty list"),
        ('actions = ["return"]', "'actions' has no action but return"),
        ("horizon = 0", "'horizon' must be an integer from 1 to 1_000_000, not 0"),
        ("search.lambda = inf", "'search.lambda' must be a number in [0, 100], not inf"),
        ("search.lambda = nan", "'search.lambda' must be a number in [0, 100], not nan"),
        ("search.lambda = -0.1", "not -0.1"),
        ("search.time_budget_s = 0", "'search.time_budget_s' must be a number in (0, 604_800], not 0"),
        ("search.time_budget_s = -5", "not -5"),
        ("search.time_budget_s = nan", "not nan"),
        ("search.time_budget_s = inf", "not inf"),
        ("mcts.sim_candidates = 9223372036854775807", "'mcts.sim_candidates' must be an integer from 1 to 1_000_000"),
        ("mcts.sim_candidates = 1" + "0" * 100, "not an integer of 101 digits"),
        ("search.max_candidates = 0", "'search.max_candidates' must be an integer from 1 to 10_000_000_000"),
        ("search.max_candidates = 99999999999", "not 99999999999"),
        ("search.train_seeds = 1001", "'search.train_seeds' must be an integer from 1 to 1_000, not 1001"),
        ("validation.seeds = -1", "'validation.seeds' must be an integer from 0 to 100_000"),
        ("output.eval_seeds = 0", "'output.eval_seeds' must be an integer from 1 to 1_000_000, not 0"),
        ("output.eval_seeds = 10000000", "not 10000000"),
        ("search.nontermination_penalty = 2", "'search.nontermination_penalty' must be a number in [0, 1]"),
        ("mcts.widening = 1.5", "'mcts.widening' must be a number in [0, 1]"),
        ("mcts.cp = -1", "'mcts.cp' must be a number in [0, 100]"),
        ('output.dir = ""', "'output.dir' must be a non-empty string"),
    ],
)
def test_impossible_settings_are_refused_when_the_task_loads(tmp_path, text, fragment):
    msg = error(tmp_path, f'env = "karel-harvester"\n{text}\n')
    assert "t.toml:2:1" in msg and fragment in msg, msg


@pytest.mark.parametrize("name", ["../../escaped", "/tmp/abs", "", "a b", ".hidden", "sub/dir", "x" * 101])
def test_a_name_is_a_plain_name(tmp_path, name):
    msg = error(tmp_path, f'env = "karel-harvester"\nname = "{name}"\n')
    assert "t.toml:2:1" in msg and "'name' must be a plain name" in msg, msg


def test_plain_names_and_the_files_stem(tmp_path):
    assert load_task(write(tmp_path, 'env = "karel-harvester"\nname = "multiroom-open_2"\n')).name == "multiroom-open_2"
    msg = error(tmp_path, 'env = "karel-harvester"\n', name="my task.toml")
    assert "the file's name 'my task' cannot name the outputs" in msg


@pytest.mark.parametrize(
    "text, fragments",
    [
        ('env = "karel-harvester"\n[validation]\nenv_args = {size = 1}\n',
         ["t.toml:3:1", "bad env args {'size': 1} for karel-harvester: env arg size must be >= 3"]),
        ('env = "karel-harvester"\n[validation]\nseeds = 5\n[validation.env_args]\nsize = 1\n', ["t.toml:5:1", "size must be >= 3"]),
        ('env = "karel-harvester"\n[env_args]\nheight = 8\nsize = 1\n', ["t.toml:4:1", "size must be >= 3"]),
        ('env = "karel-harvester"\nenv_args = { sise = 4 }\n', ["t.toml:2:14", "takes no env arg sise"]),
        ('env = "minigrid-findobject"\nvalidation.env_args = { size = 1 }\n', ["t.toml:2:25", "minigrid-findobject"]),
        ('env = "karel-harvestr"\n', ["t.toml:1:1", "unknown domain 'karel-harvestr'", "did you mean karel-harvester"]),
        ('env = "karel-harvester"\n[validation]\nenvs = ["karel-nowhere"]\n', ["t.toml:3:1", "unknown domain 'karel-nowhere'"]),
    ],
)
def test_every_env_arg_table_is_built_when_the_task_loads(tmp_path, text, fragments):
    msg = error(tmp_path, text)
    for f in fragments:
        assert f in msg, msg


def test_synth_reports_bad_validation_env_args_cleanly(tmp_path):
    task = write(tmp_path, 'env = "karel-harvester"\nsketch = "??C"\n[validation]\nenv_args = {size = 1}\n')
    assert_clean_error(pbr("synth", task, "--out", tmp_path), "t.toml:4:1", "bad env args")


def test_presets_give_defaults_the_file_overrides(tmp_path):
    karel = load_task(write(tmp_path, 'env = "karel-maze"\npreset = "karel"\n'))
    assert karel.actions == ("move", "turnLeft", "turnRight", "pickUp(marker)", "put(marker)", "return")
    assert (karel.time_budget_s, karel.train_seeds, karel.lam) == (300, 5, 0.04)
    own = load_task(write(tmp_path, 'env = "karel-maze"\npreset = "karel"\nactions = ["move"]\n[search]\nlambda = 0.1\n'))
    assert (own.actions, own.lam, own.time_budget_s) == (("move",), 0.1, 300)
    sweep = load_task(write(tmp_path, 'env = "minigrid-lockedroom-next"\npreset = "minigrid-sweep"\n[mcts]\nmax_loops = 2\n'))
    assert (sweep.train_seeds, sweep.lam, sweep.max_loops, sweep.nested_loops, sweep.mcts_stall, sweep.eval_seeds) == \
        (15, 0.1, 2, False, 0.8, 5000)
    assert load_task(write(tmp_path, 'env = "karel-maze"\n')) == Task(env="karel-maze", name="t", path=str(tmp_path / "t.toml"))


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_each_preset_loads(tmp_path, preset):
    env = "karel-maze" if preset.startswith("karel") else "minigrid-findobject"
    load_task(write(tmp_path, f'env = "{env}"\npreset = "{preset}"\n'))


def test_locate_finds_keys_in_tables_dotted_and_inline():
    source = 'env = "x"\n\n[search]\nlambda = 1\n[validation]\n  env_args = { size = 1, width = 2 }\n[validation.env_args]\nheight = 3\n'
    assert locate(source, ("env",)) == (1, 1)
    assert locate(source, ("search", "lambda")) == (4, 1)
    assert locate(source, ("validation", "env_args", "width")) == (6, 26)
    assert locate(source, ("validation", "env_args", "height")) == (8, 1)
    assert locate(source, ("output", "dir")) == (None, None)
    assert locate('mcts.cp = 1\n', ("mcts", "cp")) == (1, 1)


def test_override_checks_command_line_settings_as_the_file():
    task = Task(env="karel-harvester", name="h")
    assert override(task, "--eval-seeds", eval_seeds=None) == task
    assert override(task, "--eval-seeds", eval_seeds=50).eval_seeds == 50
    assert override(task, "--time-budget", time_budget_s=2.5).time_budget_s == 2.5
    for source, change, fragment in (
        ("--eval-seeds", {"eval_seeds": 0}, "--eval-seeds must be an integer from 1 to 1_000_000, not 0"),
        ("--eval-seeds", {"eval_seeds": -1}, "not -1"),
        ("--time-budget", {"time_budget_s": float("nan")}, "--time-budget must be a number in (0, 604_800], not nan"),
        ("--time-budget", {"time_budget_s": 0.0}, "not 0.0"),
        ("--max-candidates", {"max_candidates": -5}, "--max-candidates must be an integer from 1"),
        ("--lambda", {"lam": float("inf")}, "--lambda must be a number in [0, 100], not inf"),
        ("--env-arg", {"env_args": {"size": 1}}, "--env-arg: bad env args {'size': 1} for karel-harvester"),
    ):
        with pytest.raises(PbrError) as e:
            override(task, source, **change)
        assert fragment in e.value.render() and e.value.render().startswith("command line: error: "), e.value.render()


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
    files = sorted(f for f in TASKS.rglob("*.toml") if not is_curriculum(f))
    assert len(files) >= 36
    for f in files:
        task = load_task(f)
        check_task(task, make(task.env, **task.env_args).signature)
        assert NAME.fullmatch(task.name)


def test_migrated_files_give_the_tasks_they_gave_before():
    """Pinned from the flat files these replaced: the same Task, field by field."""
    def pinned(rel, **fields):
        path = TASKS / rel
        assert load_task(path) == Task(path=str(path), name=path.stem, **fields)

    karel = dict(actions=("move", "turnLeft", "turnRight", "pickUp(marker)", "put(marker)", "return"),
                 predicates=("frontIsClear", "leftIsClear", "rightIsClear", "present(marker)"), out_dir="../../out/karel")
    pinned("karel/harvester.toml", env="karel-harvester",
           sketch="while (leftIsClear()) { while (present(marker)) { ??C1 } ??C2 } ??C3",
           validation_seeds=30, validation_env_args={"size": 12}, time_budget_s=300, **karel)
    pinned("karel/cleanhouse.toml", env="karel-cleanhouse",
           sketch="while (not present(marker)) { while (not present(marker)) { ??C1 } ??C2 } ??C3",
           validation_seeds=200, time_budget_s=300, mcts_backup="max", sim_candidates=4000, cp=0.2, **karel)
    pinned("minigrid/lockedroom-back.toml", env="minigrid-lockedroom-back",
           actions=("move", "turnLeft", "turnRight", "return"),
           predicates=("frontIsClear", "leftIsClear", "rightIsClear", "present(lockedDoor)"), procedures=(),
           train_seeds=15, validation_seeds=200, eval_seeds=5000, lam=0.1, max_loops=1, nested_loops=False,
           prune_start_loops=True, mcts_stall=0.8, leading_hole=True, horizon=12, time_budget_s=600,
           restart_candidates=10000, restart_schedule="luby", noop_keeps_merges=False, out_dir="../../out/minigrid")
    pinned("minigrid/findobject.toml", env="minigrid-findobject", actions=("move", "turnLeft", "turnRight", "return"),
           predicates=("frontIsClear", "leftIsClear", "rightIsClear", "present(goal)", "leftIs(goal)", "rightIs(goal)"),
           validation_seeds=100, validation_env_args={"size": 10}, eval_seeds=5000, time_budget_s=300,
           restart_candidates=30000, noop_keeps_merges=False, out_dir="../../out/minigrid")


def test_validation_envs_must_share_the_signature(tmp_path):
    sig = make("karel-harvester").signature
    task = load_task(write(tmp_path, 'env = "karel-harvester"\n[validation]\nenvs = ["karel-maze"]\n'))
    assert task.validation_envs == ("karel-maze",)
    check_task(task, sig)
    check_task(task, Signature(sig.types, sig.predicates, sig.skills + (SkillSig("proc_1"),)))  # a library's
    task = load_task(write(tmp_path, 'env = "karel-harvester"\n[validation]\nenvs = ["minigrid-doorkey"]\n'))
    with pytest.raises(PbrError) as e:
        check_task(task, sig)
    assert "has another signature than karel-harvester" in e.value.render() and "t.toml:3:1" in e.value.render()


STEP = 'env = "karel-fourcorners"\nsketch = "??C"\nactions = ["move"]\n'


def test_a_curriculum_checks_every_step_before_the_first_runs(tmp_path):
    write(tmp_path, STEP, "a.toml")
    write(tmp_path, STEP + "output.eval_seeds = 0\n", "bad.toml")
    write(tmp_path, STEP + 'name = "a"\n', "again.toml")
    cur = write(tmp_path, 'curriculum = ["a.toml"]\nverify_seeds = 7\n', "cur.toml")
    assert load_curriculum(cur).tasks == (tmp_path / "a.toml",) and load_curriculum(cur).verify_seeds == 7
    for text, fragments in (
        ('curriculum = ["a.toml", "bad.toml"]\n', ["bad.toml:4:1", "'output.eval_seeds'"]),
        ('curriculum = ["a.toml", "nope.toml"]\n', ["cur.toml:1:1", "no such task file", "nope.toml"]),
        ('curriculum = ["a.toml", "again.toml"]\n', ["cur.toml:1:1", "both name the library procedure 'a'"]),
        ('curriculum = ["cur.toml"]\n', ["is a curriculum, not a task file"]),
        ('curriculum = ["a.toml"]\nverify_seeds = 0\n', ["cur.toml:2:1", "'verify_seeds' must be an integer from 1"]),
        ('curriculum = ["a.toml"]\nlibray = "x"\n', ["cur.toml:2:1", "unknown key 'libray' in a curriculum file"]),
        ('curriculum = []\n', ["cur.toml:1:1", "'curriculum' must be a non-empty list of task files"]),
        ('curriculum = [3]\n', ["cur.toml:1:1", "non-empty list of task files"]),
    ):
        cur.write_text(text)
        with pytest.raises(PbrError) as e:
            load_curriculum(cur)
        for f in fragments:
            assert f in e.value.render(), e.value.render()


def test_synth_refuses_an_endless_file():
    assert_clean_error(pbr("synth", "/dev/zero"), "/dev/zero: error: not a task file: larger than 1 MiB")


def test_episode_budgets_in_all_three_units_reach_the_search_and_its_evaluation(tmp_path):
    from pbrlang.synth import driver
    from pbrlang.synth.task import episode_budget

    task = load_task(write(tmp_path, GOOD.replace("[env_args]", "horizon = 40\nsim_steps = 7\nseconds = 30\n\n[env_args]")))
    b = episode_budget(task)
    assert (b.horizon, b.sim_steps, b.seconds) == (40, 7, 30.0)
    assert episode_budget(load_task(write(tmp_path, GOOD))).sim_steps is None
    assert "sim_steps" in error(tmp_path, GOOD.replace("[env_args]", "sim_steps = 0\n[env_args]"))
    assert "seconds" in error(tmp_path, GOOD.replace("[env_args]", "seconds = -1\n[env_args]"))
    task = load_task(write(tmp_path, """env = "karel-harvester"
sketch = "while (frontIsClear()) { ??C1 } ??C2"
actions = ["move", "pickUp(marker)"]
predicates = ["frontIsClear", "present(marker)"]
sim_steps = 3
[search]
max_candidates = 50
[output]
eval_seeds = 4
"""))
    s = driver.synthesize(task, make(task.env), task.sketch, 0, method="prog", workers=1)
    assert s.record["eval_budget_stops"] == {"sim_steps": 4}  # a row takes more than 3 steps to harvest
    assert s.record["eval_reward"] < 0.1 and "while" in s.record["program"]
