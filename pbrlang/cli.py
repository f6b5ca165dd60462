"""The ``pbrlang`` command: run, check, fmt, synth, bench, baseline, envs.

Bad input (a syntax error, an unknown env id, a bad env arg) prints a positioned
one-screen error on stderr and exits with status 2; never a traceback.  Set
``PBRLANG_DEBUG=1`` to see tracebacks of internal errors.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterator

from rich.console import Console
from rich.table import Table

from pbrlang import __version__
from pbrlang.fileio import write_atomic
from pbrlang.lang.errors import PbrError

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2

out = Console(highlight=False, soft_wrap=True)
err = Console(stderr=True, highlight=False, soft_wrap=True)


class UsageError(Exception):
    """A problem with the command line or its inputs (exit status 2)."""


# ----- shared helpers ------------------------------------------------------------


def parse_env_args(pairs: list[str]) -> dict[str, Any]:
    """``["size=100", "blocked_move=crash"]`` -> ``{"size": 100, "blocked_move": "crash"}``."""
    args: dict[str, Any] = {}
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise UsageError(f"--env-arg expects key=value, got {pair!r}")
        if key in args:
            raise UsageError(f"--env-arg {key} is given twice")
        args[key] = _literal(key, raw.strip())
    return args


def _literal(key: str, raw: str) -> Any:
    """An env-arg value: a bool, an int, a float, else the text itself."""
    low = raw.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(raw)
    except ValueError:
        if raw.lstrip("+-").isdigit():  # over Python's limit on digits
            raise UsageError(f"--env-arg {key}: the integer has {len(raw)} digits, too many") from None
    try:
        x = float(raw)
    except ValueError:
        return raw
    if math.isinf(x) and "inf" not in low:
        raise UsageError(f"--env-arg {key}={raw[:20]}{'...' * (len(raw) > 20)}: the number is out of range")
    return x


def make_domain(env_id: str, env_args: dict[str, Any]):
    from pbrlang.domains import base

    try:
        return base.make(env_id, **env_args)
    except base.UnknownDomain:
        near = base.close_matches(env_id)
        hint = f"; did you mean {', '.join(near)}?" if near else ""
        raise UsageError(f"unknown env {env_id!r}{hint} (`pbrlang envs` lists them all)") from None
    except (base.BadEnvArg, TypeError) as e:
        raise UsageError(f"bad --env-arg for {env_id}: {e}") from None
    except ModuleNotFoundError as e:  # a domain whose simulator is an optional extra
        raise UsageError(f"env {env_id}: {e}") from None


def load_checked(path: str, domain=None, library: str | None = None):
    """Load a program with its imports and check it (against ``domain`` if given)."""
    from pbrlang.lang.check import check
    from pbrlang.lang.loader import load

    loaded = load(path, library)
    check(
        loaded.program,
        domain.signature if domain is not None else None,
        imported=loaded.imported,
        origins=loaded.origins,
        file=loaded.file,
        source=loaded.source,
    )
    return loaded


class LazyProgress:
    """A rich progress bar that appears only once work has taken over ``delay`` seconds."""

    def __init__(self, total: int, description: str, delay: float = 1.5, enabled: bool = True):
        self.total, self.description, self.delay, self.enabled = total, description, delay, enabled
        self.done = 0
        self.start = time.perf_counter()
        self._progress = None
        self._task = None

    def advance(self, n: int = 1) -> None:
        self.done += n
        if self._progress is None:
            if not self.enabled or time.perf_counter() - self.start < self.delay:
                return
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

            self._progress = Progress(
                "[progress.description]{task.description}",
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=err,
                transient=True,
            )
            self._progress.start()
            self._task = self._progress.add_task(self.description, total=self.total, completed=self.done)
        else:
            self._progress.update(self._task, completed=self.done)

    def close(self) -> None:
        if self._progress is not None:
            self._progress.stop()


def _pbr_files(paths: list[str]) -> Iterator[Path]:
    for p in paths:
        path = Path(p)
        if path.is_dir():
            yield from sorted(x for x in path.rglob("*.pbr") if x.is_file())
        elif path.exists():
            yield path
        else:
            raise UsageError(f"{p}: no such file or directory")


# ----- commands -------------------------------------------------------------------


MAX_RUN_SEEDS = 1_000_000
"""Most seeds one ``run`` evaluates (0.3 GB at most, with ``--json`` per-episode results); split
larger evaluations with ``--first-seed``."""


def cmd_run(a: argparse.Namespace) -> int:
    from pbrlang.runtime.evaluate import SerialEvaluator
    from pbrlang.runtime.outcome import Budget

    seeds = _run_seeds(a)
    if a.program.endswith(".zip"):
        from pbrlang.rl.command import cmd_run_model

        return cmd_run_model(a, seeds)
    for flag, value in (("--horizon", a.horizon), ("--fuel", a.fuel)):
        if value is not None and value < 1:
            raise UsageError(f"{flag} must be at least 1, got {value}")
    render = Path(a.render) if a.render else None
    if render is not None:
        _check_render_target(render)
    env_args = parse_env_args(a.env_arg)
    domain = make_domain(a.env, env_args)
    loaded = load_checked(a.program, domain, a.lib)
    program = loaded.linked()
    try:
        budget = Budget(horizon=a.horizon, fuel=a.fuel, sim_steps=a.sim_steps, seconds=a.seconds).checked()
    except ValueError as e:
        raise UsageError(str(e)) from None

    traced = _traced_episode(program, domain, seeds[0], budget, render is not None) if a.trace or render else None

    bar = LazyProgress(len(seeds), f"evaluating on {len(seeds):,} seeds")
    try:
        ev = SerialEvaluator().evaluate(program, domain, seeds, budget, progress=_every(0.2, bar.advance))
    finally:
        bar.close()
    elapsed = time.perf_counter() - bar.start
    record = {
        "program": a.program,
        "env": a.env,
        "env_args": env_args,
        "seeds": [seeds[0], seeds[-1]],
        **ev.summary(),
        "wall_time_s": round(elapsed, 4),
    }
    if a.json:
        _print_json(record, None if a.no_episodes else ev.episodes)
    else:
        if traced is not None and a.trace:
            _print_trace(traced)
        _print_summary(a, ev, elapsed, domain)
    if render is not None:
        _write_render(render, traced, domain, a.json)
    return EXIT_OK


def _every(seconds: float, advance: Callable[[int], None]) -> Callable[[int], None]:
    """``advance``, called at most every ``seconds`` with the count since: a progress
    bar updated per episode would cost more than a short episode."""
    pending, last = 0, time.perf_counter()

    def tick(n: int) -> None:
        nonlocal pending, last
        pending += n
        now = time.perf_counter()
        if now - last >= seconds:
            advance(pending)
            pending, last = 0, now

    return tick


def _run_seeds(a: argparse.Namespace) -> range:
    """The seeds ``run`` evaluates, as a range: never a list, whatever its length."""
    first, n = (a.seed, 1) if a.seed is not None else (a.first_seed, a.seeds)
    if n < 1:
        raise UsageError("--seeds must be at least 1")
    if n > MAX_RUN_SEEDS:
        raise UsageError(
            f"--seeds {n}: one run evaluates at most {MAX_RUN_SEEDS:,} seeds; "
            "split them into runs with --first-seed"
        )
    if first < 0:
        raise UsageError(f"seeds are non-negative integers, got {first}")
    return range(first, first + n)


def _print_json(record: dict, episodes) -> None:
    """``record`` as one JSON object, its per-episode list (if any) written entry by entry."""
    text = json.dumps(record)
    if episodes is None:
        print(text)
        return
    write = sys.stdout.write
    write(text[:-1] + ', "per_episode": [')
    for i, e in enumerate(episodes):
        entry = {"seed": e.seed, "reward": e.reward, "steps": e.steps, "status": e.status.value,
                 "success": e.success, **e.extras}
        write((", " if i else "") + json.dumps(entry))
    write("]}\n")


@dataclasses.dataclass
class TracedEpisode:
    """The first seed's episode as ``--trace`` and ``--render`` show it."""

    outcome: Any
    alpha0: int
    """alpha(sigma) of the initial state."""
    names: list[str]
    """The ground predicates, in alpha's bit order."""
    frames: Any = None
    """The :class:`~pbrlang.animation.Frames`, when rendering."""


