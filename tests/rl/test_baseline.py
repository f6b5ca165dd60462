"""``pbrlang baseline`` and ``pbrlang run MODEL.zip``: a short PPO run learns something,
models round-trip, a signal leaves a loadable model, and bad input is one line, exit 2."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from pbrlang.cli import main

pytest.importorskip("stable_baselines3")
from pbrlang.rl import baseline as B  # noqa: E402

ROOT = Path(__file__).parents[2]
SEEDS = 10


@pytest.fixture(scope="module")
def maze_task(tmp_path_factory) -> Path:
    """Karel's maze with a short horizon: the penalty for a put marker is easy to learn."""
    d = tmp_path_factory.mktemp("task")
    path = d / "maze.toml"
    path.write_text('env = "karel-maze"\nhorizon = 32\n[output]\neval_seeds = 10\n')
    return path


@pytest.fixture(scope="module")
def trained(maze_task, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    r = subprocess.run([sys.executable, "-m", "pbrlang", "baseline", "ppo", str(maze_task), "--timesteps", "1024",
                        "--out", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def _random_rewards(task: Path) -> list[float]:
    env = B.make_env(str(task), "raw")
    rng = random.Random(0)
    rewards = []
    for seed in range(SEEDS):
        env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step(rng.randrange(env.action_space.n))
            total, done = total + r, terminated or truncated
        rewards.append(total)
    return rewards


def test_short_ppo_training_beats_a_random_policy(trained, maze_task):
    assert trained["status"] == "trained" and trained["timesteps_trained"] >= 1024
    assert trained["eval_seeds"] == SEEDS and trained["training_curve"]
    assert trained["eval_reward"] > np.mean(_random_rewards(maze_task))
    on_disk = json.loads(Path(trained["model"]).with_suffix(".json").read_text())
    assert on_disk["eval_reward"] == trained["eval_reward"]


def test_run_model_evaluates_as_the_record_says(trained, capsys):
    assert main(["run", trained["model"], "--env", trained["task_file"], "--seeds", str(SEEDS), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mean_reward"] == trained["eval_reward"]


@pytest.mark.parametrize("method", ["ppo", "ppo-abs"])
def test_save_and_load_give_identical_actions(method, maze_task, tmp_path):
    t = B.train(method, str(maze_task), 64, 0, 1, None, lambda: False, lambda n, m: None)
    path = tmp_path / "m.zip"
    B.save_atomic(t.model, path, {"method": method, "task": str(maze_task), "observation": "", "env_args": {}})
    loaded, meta = B.load(path)
    assert meta["method"] == method and type(loaded) is type(t.model)
    env = B.make_env(str(maze_task), B.METHODS[method].observation)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        states = [None, None]
        start = np.ones((1,), dtype=bool)
        for _ in range(10):
            acts = []
            for i, model in enumerate((t.model, loaded)):
                a, states[i] = model.predict(obs, state=states[i], episode_start=start, deterministic=True)
                acts.append(int(a))
            assert acts[0] == acts[1]
            start = np.zeros((1,), dtype=bool)
            obs, *_ = env.step(acts[0])


def test_sigterm_during_training_leaves_a_loadable_model(maze_task, tmp_path):
    p = subprocess.Popen([sys.executable, "-m", "pbrlang", "baseline", "ppo-abs", str(maze_task),
                          "--timesteps", "1000000", "--out", str(tmp_path)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in p.stderr:  # not a terminal: a plain progress line as training starts
            if "timesteps" in line:
                break
        p.send_signal(signal.SIGTERM)
        _, rest = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 128 + signal.SIGTERM, rest
    record = json.loads((tmp_path / "maze-ppo-abs-seed0.json").read_text())
    assert record["interrupted"] and record["status"] == "interrupted" and not record["evaluated"]
    model, _ = B.load(tmp_path / "maze-ppo-abs-seed0.zip")
    assert model.num_timesteps == record["timesteps_trained"] < 1000000
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp.zip")]


def _one_line_exit_2(argv, capsys) -> str:
    assert main(argv) == 2
    text = capsys.readouterr().err
    assert len(text.strip().splitlines()) == 1 and "Traceback" not in text
    return text


def test_missing_extra_names_it(maze_task, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "sb3_contrib", None)  # as if it were not installed
    assert "pip install 'pbrlang[rl]'" in _one_line_exit_2(["baseline", "ppo", str(maze_task)], capsys)


@pytest.mark.parametrize("argv, says", [
    (["--timesteps", "0"], "--timesteps must be at least 1"),
    (["--workers", "0"], "--workers must be at least 1"),
])
def test_bad_flags(argv, says, maze_task, capsys):
    assert says in _one_line_exit_2(["baseline", "ppo", str(maze_task), *argv], capsys)


def test_unknown_method(maze_task, capsys):
    assert "unknown METHOD 'dqn'; choose from: ppo, ppo-abs" in _one_line_exit_2(["baseline", "dqn", str(maze_task)],
                                                                                    capsys)


def test_a_domain_without_raw_observation(frozenlake, capsys):
    text = _one_line_exit_2(["baseline", "ppo", str(ROOT / "examples/frozenlake/frozenlake.toml")], capsys)
    assert "frozenlake has no raw observation" in text and "ppo-abs" in text


def test_run_model_on_an_env_of_another_shape(trained, capsys):
    assert "was trained on" in _one_line_exit_2(["run", trained["model"], "--env", "karel-cleanhouse"], capsys)


class _Traced(gym.Wrapper):
    """Records the actions taken in each seed's episode."""

    def __init__(self, env, traces: dict):
        super().__init__(env)
        self.traces = traces

    def reset(self, *, seed=None, options=None):
        self.trace = self.traces[seed] = []
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        self.trace.append(int(action))
        return self.env.step(action)


def _one_by_one(model, env, seeds) -> None:
    """The reference evaluation: one episode at a time, one forward per step."""
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        state, start, done = None, np.ones((1,), dtype=bool), False
        while not done:
            action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
            start = np.zeros((1,), dtype=bool)
            obs, _, terminated, truncated, _ = env.step(int(action))
            done = terminated or truncated


@pytest.mark.parametrize("method", ["ppo", "ppo-abs"])
def test_batched_evaluation_is_the_one_by_one_evaluation(method, maze_task):
    t = B.train(method, str(maze_task), 64, 1, 1, None, lambda: False, lambda n, m: None)
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    with torch.no_grad():  # large weights: every action depends on the observation and the memory
        for p in t.model.policy.parameters():
            p.normal_(0.0, 1.0)
    observation = B.METHODS[method].observation
    seeds = range(20, 27)
    batched, alone = {}, {}
    ev = B.evaluate(t.model, lambda: _Traced(B.make_env(str(maze_task), observation), batched), seeds, batch=3)
    _one_by_one(t.model, _Traced(B.make_env(str(maze_task), observation), alone), seeds)
    assert batched == alone and [e.seed for e in ev.episodes] == list(seeds)
    assert len({tuple(a) for a in alone.values()}) > 1  # the episodes differ: the test can tell
