"""The ``pbrlang`` command: run, check, fmt, envs.

Bad input (a syntax error, an unknown env id, a bad env arg) prints a positioned
one-screen error on stderr and exits with status 2; never a traceback.  Set
``PBRLANG_DEBUG=1`` to see tracebacks of internal errors.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path
from typing import Any, Iterator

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
        if not sep or not key:
            raise UsageError(f"--env-arg expects key=value, got {pair!r}")
        args[key.strip()] = _literal(raw.strip())
    return args


def _literal(raw: str) -> Any:
    low = raw.lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(raw)
        except ValueError:
            pass
    return raw


def make_domain(env_id: str, env_args: dict[str, Any]):
    from pbrlang.domains import base

    try:
        return base.make(env_id, **env_args)
    except base.UnknownDomain:
        ids = ", ".join(s.id for s in base.registered())
        raise UsageError(f"unknown env {env_id!r}; registered: {ids}") from None
    except (base.BadEnvArg, TypeError) as e:
        raise UsageError(f"bad --env-arg for {env_id}: {e}") from None


def load_checked(path: str, domain=None, library: str | None = None):
    """Load a program with its imports and check it (against ``domain`` if given)."""
    from pbrlang.lang.check import check
    from pbrlang.lang.loader import load

    loaded = load(path, library)
    check(
        loaded.program,
        domain.signature if domain is not None else None,
        imported=loaded.imported,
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


def cmd_run(a: argparse.Namespace) -> int:
    from pbrlang.runtime.evaluate import SerialEvaluator
    from pbrlang.runtime.outcome import Budget

    domain = make_domain(a.env, parse_env_args(a.env_arg))
    loaded = load_checked(a.program, domain, a.lib)
    program = loaded.linked()
    budget = Budget(horizon=a.horizon, fuel=a.fuel)
    seeds = [a.seed] if a.seed is not None else list(range(a.first_seed, a.first_seed + a.seeds))
    if not seeds:
        raise UsageError("--seeds must be at least 1")

    traced = None
    if a.trace or a.render:
        traced = _traced_episode(program, domain, seeds[0], budget, a)

    bar = LazyProgress(len(seeds), f"evaluating on {len(seeds)} seeds", enabled=not a.json)
    try:
        ev = SerialEvaluator().evaluate(program, domain, seeds, budget, progress=bar.advance)
    finally:
        bar.close()
    elapsed = time.perf_counter() - bar.start
    summary = ev.summary()
    record = {
        "program": a.program,
        "env": a.env,
        "env_args": parse_env_args(a.env_arg),
        "seeds": [seeds[0], seeds[-1]],
        **summary,
        "wall_time_s": round(elapsed, 4),
        "per_episode": [
            {"seed": e.seed, "reward": e.reward, "steps": e.steps, "status": e.status.value, "success": e.success,
             **e.extras}
            for e in ev.episodes
        ],
    }
    if a.json:
        if a.no_episodes:
            del record["per_episode"]
        print(json.dumps(record))
        return EXIT_OK
    if traced is not None and a.trace:
        _print_trace(traced, domain)
    _print_summary(a, ev, elapsed, domain)
    return EXIT_OK


def _traced_episode(program, domain, seed, budget, a):
    from pbrlang.runtime.interpreter import Interpreter

    frames = []
    interp = Interpreter(program, domain, budget)
    world = domain.reset(seed)
    if a.render:
        frames.append(domain.render_rgb(world))
        outcome = interp.run(world, trace=True, observer=lambda w, step: frames.append(domain.render_rgb(w)))
        _write_gif(Path(a.render), frames)
        if not a.json:
            err.print(f"wrote {len(frames)} frames to {a.render}")
    else:
        outcome = interp.run(world, trace=True)
    return outcome


def _write_gif(path: Path, frames) -> None:
    from PIL import Image

    if not frames:
        raise UsageError("nothing to render")
    images = [Image.fromarray(f) for f in frames]
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=150, loop=0)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _literals(domain, bits: int) -> str:
    names = [f"{n}({', '.join(args)})" for n, args in domain.signature.ground_predicates()]
    return " ".join(("" if bits >> i & 1 else "!") + n for i, n in enumerate(names))


def _print_trace(outcome, domain) -> None:
    table = Table(title=f"trace (first seed): {outcome.describe()}", show_lines=False)
    table.add_column("#", justify="right")
    table.add_column("line", justify="right")
    table.add_column("action")
    table.add_column("reward", justify="right")
    table.add_column("alpha after (abstract state)")
    for st in outcome.trace or []:
        line = f"{st.span.line}" if st.span else ""
        table.add_row(str(st.index), line, st.action, f"{st.reward:+.4g}" if st.reward else "0", _literals(domain, st.alpha_after))
    out.print(table)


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
    table.add_row("steps", f"mean {ev.mean_steps:.1f}, total {ev.total_steps}")
    stops = ", ".join(f"{k}: {v}" for k, v in sorted(ev.statuses.items()))
    table.add_row("endings", stops)
    if ev.budget_stops:
        first = next(e for e in ev.episodes if e.status.is_budget)
        table.add_row(
            "budget stops",
            f"[yellow]{ev.budget_stops}[/yellow] (first: seed {first.seed}, {first.status.value} at {first.where or '?'})",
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


def cmd_synth(a: argparse.Namespace) -> int:
    import signal

    from pbrlang.parallel import default_workers
    from pbrlang.synth import driver
    from pbrlang.synth.task import check_task, load_task, with_overrides

    from pbrlang.synth import curriculum as C

    if C.is_curriculum(a.task):
        if a.lib is not None:
            raise UsageError(f"{a.task}: --lib goes with a task file; a curriculum names its own library")
        return _synth_curriculum(a, C)
    task = load_task(a.task)
    if a.lib is not None:
        task = dataclasses.replace(task, library=str(Path(a.lib).resolve()))
    elif task.procedures and task.library is None:
        raise UsageError(
            f"{a.task}: 'procedures' offers library procedures, but the task has no library: "
            "give --lib DIR (e.g. the library its curriculum wrote), or run its curriculum"
        )
    task = with_overrides(
        task,
        time_budget_s=a.time_budget,
        max_candidates=a.max_candidates,
        eval_seeds=a.eval_seeds,
        lam=a.lam,
        eval_scope=a.eval_scope,
    )
    domain = make_domain(task.env, {**task.env_args, **parse_env_args(a.env_arg)})
    driver.prepare(task, domain)  # library procedures join the DSL
    check_task(task, domain.signature)
    sketch = None if a.no_sketch else task.sketch
    if a.sketch is not None and a.no_sketch:
        raise UsageError("--sketch and --no-sketch contradict each other")
    if a.sketch is not None:
        sketch = Path(a.sketch).read_text(encoding="utf-8") if Path(a.sketch).is_file() else a.sketch
    method = {"sket+prog": "prog"}.get(a.method, a.method) if a.method else driver.default_method(sketch)
    if method not in driver.METHODS:
        raise UsageError(f"unknown --method {a.method!r}; choose from: {', '.join(driver.METHODS)}")
    if method == "prog" and sketch is None:
        raise UsageError(
            f"{a.task}: --method prog completes a given loop sketch: give one with --sketch or "
            "`sketch = ...` in the task file, or use --method pbr to search for one"
        )
    if method in ("pbr", "enums", "enumr", "enums+prog") and a.sketch is None:
        sketch = None  # these methods search sketches (or whole programs) themselves
    if method in ("pbr", "enums", "enumr", "enums+prog") and a.sketch is not None:
        raise UsageError(f"--method {method} searches for its own sketch; --sketch goes with prog or sket+enumr")
    if sketch is not None:
        try:
            driver.sketch_program(sketch, domain, a.sketch if a.sketch and Path(a.sketch).is_file() else "<sketch>")
        except ValueError as e:
            raise UsageError(f"bad sketch: {e}") from None
    if a.workers is not None and a.workers < 1:
        raise UsageError("--workers must be at least 1")
    workers = a.workers if a.workers is not None else default_workers()
    out_dir = Path(os.path.normpath(a.out if a.out else task.output_dir()))

    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    live = None
    try:
        progress = None
        if not a.json and err.is_terminal:
            live, progress = _synth_display(task, driver.method_label(method, sketch))
        s = driver.synthesize(task, domain, sketch, a.seed, progress, lambda: stop["signal"] is not None,
                              method=method, workers=workers)
    finally:
        if live is not None:
            live.stop()
        for sig, handler in old.items():
            signal.signal(sig, handler)
    prog_path, json_path = driver.write_outputs(s, out_dir, a.annotate)
    if a.json:
        print(json.dumps(s.record))
    else:
        out.print(s.annotated_text if a.annotate else s.program_text, markup=False, end="")
        r = s.record
        out.print(
            f"[bold]{r['status']}[/bold]: train reward {r['train_reward']:.4f} ({r['seeds_solved']}/{len(r['train_seeds'])} seeds), "
            f"eval reward {r['eval_reward']:.4f} over {task.eval_seeds} seeds, success {r['eval_success_rate']:.1%}; "
            f"{r['candidates']:,} candidates, {r['simulator_steps']:,} steps, {r['wall_time_s']:.2f} s"
            + driver.attempts_text(r)
        )
        if r.get("sketch_found"):
            out.print(f"{r['method_label']}: sketch {r['sketch_found']} after {r['mcts_iterations']:,} MCTS iterations"
                      if "mcts_iterations" in r else f"{r['method_label']}: sketch {r['sketch_found']}", markup=False)
        out.print(f"wrote {prog_path} and {json_path}", markup=False)
    if stop["signal"] is not None:
        err.print("interrupted: the best program so far and its record are written")
        return 128 + int(stop["signal"])
    return EXIT_OK


def _synth_curriculum(a: argparse.Namespace, C) -> int:
    """``pbrlang synth CURRICULUM.toml``: every task in order, each solved one lifted into the library."""
    import signal

    from pbrlang.parallel import default_workers
    from pbrlang.synth import driver

    cur = C.load_curriculum(a.task)
    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    def display(task):
        if a.json or not err.is_terminal:
            return None, None
        return _synth_display(task, driver.method_label(driver.default_method(task.sketch), task.sketch))

    overrides = {"time_budget_s": a.time_budget, "max_candidates": a.max_candidates, "eval_seeds": a.eval_seeds,
                 "lam": a.lam, "eval_scope": a.eval_scope}
    try:
        results = C.run_curriculum(cur, a.seed, a.workers or default_workers(),
                                   log=lambda line: err.print(line, markup=False),
                                   should_stop=lambda: stop["signal"] is not None,
                                   out_dir=Path(a.out) if a.out else None, display=display, overrides=overrides)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    if a.json:
        print(json.dumps([{"task": r.task, "status": r.status, "call": r.call, "eval_reward": r.eval_reward}
                          for r in results]))
    else:
        for r in results:
            out.print(f"{r.task}: {r.status}, {r.call or 'not lifted'}, eval reward {r.eval_reward:.4f}", markup=False)
        out.print(f"library: {cur.library}", markup=False)
    if stop["signal"] is not None:
        return 128 + int(stop["signal"])
    return EXIT_OK


def _synth_display(task, label: str):
    from rich.live import Live

    start = time.perf_counter()
    live = Live(console=err, refresh_per_second=8, transient=True)
    live.start()

    def progress(search) -> None:
        st = search.stats
        grid = Table.grid(padding=(0, 2))
        cells = [f"[bold]{task.name}[/bold] {label}"]
        if hasattr(search, "running"):  # restart attempts side by side
            best = search.best
            cells += [f"best reward {best:.4f}" if best > float("-inf") else "best reward -",
                      f"attempts running {', '.join(map(str, search.running)) or '-'}"]
        elif hasattr(search, "root"):  # PBR_Sket: the tree
            best = search.best.quality if search.best is not None else float("-inf")
            cells += [f"best reward {best:.4f}" if best > float("-inf") else "best reward -",
                      f"MCTS iterations {st.iterations:,}", f"sketches {st.leaves:,}"]
        else:
            best = search.best_reward
            cells += [f"best reward {best:.4f}" if best > float("-inf") else "best reward -",
                      f"seeds solved {min(search.i, task.train_seeds)}/{task.train_seeds}",
                      f"queue {len(search.queue):,}"]
        cells += [f"candidates {st.candidates:,}", f"{time.perf_counter() - start:.1f} s / {task.time_budget_s:g} s"]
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

    if a.trials < 1 or (a.eval_seeds is not None and a.eval_seeds < 1) or (a.budget is not None and a.budget <= 0):
        raise UsageError("--trials and --eval-seeds must be at least 1, and --budget positive")
    workers = a.workers if a.workers else default_workers()
    log = lambda line: err.print(line, markup=False)  # noqa: E731
    if a.suite == "minigrid":
        return _bench_minigrid(a, listed, workers, log)
    if a.curriculum is not None or a.only_trials is not None or a.parts is not None:
        raise UsageError("--curriculum, --only-trials and --parts go with the minigrid suite")
    settings = bench.BenchSettings(
        tables=listed(a.tables, tuple(bench.TABLE_VARIANTS), "table") or tuple(bench.TABLE_VARIANTS),
        tasks=listed(a.tasks, bench.KAREL_TASKS, "task") or bench.KAREL_TASKS,
        methods=listed(a.methods, METHODS, "method"),
        trials=a.trials,
        eval_seeds=a.eval_seeds or 1000,
        budget=a.budget or 600.0,
        workers=workers,
        out=Path(a.out),
    )
    bench.bench_karel(settings, log=log)
    out.print((settings.out / "karel.md").read_text(), markup=False, end="")
    err.print(f"wrote {settings.out / 'karel.md'} and {settings.out / 'karel.json'}", markup=False)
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
    )
    M.bench_minigrid(settings, log=log)
    out.print((settings.out / "minigrid.md").read_text(), markup=False, end="")
    err.print(f"wrote {settings.out / 'minigrid.md'} and {settings.out / 'minigrid.json'}", markup=False)
    return EXIT_OK


def cmd_envs(a: argparse.Namespace) -> int:
    from pbrlang.domains import base

    if a.show:
        domain = make_domain(a.show, parse_env_args(a.env_arg))
        out.print(f"// {a.show}: horizon {domain.horizon} skill calls", markup=False)
        for line in domain.describe().splitlines():
            out.print(f"// {line}".rstrip(), markup=False)
        out.print(domain.signature.to_source(), end="", markup=False)
        return EXIT_OK
    table = Table(title="registered domains")
    table.add_column("id")
    table.add_column("summary")
    for s in base.registered():
        table.add_row(s.id, s.summary)
    out.print(table)
    return EXIT_OK


# ----- argument parsing ------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pbrlang", description="Programming by reward: run, check and format .pbr programs.")
    p.add_argument("--version", action="version", version=f"pbrlang {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def env_args(sp, required: bool):
        sp.add_argument("--env", required=required, metavar="ID", help="domain id, e.g. karel-harvester (see `pbrlang envs`)")
        sp.add_argument("--env-arg", action="append", default=[], metavar="K=V", help="domain setting, e.g. size=100 (repeatable)")
        sp.add_argument("--lib", metavar="DIR", help="library directory for imports (default: the program's directory)")

    r = sub.add_parser("run", help="run a program on a domain over seeds")
    r.add_argument("program", metavar="PROG")
    env_args(r, True)
    g = r.add_mutually_exclusive_group()
    g.add_argument("--seeds", type=int, default=10, metavar="N", help="evaluate on seeds 0..N-1 (default 10)")
    g.add_argument("--seed", type=int, metavar="S", help="run the single seed S")
    r.add_argument("--first-seed", type=int, default=0, metavar="S", help="start the --seeds range at S")
    r.add_argument("--horizon", type=int, metavar="H", help="budget on skill calls per episode (default: the domain's)")
    r.add_argument("--fuel", type=int, metavar="F", help="budget on loop iterations per episode (default 10 x horizon)")
    r.add_argument("--trace", action="store_true", help="print each step of the first episode")
    r.add_argument("--render", metavar="OUT.gif", help="write an animation of the first episode")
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

    y = sub.add_parser("synth", help="synthesize a program for a task file (PBR; or a baseline with --method)")
    y.add_argument("task", metavar="TASK.toml")
    y.add_argument("--sketch", metavar="SKETCH", help="loop sketch: .pbr text or a file (overrides the task's)")
    y.add_argument("--no-sketch", action="store_true", help="ignore the task's sketch (e.g. sket+enumr on MCTS sketches)")
    y.add_argument("--seed", type=int, default=0, help="run seed: picks the training seeds (default 0)")
    y.add_argument("--out", metavar="DIR", help="output directory (default: the task's out_dir)")
    y.add_argument("--annotate", action="store_true", help="print and write the program with inferred pre/postconditions")
    y.add_argument("--json", action="store_true", help="print the run record as one JSON object")
    y.add_argument(
        "--method", metavar="M",
        help="pbr (MCTS over sketches + PBR_Prog), prog (PBR_Prog on the given sketch), enums, enumr, "
        "sket+enumr (EnumR on the given sketch, else on MCTS sketches), enums+prog; "
        "default: prog when a sketch is given, else pbr",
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

    b = sub.add_parser("bench", help="regenerate the paper's tables (Karel: 1, 2, 4, 5, 6, 7; MiniGrid: Fig. 21, Table 8)")
    b.add_argument("suite", choices=["karel", "minigrid"], help="benchmark suite")
    b.add_argument("--tables", metavar="T,..", help="karel: tables to make (default all: 1,2,4,5,6,7)")
    b.add_argument("--methods", metavar="M,..", help="karel: only these methods (pbr, prog, enums, enumr, sket+enumr, enums+prog)")
    b.add_argument("--tasks", metavar="T,..", help="karel: only these tasks (default: the 6 LEAPS tasks and doorkey); "
                   "minigrid: the tasks also run without the curriculum (default: the six of Fig. 20)")
    b.add_argument("--curriculum", metavar="FILE", help="minigrid: the curriculum (default tasks/minigrid/curriculum.toml)")
    b.add_argument("--trials", type=int, default=5, metavar="K", help="runs per cell, run seeds 0..K-1 (default 5)")
    b.add_argument("--only-trials", metavar="K,..", help="minigrid: run only these trials of 0..K-1 (the tables "
                   "still cover every trial the results hold)")
    b.add_argument("--parts", metavar="P,..", help="minigrid: run only these parts: curriculum, scratch, larger "
                   "(default all; the tables still show what the others hold)")
    b.add_argument("--eval-seeds", type=int, metavar="N", help="evaluation seeds (default: karel 1000, minigrid 5000)")
    b.add_argument("--budget", type=float, metavar="S",
                   help="time budget per run in seconds (default: karel 600, minigrid each task file's)")
    b.add_argument("--workers", type=int, metavar="N", help="worker processes per run (default: the machine's cores)")
    b.add_argument("--out", default="out/bench", metavar="DIR", help="where <suite>.json and <suite>.md go (default out/bench)")
    b.set_defaults(func=cmd_bench)

    e = sub.add_parser("envs", help="list domains, or print one's signature")
    e.add_argument("--show", metavar="ID", help="print the signature of domain ID in .pbr syntax")
    e.add_argument("--env-arg", action="append", default=[], metavar="K=V")
    e.set_defaults(func=cmd_envs)
    return p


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