def _traced_episode(program, domain, seed, budget, render: bool) -> TracedEpisode:
    from pbrlang.runtime.interpreter import Interpreter

    interp = Interpreter(program, domain, budget)
    world = domain.reset(seed)
    names = [f"{n}({', '.join(args)})" for n, args in domain.signature.ground_predicates()]
    traced = TracedEpisode(None, domain.abstraction()(world), names)
    if render:
        from pbrlang.animation import Frames

        try:
            first = domain.render_rgb(world)
        except NotImplementedError:
            raise UsageError(f"--render: {domain.id or type(domain).__name__} draws no pictures") from None
        traced.frames = Frames()
        traced.frames.add(lambda: first)
        traced.outcome = interp.run(
            world, trace=True, observer=lambda w, step: traced.frames.add(lambda: domain.render_rgb(w))
        )
    else:
        traced.outcome = interp.run(world, trace=True)
    return traced


def _check_render_target(path: Path) -> None:
    from pbrlang.animation import AnimationError, check_target

    try:
        check_target(path)
    except AnimationError as e:
        raise UsageError(f"--render: {e}") from None


def _write_render(path: Path, traced: TracedEpisode, domain, quiet: bool) -> None:
    """Write the animation after the results are printed; a failure is still exit 2."""
    from pbrlang.animation import write

    frames = traced.frames
    kept = frames.final(lambda: domain.render_rgb(traced.outcome.world))
    try:
        write(path, kept)
    except OSError as e:
        raise UsageError(f"--render: cannot write {path}: {e.strerror or e}") from None
    if not quiet:
        every = f", every {frames.stride}th step" if frames.stride > 1 else ""
        err.print(f"wrote {len(kept)} frames to {path}{every}", markup=False)


def _literals(names: list[str], bits: int, mask: int = -1) -> str:
    """The literals of ``bits`` (``p`` true, ``!p`` false), only those in ``mask``."""
    return " ".join(("" if bits >> i & 1 else "!") + n for i, n in enumerate(names) if mask >> i & 1)


MAX_TRACE_ROWS = 5000
"""Steps ``--trace`` prints; a longer episode's table would take minutes to lay out."""


def _print_trace(traced: TracedEpisode) -> None:
    """The initial abstract state once, then per step only the literals that changed."""
    outcome, names = traced.outcome, traced.names
    out.print(f"trace (first seed): {outcome.describe()}", markup=False)
    out.print(f"initial abstract state: {_literals(names, traced.alpha0)}", markup=False)
    table = Table(show_lines=False)
    table.add_column("#", justify="right")
    table.add_column("line", justify="right")
    table.add_column("action")
    table.add_column("reward", justify="right")
    table.add_column("abstract state: what changed")
    steps = outcome.trace or []
    before = traced.alpha0
    for st in steps[:MAX_TRACE_ROWS]:
        line = f"{st.span.line}" if st.span else ""
        changed = _literals(names, st.alpha_after, st.alpha_after ^ before) or "·"
        table.add_row(str(st.index), line, st.action, f"{st.reward:+.4g}" if st.reward else "0", changed)
        before = st.alpha_after
    out.print(table)
    if len(steps) > MAX_TRACE_ROWS:
        out.print(f"... {len(steps) - MAX_TRACE_ROWS:,} more steps (the trace shows the first {MAX_TRACE_ROWS:,})")


