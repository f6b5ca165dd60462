"""The batched adapter (pbrlang.rl.vecenv): step for step what the per-env TaskEnvs give
under Stable-Baselines3's DummyVecEnv, SB3's auto-reset semantics, and the same trained
models as before it replaced DummyVecEnv in ``pbrlang baseline``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
import torch  # noqa: E402
from stable_baselines3.common.env_util import make_vec_env  # noqa: E402

from pbrlang.rl import baseline as B  # noqa: E402
from pbrlang.rl.env import TaskEnv  # noqa: E402
from pbrlang.rl.vecenv import TaskVecEnv  # noqa: E402

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def short_tasks(tmp_path_factory) -> dict[str, Path]:
    """Short horizons: random play ends episodes by truncation as well as termination."""
    d = tmp_path_factory.mktemp("tasks")
    tasks = {}
    for name, env, horizon in (("maze", "karel-maze", 24), ("doorkey", "karel-doorkey", 40),
                               ("minigrid", "minigrid-doorkey", 12)):
        tasks[name] = d / f"{name}.toml"
        tasks[name].write_text(f'env = "{env}"\nhorizon = {horizon}\n')
    return tasks


def _dummy(task: str, observation: str, n: int, seed: int):
    """What ``pbrlang baseline`` trained on before TaskVecEnv: make_env's, in a DummyVecEnv."""
    return make_vec_env(B.make_env, n_envs=n, seed=seed, env_kwargs={"task": task, "observation": observation})


def _same_info(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for k in a:
        if k == "terminal_observation":
            assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k])
        elif k == "episode":  # "t" is wall time
            assert {**a[k], "t": 0} == {**b[k], "t": 0}
        else:
            assert a[k] == b[k] and type(a[k]) is type(b[k]), k


def _play_both(ref, vec, plays) -> list[dict]:
    """The same actions (an array per step) in both, everything they return compared; vec's infos."""
    assert vec.observation_space == ref.observation_space and vec.action_space == ref.action_space
    a, b = ref.reset(), vec.reset()
    assert a.dtype == b.dtype and np.array_equal(a, b) and ref.reset_infos == vec.reset_infos
    seen = []
    for actions in plays:
        got, want = vec.step(actions), ref.step(actions)
        for x, y in zip(got[:3], want[:3]):
            assert x.dtype == y.dtype and np.array_equal(x, y)
        for x, y in zip(got[3], want[3]):
            _same_info(y, x)
        assert ref.reset_infos == vec.reset_infos
        seen += got[3]
    return seen


def _random(vec, steps: int, seed: int):
    return np.random.default_rng(seed).integers(0, vec.action_space.n, size=(steps, vec.num_envs))


@pytest.mark.parametrize("name, observation", [("maze", "raw"), ("maze", "abs"), ("doorkey", "raw"),
                                               ("minigrid", "raw"), ("minigrid", "abs")])
def test_steps_are_dummyvecenvs_step_for_step(name, observation, short_tasks):
    task = str(short_tasks[name])
    vec = B.make_vec(task, observation, 3, seed=11)
    infos = _play_both(_dummy(task, observation, 3, 11), vec, _random(vec, 150, seed=0))
    ends = [i["TimeLimit.truncated"] for i in infos if "episode" in i]
    assert True in ends and (name != "maze" or False in ends)  # truncated (and terminated) episodes


def test_an_opening_door_step_for_step():
    """DoorKey's program opens the door (the walls change) and reaches the goal."""
    from pbrlang.rl.policy import ProgramPolicy

    task = "karel-doorkey"
    env = TaskEnv(task, "raw")
    policy = ProgramPolicy.load(str(ROOT / "programs/karel/doorkey.pbr"), env)
    env.reset(seed=5)
    policy.reset()
    actions = []
    while (action := policy.act()) is not None:
        actions.append(np.array([action]))
        if any(env.step(action)[2:4]):
            break
    infos = _play_both(_dummy(task, "raw", 1, 5), B.make_vec(task, "raw", 1, seed=5), actions)
    assert infos[-1]["is_success"] and not infos[-1]["TimeLimit.truncated"]


