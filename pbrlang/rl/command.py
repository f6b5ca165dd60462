"""``pbrlang baseline METHOD TASK.toml`` and ``pbrlang run MODEL.zip``: train and evaluate
the deep-RL baselines on a task file, with the record and outputs ``synth`` writes.

The model goes to ``<out>/<task>-<method>-seed<S>.zip`` and the record beside it as
``.json``.  SIGINT or SIGTERM stops training: the model trained so far is saved (atomically)
and the record says ``interrupted``; the exit status is then 128 + the signal.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from pbrlang.cli import EXIT_OK, LazyProgress, UsageError, _every, err, out, parse_env_args
from pbrlang.fileio import write_atomic
from pbrlang.rl.extra import MissingExtra, require

METHOD_NAMES = ("ppo", "ppo-abs")


def cmd_baseline(a: argparse.Namespace) -> int:
    if a.method not in METHOD_NAMES:
        raise UsageError(f"unknown METHOD {a.method!r}; choose from: {', '.join(METHOD_NAMES)}")
    for flag, value, least in (("--timesteps", a.timesteps, 1), ("--workers", a.workers, 1),
                               ("--eval-seeds", a.eval_seeds, 0)):
        if value is not None and value < least:
            raise UsageError(f"{flag} must be at least {least}, got {value}")
    if a.time_budget is not None and not a.time_budget > 0:
        raise UsageError(f"--time-budget must be a positive number of seconds, got {a.time_budget}")
    from pbrlang.synth.task import load_task

    task = load_task(a.task)
    cli_args = parse_env_args(a.env_arg)
    env_args = {**task.env_args, **cli_args}
    _require("pbrlang baseline")
    from pbrlang.rl import baseline as B
    from pbrlang.rl.env import NoRawObservation
    from pbrlang.synth.stops import Stops

    method = B.METHODS[a.method]
    try:
        probe = B.make_env(a.task, method.observation, **cli_args)
    except NoRawObservation as e:
        raise UsageError(f"{a.task}: {a.method} trains on the raw state, and {e} (or use ppo-abs)") from None
    except ValueError as e:
        raise UsageError(f"{a.task}: {e}") from None
    eval_seeds = a.eval_seeds if a.eval_seeds is not None else task.eval_seeds
    out_dir = Path(os.path.normpath(a.out if a.out else task.output_dir()))
    name = task.name or Path(a.task).stem
    stem = f"{name}-{a.method}-seed{a.seed}"
    model_path, record_path = out_dir / f"{stem}.zip", out_dir / f"{stem}.json"
    start = time.perf_counter()
    with Stops() as stops:
        view = _TrainingView(a.timesteps, f"{a.method} on {name}", enabled=not a.json)
        try:
            trained = B.train(a.method, a.task, a.timesteps, a.seed, a.workers, a.time_budget,
                              stops.requested, view.update, env_args=cli_args)
        finally:
            view.close()
        interrupted = stops.signal is not None
        meta = {"method": a.method, "task": a.task, "observation": method.observation, "env_args": cli_args}
        B.save_atomic(trained.model, model_path, meta)
        ev = None
        if not interrupted and eval_seeds:
            bar = LazyProgress(eval_seeds, f"evaluating on {eval_seeds:,} seeds", enabled=not a.json)
            try:
                ev = B.evaluate(trained.model, lambda: B.make_env(a.task, method.observation, **cli_args),
                                range(eval_seeds), _every(0.2, bar.advance))
            finally:
                bar.close()
    record = {
        "task": name,
        "task_file": a.task,
        "env": task.env,
        "env_args": env_args,
        "method": a.method,
        "method_label": method.label,
        "seed": a.seed,
        "status": "interrupted" if interrupted else trained.stopped or "trained",
        "interrupted": interrupted,
        "observation": method.observation,
        "timesteps": a.timesteps,
        "timesteps_trained": trained.timesteps,
        "train_time_s": round(trained.seconds, 4),
        "timesteps_per_s": round(trained.timesteps / max(trained.seconds, 1e-9), 1),
        "wall_time_s": round(time.perf_counter() - start, 4),
        "workers": a.workers,
        "n_steps": trained.n_steps,
        "training_curve": trained.curve,
        "eval_seeds": eval_seeds,
        "evaluated": ev is not None,
        "eval_reward": ev.mean_reward if ev is not None else None,
        "eval_std": ev.std_reward if ev is not None else None,
        "eval_success_rate": ev.success_rate if ev is not None else None,
        **({f"eval_{k}": v for k, v in ev.extras.items()} if ev is not None else {}),
        "model": str(model_path),
    }
    write_atomic(record_path, json.dumps(record, indent=2) + "\n")
    if a.json:
        print(json.dumps(record))
    else:
        evaluated = (f"eval reward {record['eval_reward']:.4f} over {eval_seeds} seeds, "
                     f"success {record['eval_success_rate']:.1%}" if ev is not None else "not evaluated")
        out.print(f"[bold]{record['status']}[/bold]: {trained.timesteps:,} timesteps in {trained.seconds:.1f} s "
                  f"({record['timesteps_per_s']:,.0f}/s), {evaluated}")
        out.print(f"wrote {model_path} and {record_path}", markup=False)
    if interrupted:
        err.print("interrupted: the model trained so far and its record are written", markup=False)
        return 128 + int(stops.signal)
    return EXIT_OK


def cmd_run_model(a: argparse.Namespace, seeds: range) -> int:
    """``pbrlang run MODEL.zip --env ID``: the saved model evaluated as a program is."""
    from pbrlang.cli import _print_json, _print_summary

    _require("pbrlang run MODEL.zip")
    from pbrlang.rl import baseline as B
    from pbrlang.rl.env import NoRawObservation

    path = Path(a.program)
    if not path.is_file():
        raise UsageError(f"{a.program}: no such file")
    try:
        model, meta = B.load(path)
    except ValueError as e:
        raise UsageError(str(e)) from None
    env_args = parse_env_args(a.env_arg)
    from pbrlang.cli import make_domain

    if not a.env.endswith(".toml"):
        make_domain(a.env, env_args)  # an unknown id or a bad env arg: the usual message
    try:
        env = B.make_env(a.env, meta["observation"], **env_args)
    except (NoRawObservation, ValueError) as e:
        raise UsageError(f"--env {a.env}: {e}") from None
    if env.observation_space.shape != model.observation_space.shape or env.action_space != model.action_space:
        raise UsageError(f"{a.program} was trained on {meta['task']} ({model.observation_space.shape} observations, "
                         f"{model.action_space.n} actions); --env {a.env} has {env.observation_space.shape} and "
                         f"{env.action_space.n}")
    bar = LazyProgress(len(seeds), f"evaluating on {len(seeds):,} seeds", enabled=not a.json)
    try:
        ev = B.evaluate(model, lambda: B.make_env(a.env, meta["observation"], **env_args), seeds,
                        _every(0.2, bar.advance))
    finally:
        bar.close()
    elapsed = time.perf_counter() - bar.start
    if a.json:
        record = {"program": a.program, "method": meta["method"], "env": a.env, "env_args": env_args,
                  "seeds": [seeds[0], seeds[-1]], **ev.summary(), "wall_time_s": round(elapsed, 4)}
        _print_json(record, None if a.no_episodes else ev.episodes)
    else:
        _print_summary(a, ev, elapsed, env.unwrapped.domain)
    return EXIT_OK


def _require(what: str) -> None:
    try:
        require(what)
    except MissingExtra as e:
        raise UsageError(str(e)) from None


class _TrainingView:
    """A rich progress bar with the current mean training return on a terminal, a plain
    line every few seconds elsewhere (a log file, CI)."""

    PLAIN_EVERY_S = 5.0

    def __init__(self, total: int, description: str, enabled: bool):
        self.total, self.description, self.enabled = total, description, enabled
        self.tty = err.is_terminal
        self._progress = self._task = None
        self._last = 0.0
        if enabled and self.tty:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

            self._progress = Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                                      "mean return {task.fields[ret]}", TimeElapsedColumn(), console=err,
                                      transient=True)
            self._progress.start()
            self._task = self._progress.add_task(description, total=total, ret="-")

    def update(self, timesteps: int, mean_return: float | None) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last < (0.2 if self.tty else self.PLAIN_EVERY_S):
            return
        self._last = now
        ret = "-" if mean_return is None else f"{mean_return:.3f}"
        if self._progress is not None:
            self._progress.update(self._task, completed=min(timesteps, self.total), ret=ret)
        else:
            print(f"{self.description}: {timesteps:,}/{self.total:,} timesteps, mean return {ret}",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._progress is not None:
            self._progress.stop()


def wants_baselines(a: argparse.Namespace) -> bool:
    """Whether ``pbrlang bench karel|minigrid --methods`` names a deep-RL baseline."""
    from pbrlang.bench_baselines import METHODS

    return a.suite in ("karel", "minigrid") and a.methods is not None and any(
        m.strip() in METHODS for m in a.methods.split(","))


def bench_baselines(a: argparse.Namespace, listed, log) -> int:
    """``pbrlang bench karel|minigrid --methods drl,drl-abs``: train, evaluate, write the page."""
    from pbrlang import bench_baselines as BB

    if a.suite == "baselines":
        raise UsageError("pbrlang bench baselines makes the page from recorded results (--from); train with "
                         "pbrlang bench karel|minigrid --methods drl,drl-abs")
    given = [f"--{k.replace('_', '-')}" for k in ("tables", "budget", "curriculum", "only_trials", "parts")
             if getattr(a, k) is not None]
    if given:
        raise UsageError(f"{', '.join(given)} go with the synthesis methods, not drl or drl-abs")
    methods = listed(a.methods, tuple(BB.METHODS), "method (drl and drl-abs run apart from synthesis)")
    suite_tasks, eval_default = BB.SUITES[a.suite]
    tasks = listed(a.tasks, suite_tasks, "task") or suite_tasks
    for flag, value in (("--timesteps", a.timesteps), ("--eval-seeds", a.eval_seeds)):
        if value is not None and value < 1:
            raise UsageError(f"{flag} must be at least 1, got {value}")
    _require("pbrlang bench --methods drl,drl-abs")
    settings = BB.BaselineBench(
        suite=a.suite, tasks=tasks, methods=methods, trials=a.trials,
        timesteps=a.timesteps or BB.FAIR_TIMESTEPS, eval_seeds=a.eval_seeds or eval_default, workers=a.workers or 1,
        out=Path(a.out), page=Path(a.page) if a.page else None)
    try:
        BB.bench_baselines(settings, log=log)
    except BB.RunFailed as e:
        err.print(str(e), markup=False)
        return e.returncode if e.returncode >= 128 else 1
    page = settings.page or settings.out / "baselines.md"
    out.print(page.read_text(), markup=False, end="")
    err.print(f"wrote {page} and {settings.out / f'baselines-{a.suite}.json'}", markup=False)
    return EXIT_OK