def _print_summary(a, ev, elapsed: float, domain) -> None:
    n = len(ev.episodes)
    table = Table(title=f"{a.program} on {a.env} ({n} episode{'s' * (n != 1)})", show_header=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("mean reward", f"{ev.mean_reward:.4f} (std {ev.std_reward:.4f})")
    table.add_row("min / max reward", f"{ev.min_reward:.4f} / {ev.max_reward:.4f}")
    table.add_row("success rate", f"{ev.success_rate:.1%}")
    for k, v in ev.extras.items():
        table.add_row(f"mean {k.replace('_', ' ')}", f"{v:.4f}")
    sim = f"; simulator steps {ev.total_sim_steps}" if ev.total_sim_steps != ev.total_steps else ""
    table.add_row("steps", f"mean {ev.mean_steps:.1f}, total {ev.total_steps}{sim}")
    stops = ", ".join(f"{k}: {v}" for k, v in sorted(ev.statuses.items()))
    table.add_row("endings", stops)
    if ev.budget_stops:
        first = next(e for e in ev.episodes if e.status.is_budget)
        table.add_row(
            "budget stops",
            f"[yellow]{ev.budget_stops}[/yellow] ({', '.join(f'{k}: {v}' for k, v in sorted(ev.budget_stops_by.items()))}; "
            f"first: seed {first.seed}, {first.status.value} at {first.where or '?'})",
        )
    holes = [e for e in ev.episodes if e.status.value == "hole"]
    if holes:
        table.add_row("holes reached", f"{len(holes)} (first at {holes[0].where})")
    table.add_row("time", f"{elapsed:.2f} s ({ev.total_steps / max(elapsed, 1e-9):,.0f} actions/s)")
    out.print(table)


def cmd_check(a: argparse.Namespace) -> int:
    domain = make_domain(a.env, parse_env_args(a.env_arg)) if a.env else None
    failed = 0
    for path in _pbr_files(a.paths):
        try:
            loaded = load_checked(str(path), domain, a.lib)
        except PbrError as e:
            failed += 1
            err.print(e.render(), markup=False)
            continue
        out.print(f"{path}: ok{_checked_against(loaded.program, a.env)}", markup=False)
    return EXIT_USAGE if failed else EXIT_OK


def _checked_against(program, env: str | None) -> str:
    """What a passing ``check`` vouched for: without a signature, names are not checked."""
    if env:
        return f" against {env}"
    if program.types or program.predicates or program.skills:
        return " against its own declarations"
    return " (syntax and procedures only; predicate, skill and object names not checked: give --env ID)"


def cmd_fmt(a: argparse.Namespace) -> int:
    from pbrlang.lang.parser import parse
    from pbrlang.lang.printer import print_program

    annotate = None
    if a.annotate:
        if not a.env:
            raise UsageError("fmt --annotate infers pre/postconditions by running the program: give --env ID")
        domain = make_domain(a.env, parse_env_args(a.env_arg))
        from pbrlang.runtime.annotate import infer_annotations

        annotate = lambda prog: infer_annotations(prog, domain, range(a.seeds))  # noqa: E731

    def formatted(source: str, name: str) -> str:
        prog = parse(source, name)
        if annotate is not None:
            prog = annotate(prog)
        return print_program(prog)

    from pbrlang.lang.source import decode, read_bounded, read_source

    if a.paths == ["-"]:
        sys.stdout.write(formatted(decode(read_bounded(sys.stdin.buffer, "<stdin>"), "<stdin>"), "<stdin>"))
        return EXIT_OK
    changed = errors = 0
    for path in _pbr_files(a.paths):
        try:
            source = read_source(path)
            new = formatted(source, str(path))
        except PbrError as e:
            errors += 1
            err.print(e.render(), markup=False)
            continue
        if new == source:
            continue
        changed += 1
        if a.check:
            out.print(f"would reformat {path}", markup=False)
            continue
        try:
            write_atomic(Path(os.path.realpath(path)), new)  # through a symlink: the link stays, its target changes
        except OSError as e:
            errors += 1
            err.print(f"{path}: error: cannot write: {e.strerror or e}", markup=False)
            continue
        out.print(f"reformatted {path}", markup=False)
    if errors:
        return EXIT_USAGE
    if a.check and changed:
        return EXIT_FAIL
    return EXIT_OK


EXIT_UNSOLVED = 3
"""``synth``: the search ended (budget, or nothing left to search) without solving the task."""

def _progress_interval() -> float:
    """Seconds between the plain progress lines ``synth`` prints when stderr is not a
    terminal: ``PBRLANG_PROGRESS_S``, else (or if that is not a positive number) 10."""
    try:
        seconds = float(os.environ.get("PBRLANG_PROGRESS_S", "10"))
    except ValueError:
        return 10.0
    return seconds if seconds > 0 and seconds != float("inf") else 10.0


MAX_WORKERS = 256
"""The most worker processes ``--workers`` may ask for: each is a process holding its own
domain, so a typo like ``--workers 100000`` would otherwise fork until memory runs out."""


def _check_workers(a: argparse.Namespace) -> None:
    """``--workers N``, when given, is from 1 to :data:`MAX_WORKERS` (before anything starts)."""
    if a.workers is not None and a.workers < 1:
        raise UsageError("--workers must be at least 1")
    if a.workers is not None and a.workers > MAX_WORKERS:
        raise UsageError(f"--workers must be at most {MAX_WORKERS}, got {a.workers}")


def cmd_synth(a: argparse.Namespace) -> int:
    from pbrlang.parallel import default_workers
    from pbrlang.synth import driver
    from pbrlang.synth.methods import METHOD_ALIASES, METHODS, default_method, method_label
    from pbrlang.synth.outputs import OutputError, OutputLock, check_dir
    from pbrlang.synth.stops import Stops
    from pbrlang.synth.task import check_task, load_task

    from pbrlang.synth import curriculum as C

    _check_workers(a)
    overrides = _synth_overrides(a)
    if C.is_curriculum(a.task):
        if a.lib is not None:
            raise UsageError(f"{a.task}: --lib goes with a task file; a curriculum names its own library")
        return _synth_curriculum(a, C, overrides)
    task = load_task(a.task)
    if a.lib is not None:
        task = dataclasses.replace(task, library=str(Path(a.lib).resolve()))
    elif task.procedures and task.library is None:
        raise UsageError(
            f"{a.task}: 'procedures' offers library procedures, but the task has no library: "
            "give --lib DIR (e.g. the library its curriculum wrote), or run its curriculum"
        )
    task = _override(task, overrides)
    domain = make_domain(task.env, {**task.env_args, **parse_env_args(a.env_arg)})
    driver.prepare(task, domain)  # library procedures join the DSL
    check_task(task, domain.signature)
    sketch = None if a.no_sketch else task.sketch
    if a.sketch is not None and a.no_sketch:
        raise UsageError("--sketch and --no-sketch contradict each other")
    sketch_file = "<sketch>"
    if a.sketch is not None:
        sketch, sketch_file = _sketch_argument(a.sketch)
    method = METHOD_ALIASES.get(a.method, a.method) if a.method else default_method(sketch)
    if method not in METHODS:
        raise UsageError(f"unknown --method {a.method!r}; choose from: {', '.join(METHODS)}")
    takes = METHODS[method].sketch
    if takes == "required" and sketch is None:
        raise UsageError(
            f"{a.task}: --method {method} completes a given loop sketch: give one with --sketch or "
            "`sketch = ...` in the task file, or use --method pbr to search for one"
        )
    if takes == "none":
        if a.sketch is not None:
            raise UsageError(f"--method {method} searches for its own sketch; --sketch goes with prog or sket+enumr")
        sketch = None  # these methods search sketches (or whole programs) themselves
    if sketch is not None:
        try:
            driver.sketch_program(sketch, domain, sketch_file)
        except ValueError as e:
            raise UsageError(f"bad sketch: {e}") from None
    workers = a.workers if a.workers is not None else default_workers()
    out_dir = Path(os.path.normpath(a.out if a.out else task.output_dir()))
    try:
        check_dir(out_dir)
        with OutputLock(out_dir, task.name), Stops() as stops:
            view = _SynthView(task, method_label(method, sketch), stops, a.json)
            try:
                s = driver.synthesize(task, domain, sketch, a.seed, view.search, stops.requested,
                                      eval_progress=view.evaluation, method=method, workers=workers)
            finally:
                view.close()
            return _synth_report(a, s, out_dir, stops)
    except OutputError as e:
        raise UsageError(str(e)) from None


def _synth_report(a: argparse.Namespace, s, out_dir: Path, stops) -> int:
    """Write the run's program and record, print them, and give the exit status: 0 solved,
    3 unsolved, 128 + the signal that stopped it, 1 when a worker died or nothing could be written."""
    from pbrlang.synth import driver

    r = s.record
    from pbrlang.synth.outputs import OutputError

    try:
        paths = driver.write_outputs(s, out_dir, a.annotate, overwrite=a.overwrite)
    except OSError as e:
        paths = None
        why = e.strerror or str(e)
    except OutputError as e:
        paths, why = None, str(e)
    if a.json:
        print(json.dumps(r))
    else:
        out.print(s.annotated_text if a.annotate else s.program_text, markup=False, end="")
        solved = f"{r['seeds_solved']}/{len(r['train_seeds'])} seeds"
        out.print(
            f"[bold]{r['status']}[/bold]: train reward {r['train_reward']:.4f} ({solved}), {driver.eval_text(r)}"
            + (f", success {r['eval_success_rate']:.1%}" if r["evaluated"] else "")
            + f"; {r['candidates']:,} candidates, {r['simulator_steps']:,} steps, {r['wall_time_s']:.2f} s"
            + driver.attempts_text(r) + driver.rounds_text(r)
        )
        if r.get("sketch_found"):
            out.print(f"{r['method_label']}: sketch {r['sketch_found']} after {r['mcts_iterations']:,} MCTS iterations"
                      if "mcts_iterations" in r else f"{r['method_label']}: sketch {r['sketch_found']}", markup=False)
    if paths is None:
        if a.json:  # the program is in the record; say it on stderr too
            err.print(s.program_text, markup=False, end="")
        err.print(f"pbrlang synth: error: could not write the results to {out_dir}: {why}; "
                  "the program is printed above", markup=False)
        return EXIT_FAIL
    if paths.kept is not None:
        why = (f"whose record {paths.kept.with_suffix('.json').name} is missing or unreadable, so it cannot be compared"
               if paths.unrecorded else f"a better result than this run's ({r['status']})")
        err.print(f"kept {paths.kept}, {why}; wrote this one beside it "
                  f"as {paths.program.name} and {paths.record.name} (--overwrite replaces it)", markup=False)
    if not a.json:
        out.print(f"wrote {paths.program} and {paths.record}", markup=False)
    if r.get("error"):
        err.print(f"pbrlang synth: error: {r['error']}; the best program so far is written", markup=False)
        return EXIT_FAIL
    if stops.signal is not None:
        err.print("interrupted: the best program so far and its record are written"
                  + ("" if r["evaluated"] else " (not evaluated)"), markup=False)
        return 128 + int(stops.signal)
    return EXIT_OK if r["status"] == "solved" else EXIT_UNSOLVED


def _sketch_argument(arg: str) -> tuple[str, str]:
    """``--sketch``: the sketch text and its name in errors.  An argument that looks like a
    path (it ends in ``.pbr``, or has a ``/`` and none of .pbr's punctuation) must be a file."""
    from pbrlang.lang.parser import read_source

    path = Path(arg)
    looks_like_path = arg.endswith(".pbr") or ("/" in arg and not any(c in arg for c in "{}();? \n"))
    if path.is_file() or looks_like_path:
        return read_source(path), arg
    return arg, "<sketch>"


def _synth_overrides(a: argparse.Namespace) -> dict[str, Any]:
    """The task settings given on the command line, held to the task file's bounds."""
    import math

    if a.seed < 0:
        raise UsageError(f"--seed must be at least 0, got {a.seed}")
    values = {"time_budget_s": a.time_budget, "max_candidates": a.max_candidates,
              "eval_seeds": a.eval_seeds, "lam": a.lam, "eval_scope": a.eval_scope}
    given = {key: (value, _OVERRIDE_FLAGS[key]) for key, value in values.items()}
    for key, (value, flag) in given.items():
        if value is None or key == "eval_scope":
            continue
        if key == "time_budget_s" and not (math.isfinite(value) and value > 0):
            raise UsageError(f"{flag} must be a positive number of seconds, got {value:g}")
        if key in ("max_candidates", "eval_seeds") and value < 1:
            raise UsageError(f"{flag} must be at least 1, got {value}")
        if key == "lam" and not (math.isfinite(value) and value >= 0):
            raise UsageError(f"{flag} must be a finite number at least 0, got {value:g}")
    return {key: value for key, (value, _) in given.items() if value is not None}


_OVERRIDE_FLAGS = {"time_budget_s": "--time-budget", "max_candidates": "--max-candidates",
                   "eval_seeds": "--eval-seeds", "lam": "--lambda", "eval_scope": "--eval-scope"}


def _override(task, overrides: dict[str, Any]):
    """The task with the command line's settings, each held to the task file's own bounds."""
    from pbrlang.synth.task import override

    for attr, value in overrides.items():
        task = override(task, _OVERRIDE_FLAGS[attr], **{attr: value})
    return task


class _SynthView:
    """What ``synth`` shows on stderr while it runs: a live line on a terminal (none with
    ``--json``), else a plain line now and then (:func:`_progress_interval`); then the evaluation,
    which a stop announces, shows the progress of, and skips when asked to."""

    def __init__(self, task, label: str, stops, quiet: bool):
        self.task, self.label, self.stops = task, label, stops
        self.terminal = err.is_terminal
        self.live, self.show = (None, None)
        if self.terminal and not quiet:
            self.live, self.show = _synth_display(task, label)
        elif not self.terminal:
            self.show = _plain_progress(task, label)
            err.print(f"searching: {task.name} {label}, time budget {task.time_budget_s:g} s, "
                      f"{task.max_candidates:,} candidates (a line every {_progress_interval():g} s)", markup=False)
        self.bar: LazyProgress | None = None
        self.last = time.perf_counter()
        self.interval = _progress_interval()

    def search(self, search) -> None:
        if self.bar is not None:  # the program missed the evaluation: the search starts again
            self.bar.close()
            self.bar = None
            self.stops.evaluating = False
            err.print("overfit: the program passed its training seeds, not the evaluation; "
                      "searching again with more validation worlds", markup=False)
        if self.show is not None:
            self.show(search)

    def evaluation(self, n: int) -> None:
        from pbrlang.synth.driver import EvaluationSkipped

        if self.bar is None:  # the search has ended
            self._stop_live()
            seeds = self.task.eval_seeds
            stopped = self.stops.signal is not None
            if stopped and not self.stops.skip_evaluation:
                err.print(f"stopping: evaluating the best program so far on {seeds:,} seeds "
                          "(Ctrl-C again to skip the evaluation)", markup=False)
            elif not stopped and not self.terminal:
                err.print(f"evaluating the program on {seeds:,} seeds", markup=False)
            self.last = time.perf_counter()
            self.bar = LazyProgress(seeds, f"evaluating on {seeds:,} seeds", delay=0.0 if stopped else 1.5,
                                    enabled=self.terminal)
            self.stops.evaluating = True
        if self.stops.skip_evaluation:
            err.print("stopping: the evaluation is skipped; writing the best program so far", markup=False)
            raise EvaluationSkipped
        self.bar.advance(n)
        now = time.perf_counter()
        if not self.terminal and now - self.last >= self.interval:
            self.last = now
            err.print(f"evaluating: {self.bar.done:,}/{self.task.eval_seeds:,} seeds", markup=False)

    def _stop_live(self) -> None:
        if self.live is not None:
            self.live.stop()
            self.live = None

    def close(self) -> None:
        self._stop_live()
        if self.bar is not None:
            self.bar.close()
        self.stops.evaluating = False


def _progress_cells(search, task, label: str, elapsed: float) -> list[str]:
    """The facts a progress line shows of a running search (any method's)."""
    st = search.stats
    best = search.best_reward
    cells = [f"{task.name} {label}", f"best reward {best:.4f}" if best > float("-inf") else "best reward -"]
    if hasattr(search, "running"):  # restart attempts side by side
        cells.append(f"attempts running {', '.join(map(str, search.running)) or '-'}")
    elif hasattr(search, "root"):  # PBR_Sket: the tree
        cells += [f"MCTS iterations {st.iterations:,}", f"sketches {st.leaves:,}"]
    else:
        cells += [f"seeds solved {min(search.i, task.train_seeds)}/{task.train_seeds}", f"queue {len(search.queue):,}"]
    return cells + [f"candidates {st.candidates:,}", f"{elapsed:.1f} s / {task.time_budget_s:g} s"]


def _plain_progress(task, label: str):
    """A progress callback that prints a plain line every :func:`_progress_interval` seconds."""
    start = time.perf_counter()
    last = [start]
    interval = _progress_interval()

    def progress(search) -> None:
        now = time.perf_counter()
        if now - last[0] >= interval:
            last[0] = now
            err.print(", ".join(_progress_cells(search, task, label, now - start)), markup=False)

    return progress


def _synth_curriculum(a: argparse.Namespace, C, overrides: dict[str, Any]) -> int:
    """``pbrlang synth CURRICULUM.toml``: every task in order, each solved one lifted into the library."""
    from pbrlang.parallel import default_workers
    from pbrlang.synth import driver
    from pbrlang.synth.outputs import OutputError
    from pbrlang.synth.stops import Stops

    cur = C.load_curriculum(a.task)

    def display(task):
        label = driver.method_label(driver.default_method(task.sketch), task.sketch)
        if err.is_terminal:
            return _synth_display(task, label) if not a.json else (None, None)
        return None, _plain_progress(task, label)

    def eval_progress(n: int) -> None:
        stops.evaluating = True  # a step's evaluation: the first Ctrl-C skips it, as for one task
        if stops.skip_evaluation:
            raise driver.EvaluationSkipped

    with Stops() as stops:
        try:
            results = C.run_curriculum(cur, a.seed, a.workers or default_workers(),
                                       log=lambda line: err.print(line, markup=False),
                                       should_stop=stops.requested,
                                       out_dir=Path(a.out) if a.out else None, display=display, overrides=overrides,
                                       overwrite=a.overwrite, eval_progress=eval_progress)
        except OutputError as e:
            raise UsageError(str(e)) from None
    if a.json:
        print(json.dumps([{"task": r.task, "status": r.status, "call": r.call, "eval_reward": r.eval_reward}
                          for r in results]))
    else:
        for r in results:
            reward = f"eval reward {r.eval_reward:.4f}" if r.eval_reward is not None else "not evaluated"
            out.print(f"{r.task}: {r.status}, {r.call or 'not lifted'}, {reward}", markup=False)
        out.print(f"library: {cur.library}", markup=False)
    if stops.signal is not None:
        return 128 + int(stops.signal)
    return EXIT_OK if results and results[-1].status in ("solved", "skipped") else EXIT_UNSOLVED


def _synth_display(task, label: str):
    from rich.live import Live

    start = time.perf_counter()
    live = Live(console=err, refresh_per_second=8, transient=True)
    live.start()

    def progress(search) -> None:
        cells = _progress_cells(search, task, label, time.perf_counter() - start)
        cells[0] = f"[bold]{task.name}[/bold] {label}"
        grid = Table.grid(padding=(0, 2))
        grid.add_row(*cells)
        live.update(grid)

    return live, progress


def cmd_bench(a: argparse.Namespace) -> int:
    from pbrlang import bench
    from pbrlang.parallel import default_workers

    def listed(value: str | None, allowed, what: str):
        if value is None:
            return None
        items = tuple(x.strip() for x in value.split(",") if x.strip())
        bad = [x for x in items if x not in allowed]
        if bad:
            raise UsageError(f"unknown {what} {', '.join(bad)}; choose from: {', '.join(allowed)}")
        return items

    from pbrlang.synth.driver import METHODS

    _check_workers(a)
    if a.trials < 1 or (a.eval_seeds is not None and a.eval_seeds < 1) or (a.budget is not None and a.budget <= 0):
        raise UsageError("--trials and --eval-seeds must be at least 1, and --budget positive")
    if a.recorded:
        given = [f"--{k.replace('_', '-')}" for k in ("tables", "methods", "tasks", "curriculum", "only_trials",
                                                      "parts", "eval_seeds", "budget", "workers", "timesteps")
                 if getattr(a, k) is not None]
        if given:
            raise UsageError(f"--from makes the page from recorded results alone; {', '.join(given)} "
                             "would change nothing (only --page and --out go with it)")
        return _bench_page(a)
    log = lambda line: err.print(line, markup=False)  # noqa: E731
    from pbrlang.rl.command import bench_baselines, wants_baselines

    if a.suite == "baselines" or wants_baselines(a):
        return bench_baselines(a, listed, log)
    if a.timesteps is not None:
        raise UsageError("--timesteps goes with --methods drl,drl-abs (the deep-RL baselines)")
    workers = a.workers if a.workers else default_workers()
    if a.suite == "minigrid":
        return _bench_minigrid(a, listed, workers, log)
    if a.suite == "highway":
        return _bench_highway(a, workers, log)
    if a.curriculum is not None or a.only_trials is not None or a.parts is not None:
        raise UsageError("--curriculum, --only-trials and --parts go with the minigrid suite")
    if a.suite == "interpreter":
        return _bench_interpreter(a, listed)
    settings = bench.BenchSettings(
        tables=listed(a.tables, tuple(bench.TABLE_VARIANTS), "table") or tuple(bench.TABLE_VARIANTS),
        tasks=listed(a.tasks, bench.KAREL_TASKS, "task") or bench.KAREL_TASKS,
        methods=listed(a.methods, METHODS, "method"),
        trials=a.trials,
        eval_seeds=a.eval_seeds or 1000,
        budget=a.budget or 600.0,
        workers=workers,
        out=Path(a.out),
        page=Path(a.page) if a.page else None,
    )
    bench.bench_karel(settings, log=log)
    page = settings.page or settings.out / "karel.md"
    out.print(page.read_text(), markup=False, end="")
    err.print(f"wrote {page} and {settings.out / 'karel.json'}", markup=False)
    return EXIT_OK


def _bench_page(a: argparse.Namespace) -> int:
    """``--from``: the page made again from recorded results; nothing runs."""
    from pbrlang import bench, bench_interpreter, bench_minigrid

    from pbrlang import bench_baselines, bench_highway

    make_page = {"karel": bench.page_from, "minigrid": bench_minigrid.page_from,
                 "interpreter": bench_interpreter.page_from, "baselines": bench_baselines.page_from,
                 "highway": bench_highway.page_from}[a.suite]
    page = Path(a.page or Path(a.out) / f"{a.suite}.md")
    try:
        text = make_page([Path(p) for p in a.recorded], page.parent)
        if a.suite == "baselines":
            bench_baselines.pictures_from([Path(p) for p in a.recorded], page.parent)
    except ValueError as e:
        raise UsageError(str(e)) from None
    write_atomic(page, text)
    out.print(text, markup=False, end="")
    err.print(f"wrote {page}", markup=False)
    return EXIT_OK


def _bench_interpreter(a: argparse.Namespace, listed) -> int:
    from pbrlang import bench_interpreter as I

    if a.tables is not None or a.methods is not None or a.budget is not None:
        raise UsageError("--tables, --methods and --budget go with the karel suite")
    tasks = listed(a.tasks, I.TASKS, "task") or I.TASKS
    out_dir = Path(a.out)
    page = Path(a.page) if a.page else out_dir / "interpreter.md"
    I.bench_interpreter(tasks, a.eval_seeds or 1000, a.trials, out_dir / "interpreter.json", page,
                        log=lambda line: err.print(line, markup=False))
    out.print(page.read_text(), markup=False, end="")
    err.print(f"wrote {page} and {out_dir / 'interpreter.json'}", markup=False)
    return EXIT_OK


def _bench_highway(a: argparse.Namespace, workers: int, log) -> int:
    from pbrlang import bench_highway as H

    given = [f"--{k.replace('_', '-')}" for k in ("tables", "methods", "tasks", "curriculum", "only_trials", "parts")
             if getattr(a, k) is not None]
    if given:
        raise UsageError(f"{', '.join(given)} do not go with the highway suite")
    settings = H.HighwayBench(trials=a.trials, eval_seeds=a.eval_seeds or 1000, budget=a.budget, workers=workers,
                              out=Path(a.out), page=Path(a.page) if a.page else None)
    H.bench_highway(settings, log=log)
    page = settings.page or settings.out / "highway.md"
    out.print(page.read_text(), markup=False, end="")
    err.print(f"wrote {page} and {settings.out / 'highway.json'}", markup=False)
    return EXIT_OK


def _bench_minigrid(a: argparse.Namespace, listed, workers: int, log) -> int:
    from pbrlang import bench_minigrid as M
    from pbrlang.synth.curriculum import load_curriculum
    from pbrlang.synth.task import load_task

    if a.tables is not None or a.methods is not None:
        raise UsageError("--tables and --methods go with the karel suite; minigrid runs the curriculum, "
                         "PBR without it, and larger rooms")
    trials = None
    if a.only_trials is not None:
        trials = tuple(int(t) for t in listed(a.only_trials, [str(t) for t in range(a.trials)], "trial"))
    curriculum = Path(a.curriculum) if a.curriculum else M.CURRICULUM
    names = tuple(load_task(f).name for f in load_curriculum(curriculum).tasks)
    settings = M.MiniGridBench(
        trials=a.trials,
        eval_seeds=a.eval_seeds or 5000,
        budget=a.budget,
        workers=workers,
        out=Path(a.out),
        scratch_tasks=listed(a.tasks, names, "task") or tuple(n for n in M.FIG20 if n in names),
        curriculum=curriculum,
        run_trials=trials,
        parts=listed(a.parts, M.PARTS, "part") or M.PARTS,
        page=Path(a.page) if a.page else None,
    )
    M.bench_minigrid(settings, log=log)
    page = settings.page or settings.out / "minigrid.md"
    out.print(page.read_text(), markup=False, end="")
    err.print(f"wrote {page} and {settings.out / 'minigrid.json'}", markup=False)
    return EXIT_OK


_GROUP_TITLES = {
    "task": "tasks",
    "curriculum": "curriculum steps",
    "validation": "validation worlds",
}


def cmd_envs(a: argparse.Namespace) -> int:
    from pbrlang.domains import base

    if a.show:
        domain = make_domain(a.show, parse_env_args(a.env_arg))
        settings = "".join(f" {k}={v}" for k, v in domain.env_args.items())
        out.print(f"// {domain.id}{settings}: horizon {domain.horizon} skill calls", markup=False)
        for line in domain.describe().splitlines():
            out.print(f"// {line}".rstrip(), markup=False)
        out.print(domain.signature.to_source(), end="", markup=False)
        return EXIT_OK
    specs = base.registered()
    for group in base.GROUPS:
        table = Table(title=_GROUP_TITLES[group], title_justify="left")
        table.add_column("id")
        table.add_column("summary")
        for s in specs:
            if s.group == group:
                table.add_row(s.id, s.summary)
        if table.row_count:
            out.print(table)
    table = Table(title="other names (stock simulator ids, Gymnasium ids)", title_justify="left")
    table.add_column("id")
    table.add_column("domain")
    for al in base.aliases():
        table.add_row(al.id, " ".join([al.domain, *(f"{k}={v}" for k, v in al.env_args.items())]))
    if table.row_count:
        out.print(table)
    return EXIT_OK


# ----- argument parsing ------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    from pbrlang.synth.methods import METHODS

    p = argparse.ArgumentParser(prog="pbrlang", description="Programming by reward: run, check and format .pbr programs.")
    p.add_argument("--version", action="version", version=f"pbrlang {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def env_args(sp, required: bool):
        sp.add_argument("--env", required=required, metavar="ID", help="domain id, e.g. karel-harvester (see `pbrlang envs`)")
        sp.add_argument("--env-arg", action="append", default=[], metavar="K=V", help="domain setting, e.g. size=100 (repeatable)")
        sp.add_argument("--lib", metavar="DIR", help="library directory for imports (default: the program's directory)")

    r = sub.add_parser("run", help="run a program (or a model saved by `pbrlang baseline`) on a domain over seeds")
    r.add_argument("program", metavar="PROG", help="a .pbr program, or a MODEL.zip of `pbrlang baseline`")
    env_args(r, True)
    g = r.add_mutually_exclusive_group()
    g.add_argument("--seeds", type=int, default=10, metavar="N", help="evaluate on seeds 0..N-1 (default 10, at most 1,000,000)")
    g.add_argument("--seed", type=int, metavar="S", help="run the single seed S")
    r.add_argument("--first-seed", type=int, default=0, metavar="S", help="start the --seeds range at S")
    r.add_argument("--horizon", type=int, metavar="H", help="budget on skill calls per episode (default: the domain's)")
    r.add_argument("--fuel", type=int, metavar="F",
                   help="budget on loop iterations and procedure calls per episode (default 10 x horizon)")
    r.add_argument("--sim-steps", type=int, metavar="N", help="budget on simulator steps per episode (default: none)")
    r.add_argument("--seconds", type=float, metavar="S", help="budget on wall-clock seconds per episode (default: none)")
    r.add_argument("--trace", action="store_true", help="print each step of the first episode")
    r.add_argument("--render", metavar="OUT.gif",
                   help="write an animation of the first episode: .gif, .png (animated PNG) or .mp4 (with ffmpeg)")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    r.add_argument("--no-episodes", action="store_true", help="with --json: the summary only, no per-episode list")
    r.set_defaults(func=cmd_run)

    c = sub.add_parser("check", help="check programs against a domain's signature")
    c.add_argument("paths", nargs="+", metavar="PATH")
    env_args(c, False)
    c.set_defaults(func=cmd_check)

    f = sub.add_parser("fmt", help="format programs in place (canonical layout)")
    f.add_argument("paths", nargs="+", metavar="PATH", help="files or directories; - reads stdin and writes stdout")
    f.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would be reformatted")
    f.add_argument("--annotate", action="store_true", help="add pre/postconditions inferred by running on --env")
    f.add_argument("--seeds", type=int, default=10, metavar="N", help="seeds run by --annotate (default 10)")
    env_args(f, False)
    f.set_defaults(func=cmd_fmt)

    y = sub.add_parser("synth", help="synthesize a program for a task file (PBR; or a baseline with --method)",
                       epilog="exit status: 0 solved, 3 not solved (budget spent or nothing left to search), "
                       "2 bad input, 130 / 143 stopped by SIGINT / SIGTERM (the best program so far is written), "
                       "1 an internal error or the results could not be written")
    y.add_argument("task", metavar="TASK.toml")
    y.add_argument("--sketch", metavar="SKETCH", help="loop sketch: .pbr text or a file (overrides the task's)")
    y.add_argument("--no-sketch", action="store_true", help="ignore the task's sketch (e.g. sket+enumr on MCTS sketches)")
    y.add_argument("--seed", type=int, default=0, help="run seed: picks the training seeds (default 0)")
    y.add_argument("--out", metavar="DIR", help="output directory (default: the task's out_dir)")
    y.add_argument("--overwrite", action="store_true",
                   help="replace the program already in --out even when it is better (default: write beside it)")
    y.add_argument("--annotate", action="store_true", help="print and write the program with inferred pre/postconditions")
    y.add_argument("--json", action="store_true", help="print the run record as one JSON object")
    y.add_argument(
        "--method", metavar="M",
        help="; ".join(f"{m.name}: {m.summary}" for m in METHODS.values())
        + "; default: prog when a sketch is given, else pbr",
    )
    y.add_argument("--workers", type=int, metavar="N", help="worker processes (default: the machine's cores)")
    y.add_argument("--time-budget", type=float, metavar="S", help="search time budget in seconds (overrides the task)")
    y.add_argument("--max-candidates", type=int, metavar="N", help="candidate budget (overrides the task)")
    y.add_argument("--eval-seeds", type=int, metavar="N", help="evaluation seeds (overrides the task)")
    y.add_argument("--lambda", dest="lam", type=float, metavar="L", help="structural-cost weight (overrides the task)")
    y.add_argument("--eval-scope", choices=["all", "progress"], help="seeds EVAL ranks by (overrides the task)")
    y.add_argument("--env-arg", action="append", default=[], metavar="K=V")
    y.add_argument("--lib", metavar="DIR",
                   help="library directory whose procedures the task is offered (a curriculum step on its own)")
    y.set_defaults(func=cmd_synth)

    b = sub.add_parser("bench", help="regenerate the paper's tables (Karel: 1, 2, 4, 5, 6, 7; MiniGrid: Fig. 21, "
                       "Table 8) or the interpreter's speed, and their page")
    b.add_argument("suite", choices=["karel", "minigrid", "interpreter", "highway", "baselines"],
                   help="benchmark suite (baselines: the deep-RL page from --from results)")
    b.add_argument("--tables", metavar="T,..", help="karel: tables to make (default all: 1,2,4,5,6,7)")
    b.add_argument("--methods", metavar="M,..", help="karel: only these methods (pbr, prog, enums, enumr, sket+enumr, "
                   "enums+prog); karel, minigrid: drl, drl-abs train the deep-RL baselines (needs the rl extra)")
    b.add_argument("--timesteps", type=int, metavar="N", help="drl, drl-abs: timesteps per training run (default 500000)")
    b.add_argument("--tasks", metavar="T,..", help="karel, interpreter: only these tasks (default: the 6 LEAPS tasks and doorkey); "
                   "minigrid: the tasks also run without the curriculum (default: the six of Fig. 20)")
    b.add_argument("--curriculum", metavar="FILE", help="minigrid: the curriculum (default tasks/minigrid/curriculum.toml)")
    b.add_argument("--trials", type=int, default=5, metavar="K", help="runs per cell, run seeds 0..K-1 (default 5; "
                   "interpreter: timed runs per task, the median is kept)")
    b.add_argument("--only-trials", metavar="K,..", help="minigrid: run only these trials of 0..K-1 (the tables "
                   "still cover every trial the results hold)")
    b.add_argument("--parts", metavar="P,..", help="minigrid: run only these parts: curriculum, scratch, larger "
                   "(default all; the tables still show what the others hold)")
    b.add_argument("--eval-seeds", type=int, metavar="N",
                   help="evaluation seeds (default: karel 1000, minigrid 5000; interpreter: episodes per task, 1000)")
    b.add_argument("--budget", type=float, metavar="S",
                   help="time budget per run in seconds (default: karel 600, minigrid each task file's)")
    b.add_argument("--workers", type=int, metavar="N",
                   help="worker processes per run; drl and drl-abs: envs side by side (default: the machine's cores)")
    b.add_argument("--out", default="out/bench", metavar="DIR", help="where <suite>.json and <suite>.md go (default out/bench)")
    b.add_argument("--page", metavar="FILE", help="write the Markdown page here instead of <out>/<suite>.md")
    b.add_argument("--from", dest="recorded", action="append", metavar="JSON",
                   help="make the page from these recorded results instead of running (repeatable; karel: a "
                        "cell comes from the last file that has it)")
    b.set_defaults(func=cmd_bench)

    bl = sub.add_parser("baseline", help="train a deep-RL baseline on a task file (PPO; needs the rl extra)",
                        description="Train the paper's DRL (ppo: PPO on the raw state) or DRL-abs (ppo-abs: recurrent "
                        "PPO on the abstract state) baseline on a task, then evaluate it on the task's evaluation seeds. "
                        "Needs the rl extra: pip install 'pbrlang[rl]'.")
    bl.add_argument("method", metavar="METHOD", help="ppo or ppo-abs")
    bl.add_argument("task", metavar="TASK.toml")
    bl.add_argument("--timesteps", type=int, default=500_000, metavar="N", help="training timesteps (default 500000)")
    bl.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    bl.add_argument("--workers", type=int, default=1, metavar="N", help="envs trained on side by side, in one batch in this process (default 1)")
    bl.add_argument("--eval-seeds", type=int, metavar="N", help="evaluation seeds 0..N-1 (default: the task's; 0 skips)")
    bl.add_argument("--out", metavar="DIR", help="output directory (default: the task's out_dir)")
    bl.add_argument("--json", action="store_true", help="print the run record as one JSON object")
    bl.add_argument("--time-budget", type=float, metavar="S", help="stop training after S seconds")
    bl.add_argument("--env-arg", action="append", default=[], metavar="K=V")
    bl.set_defaults(func=_cmd_baseline)

    e = sub.add_parser("envs", help="list domains, or print one's signature")
    e.add_argument("--show", metavar="ID", help="print the signature of domain ID in .pbr syntax")
    e.add_argument("--env-arg", action="append", default=[], metavar="K=V")
    e.set_defaults(func=cmd_envs)
    return p


def _cmd_baseline(a: argparse.Namespace) -> int:
    from pbrlang.rl.command import cmd_baseline

    return cmd_baseline(a)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as e:  # argparse already printed its usage message
        return EXIT_USAGE if e.code else EXIT_OK
    try:
        return a.func(a)
    except PbrError as e:
        err.print(e.render(), markup=False)
        return EXIT_USAGE
    except UsageError as e:
        err.print(f"pbrlang {a.command}: error: {e}", markup=False)
        return EXIT_USAGE
    except KeyboardInterrupt:
        err.print("interrupted")
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception as e:  # an internal error: one line, traceback on request
        if os.environ.get("PBRLANG_DEBUG"):
            raise
        err.print(f"pbrlang {a.command}: internal error: {type(e).__name__}: {e}", markup=False)
        err.print("set PBRLANG_DEBUG=1 to see the traceback, and please report it", markup=False)
        return EXIT_FAIL


if __name__ == "__main__":
    sys.exit(main())