def test_frozenlake_abs_step_for_step(frozenlake):
    task = str(ROOT / "examples/frozenlake/frozenlake.toml")
    vec = B.make_vec(task, "abs", 2, seed=3)
    infos = _play_both(_dummy(task, "abs", 2, 3), vec, _random(vec, 100, seed=1))
    assert any("episode" in i for i in infos)


def test_channels_last_is_taskenvs_observation(short_tasks):
    """Without ``channels_first`` a row is TaskEnv's own observation (H x W x 16 uint8)."""
    vec = TaskVecEnv(str(short_tasks["doorkey"]), 2, "raw")
    env = TaskEnv(str(short_tasks["doorkey"]), "raw")
    vec.seed(4)
    obs = vec.reset()
    assert obs.shape == (2, *env.observation_space.shape) and obs.dtype == np.uint8
    assert np.array_equal(obs[1], env.reset(seed=5)[0])
    for a in np.random.default_rng(0).integers(0, env.action_space.n, size=30).tolist():
        obs, _, dones, infos = vec.step(np.array([0, a]))
        want, _, terminated, truncated, _ = env.step(a)
        assert np.array_equal(infos[1]["terminal_observation"] if dones[1] else obs[1], want)
        if terminated or truncated:
            break


def test_auto_reset_semantics(short_tasks):
    """An episode's end: its last observation and Monitor's record in the info, the next
    episode already started, its seed from the env's own generator (seeded with s + i)."""
    task = str(short_tasks["maze"])
    vec = TaskVecEnv(task, 2, "abs")
    vec.seed(7)
    first = vec.reset()
    assert [vec.reset_infos[i]["seed"] for i in range(2)] == [7, 8]
    env = TaskEnv(task, "abs")
    env.reset(seed=8)
    kept, frozen, rewards = first, first.copy(), 0.0
    turn = env.action_names.index("turnLeft")
    for n in range(1, env.horizon + 1):
        obs, reward, dones, infos = vec.step(np.array([turn, turn]))
        last, r, _, truncated, _ = env.step(turn)
        rewards += r
        if n < env.horizon:
            assert not dones.any() and "terminal_observation" not in infos[1]
    assert dones.all() and truncated and infos[1]["TimeLimit.truncated"]
    assert np.array_equal(infos[1]["terminal_observation"], last)
    assert infos[1]["episode"]["l"] == env.horizon and infos[1]["episode"]["r"] == round(rewards, 6)
    env.reset()  # the next seed of env 1's generator
    assert vec.reset_infos[1]["seed"] == env.seed_used and np.array_equal(obs[1], env.reset(seed=env.seed_used)[0])
    assert np.array_equal(kept, frozen)  # a returned array is the caller's: later steps leave it be


@pytest.mark.parametrize("method", ["ppo", "ppo-abs"])
def test_training_on_it_gives_the_dummyvecenv_model(method, short_tasks):
    """The model ``pbrlang baseline`` trains is the one it trained on DummyVecEnv, bit for bit."""
    task, workers, timesteps, seed = str(short_tasks["maze"]), 2, 128, 3
    torch.set_num_threads(B.THREADS)  # as train sets it: the initial weights depend on it
    old = B.build(method, _dummy(task, B.METHODS[method].observation, workers, seed), seed,
                  B.rollout_steps(timesteps, workers))
    old.learn(timesteps)
    new = B.train(method, task, timesteps, seed, workers, None, lambda: False, lambda n, m: None)
    a, b = old.policy.state_dict(), new.model.policy.state_dict()
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert [e["r"] for e in old.ep_info_buffer] == [e["r"] for e in new.model.ep_info_buffer]
    assert new.curve and new.timesteps == old.num_timesteps == timesteps
