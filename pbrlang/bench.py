"""``pbrlang bench karel``: regenerate the paper's Karel tables (§5.1, Appendices B, C).

Every cell is ``trials`` synthesis runs (run seeds 0..K-1, so different training
seeds), each evaluated on evaluation seeds 0..E-1, exactly as ``pbrlang synth``
does them.  Results go to ``<out>/karel.json`` after every run — a bench that is
stopped keeps what it finished, and running it again skips runs already there
with the same settings — and the page to ``<out>/karel.md`` (or ``--page``).
The JSON keeps the settings, so a page can be made again from one or more
recorded results files without running a search (``page_from``): the pages in
docs/benchmarks/ are made so, and a test checks they are.

Tables: 1 and 2 (mean reward and time of PBR against EnumS, EnumR,
PBR_Sket+EnumR and EnumS+PBR_Prog), 4 (PBR's programs at 100x100), 5 and 6
(Sket+EnumR and Sket+PBR_Prog with the ground-truth sketch, against PBR) and
7 (PBR's time for lambda in 0.02, 0.04, 0.1, 0.2 and cost only).
"""

from __future__ import annotations

import contextlib
import datetime
import json
import multiprocessing as mp
import os
import platform
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.domains.base import make
from pbrlang.fileio import write_atomic
from pbrlang.lang.parser import parse
from pbrlang.parallel import evaluator
from pbrlang.runtime.outcome import Budget
from pbrlang.synth import driver
from pbrlang.synth.task import load_task, with_overrides

ROOT = Path(__file__).resolve().parents[1]
KAREL_TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey")
LARGE_TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "harvester")
"""Tasks with a size setting (Table 4 evaluates their PBR programs at 100x100)."""
LAMBDAS = ("0.02", "0.04", "0.1", "0.2", "cost")

PAPER_REWARD = {  # Table 1 (mean reward over 1000 seeds)
    "EnumS": (0.00, 1.00, 1.00, 1.00, 0.02, 0.56),
    "EnumR": (0.80, 1.00, 1.00, 1.00, 0.02, 0.56),
    "PBR_Sket+EnumR": (0.00, 1.00, 0.40, 0.00, 0.00, 0.36),
    "EnumS+PBR_Prog": (1.00,) * 6,
    "PBR": (1.00,) * 6,
}
PAPER_TIME = {  # Tables 2, 6 and 7 (seconds; None: >2hrs)
    "EnumS": (None, 1170.82, 1609.06, 3611.09, None, None),
    "EnumR": (None, 1187.31, 184.21, 2980.31, None, None),
    "PBR_Sket+EnumR": (None, 221.79, None, None, None, None),
    "EnumS+PBR_Prog": (20.13, 3.76, 3.10, 135.04, 890.12, 1262.79),
    "PBR": (22.02, 3.52, 2.85, 124.83, 537.67, 171.38),
    "Sket+EnumR": (142.15, 24.50, None, 3274.66, None, 685.35),
    "Sket+PBR_Prog": (6.10, 0.38, 0.44, 51.99, 31.13, 21.46),
}


@dataclass(frozen=True)
class Variant:
    """One row of a table: a method with its settings."""

    label: str
    method: str
    use_sketch: bool = False
    lam: str | None = None

    def key(self) -> str:
        return f"{self.method}|sketch={self.use_sketch}|lambda={self.lam}"


MAIN = (
    Variant("EnumS", "enums"),
    Variant("EnumR", "enumr", lam="0.1"),  # the paper tuned EnumR's lambda to 0.1
    Variant("PBR_Sket+EnumR", "sket+enumr"),
    Variant("EnumS+PBR_Prog", "enums+prog"),
    Variant("PBR", "pbr"),
)
ABLATION = (Variant("Sket+EnumR", "sket+enumr", use_sketch=True), Variant("Sket+PBR_Prog", "prog", use_sketch=True))
LAMBDA = tuple(Variant(f"lambda={v}" if v != "cost" else "cost only", "pbr", lam=v) for v in LAMBDAS)

TABLE_VARIANTS = {"1": MAIN, "2": MAIN, "4": (MAIN[-1],), "5": ABLATION + (MAIN[-1],), "6": ABLATION + (MAIN[-1],), "7": LAMBDA}


@dataclass
class BenchSettings:
    tables: tuple[str, ...]
    tasks: tuple[str, ...]
    methods: tuple[str, ...] | None
    trials: int
    eval_seeds: int
    budget: float
    workers: int
    out: Path
    page: Path | None = None
    """Where the Markdown page goes (None: ``<out>/karel.md``)."""

    def record(self) -> dict:
        """What the JSON keeps so that a page can be made from it alone."""
        return {"tables": list(self.tables), "tasks": list(self.tasks), "methods": self.methods and list(self.methods),
                "trials": self.trials, "eval_seeds": self.eval_seeds, "budget": self.budget, "workers": self.workers}

    @classmethod
    def from_record(cls, r: dict, out: Path) -> "BenchSettings":
        return cls(tables=tuple(r["tables"]), tasks=tuple(r["tasks"]), methods=r["methods"] and tuple(r["methods"]),
                   trials=r["trials"], eval_seeds=r["eval_seeds"], budget=r["budget"], workers=r["workers"], out=out)

    def command(self) -> str:
        """The ``pbrlang bench karel`` command line that makes these runs."""
        parts = ["pbrlang bench karel", "--tables", ",".join(self.tables)]
        if self.methods:
            parts += ["--methods", ",".join(self.methods)]
        if self.tasks != KAREL_TASKS:
            parts += ["--tasks", ",".join(self.tasks)]
        return " ".join(parts + ["--trials", str(self.trials), "--budget", f"{self.budget:g}",
                                 "--eval-seeds", str(self.eval_seeds), "--workers", str(self.workers)])


def _task(name: str, v: Variant, s: BenchSettings):
    t = load_task(ROOT / "tasks" / "karel" / f"{name}.toml")
    changes = {"time_budget_s": s.budget, "eval_seeds": s.eval_seeds}
    if v.lam == "cost":
        changes["cost_only"] = True
    elif v.lam is not None:
        changes["lam"] = float(v.lam)
    return with_overrides(t, **changes)


def _synthesize(name: str, v: Variant, s: BenchSettings, trial: int) -> dict:
    task = _task(name, v, s)
    domain = make(task.env, **task.env_args)
    return driver.synthesize(task, domain, task.sketch if v.use_sketch else None, trial,
                             method=v.method, workers=s.workers).record


def _isolated(fn, *args):
    """Run ``fn`` in a fresh child process, as ``pbrlang synth`` would run: a long-lived
    process grows a heap that slowed CleanHouse's search by a quarter."""
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        return pool.submit(fn, *args).result()


def run_key(v: Variant, task: str, trial: int, s: BenchSettings) -> str:
    return f"{v.key()}|{task}|trial={trial}|budget={s.budget:g}|eval={s.eval_seeds}"


def bench_karel(s: BenchSettings, log: Callable[[str], None] = print) -> dict:
    """Run what the chosen tables need (skipping finished runs) and write JSON and Markdown."""
    s.out.mkdir(parents=True, exist_ok=True)
    json_path = s.out / "karel.json"
    data = _load(json_path, {"runs": {}, "large": {}})
    variants = list(dict.fromkeys(v for t in s.tables for v in TABLE_VARIANTS[t]))
    if s.methods:
        variants = [v for v in variants if v.method in s.methods]
    for v in variants:
        for name in s.tasks:
            if v.use_sketch and load_task(ROOT / "tasks" / "karel" / f"{name}.toml").sketch is None:
                continue  # the task file has no ground-truth sketch
            for trial in range(s.trials):
                key = run_key(v, name, trial, s)
                if key in data["runs"]:
                    continue
                t0 = time.perf_counter()
                r = _isolated(_synthesize, name, v, s, trial)
                data["runs"][key] = {k: r.get(k) for k in (
                    "task", "method", "method_label", "seed", "status", "search_time_s", "wall_time_s", "candidates",
                    "train_reward", "eval_reward", "eval_std", "sketch_found", "program", "lambda")}
                data["runs"][key]["variant"] = v.label
                log(f"{v.label:16s} {name:13s} trial {trial}: {r['status']:9s} eval {r['eval_reward']:.3f} "
                    f"in {r['search_time_s']:.2f} s ({r['candidates']:,} candidates; {time.perf_counter() - t0:.1f} s wall)")
                save(data, json_path, s.record())
    if "4" in s.tables:
        _large(data, s, log)
    save(data, json_path, s.record())
    write_atomic(s.page or s.out / "karel.md", render([(str(json_path), data)], (s.page or s.out / "karel.md").parent))
    return data


def _large(data: dict, s: BenchSettings, log) -> None:
    """Table 4: each PBR program evaluated at 100x100 (fewer seeds for slow tasks)."""
    seeds = {"maze": 200, "harvester": 50}
    for name in s.tasks:
        if name not in LARGE_TASKS:
            continue
        for trial in range(s.trials):
            key = run_key(MAIN[-1], name, trial, s)
            run = data["runs"].get(key)
            if run is None or key in data["large"]:
                continue
            domain = make(f"karel-{name}", size=100)
            n = min(seeds.get(name, s.eval_seeds), s.eval_seeds)
            ev = evaluator(s.workers).evaluate(parse(run["program"]), domain, range(n), Budget())
            data["large"][key] = {"task": name, "trial": trial, "seeds": n, "reward": ev.mean_reward}
            log(f"Table 4 {name:13s} trial {trial}: {ev.mean_reward:.3f} at 100x100 over {n} seeds")


def _load(path: Path, empty: dict) -> dict:
    """The results so far (a bench resumes from them), or ``empty``."""
    return json.loads(path.read_text()) if path.exists() else empty


def save(data: dict, path: Path, settings: dict) -> None:
    """Write the results with the settings, machine and date a page is made from."""
    data["settings"] = settings
    data["machine"] = (f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()}, "
                       f"workers {settings['workers']})")
    data["date"] = datetime.date.today().isoformat()
    write_atomic(path, json.dumps(data, indent=1) + "\n")


def recorded(path: Path, suite: str, keys: tuple[str, ...]) -> dict:
    """Recorded results for a page; an error naming the file when they are not ``pbrlang bench
    suite``'s (its results hold ``keys``, and ``settings`` holds what the page needs)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: cannot read recorded results: {e}") from None
    if not isinstance(data, dict) or not isinstance(data.get("settings"), dict) or any(k not in data for k in keys):
        raise ValueError(f"{path}: not the results of a pbrlang bench {suite} run")
    return data


# ----- the page ------------------------------------------------------------------------------

Source = tuple[str, dict]
"""A results file as the page names it, and its contents."""


def _settings(src: Source) -> BenchSettings:
    return BenchSettings.from_record(src[1]["settings"], Path("."))


def _cell(sources: list[Source], v: Variant, name: str) -> tuple[list[dict], BenchSettings | None]:
    """The runs of one table cell: from the last source that has them."""
    for src in reversed(sources):
        s = _settings(src)
        runs = [r for t in range(s.trials) if (r := src[1]["runs"].get(run_key(v, name, t, s))) is not None]
        if runs:
            return runs, s
    return [], None


def _large_cell(sources: list[Source], name: str) -> list[dict]:
    for src in reversed(sources):
        s = _settings(src)
        vals = [x for t in range(s.trials) if (x := src[1].get("large", {}).get(run_key(MAIN[-1], name, t, s)))]
        if vals:
            return vals
    return []


def _mean_std(xs: list[float]) -> str:
    if not xs:
        return "-"
    if len(xs) == 1:
        return f"{xs[0]:.2f}"
    return f"{statistics.fmean(xs):.2f} ({statistics.pstdev(xs):.2f})"


def _solved(runs: list[dict]) -> list[dict]:
    return [r for r in runs if r["eval_reward"] >= 1.0 - 1e-9]


def _time_cell(runs: list[dict], s: BenchSettings | None) -> str:
    if not runs:
        return "-"
    ok = _solved(runs)
    if not ok:
        return f">{s.budget:g}s"
    times = [r["search_time_s"] for r in runs]
    if len(times) == 1:
        return f"{times[0]:.2f}"
    cell = f"{statistics.fmean(times):.2f} ({statistics.pstdev(times):.2f}); median {statistics.median(times):.2f}"
    if len(ok) < len(runs):
        cell += f"; {len(ok)}/{len(runs)} at 1.0"
    return cell


def _median_cell(runs: list[dict], s: BenchSettings | None) -> str:
    """The headline time: the median over trials when every trial reached 1.0."""
    if not runs:
        return "-"
    if len(_solved(runs)) < len(runs):
        return f">{s.budget:g}s" if not _solved(runs) else f">{s.budget:g}s ({len(_solved(runs))}/{len(runs)} at 1.0)"
    return f"{statistics.median(r['search_time_s'] for r in runs):.2f}"


def _paper(label: str, name: str) -> str:
    if label not in PAPER_TIME or name not in KAREL_TASKS[:6]:
        return "-"
    x = PAPER_TIME[label][KAREL_TASKS.index(name)]
    return ">2h" if x is None else f"{x:g}"


def render(sources: list[Source], page_dir: Path) -> str:
    """The page: the headline table against the paper, what was run, then the paper's tables;
    links to the results files are relative to ``page_dir``."""
    settings = [_settings(src) for src in sources]
    tables = [t for t in TABLE_VARIANTS if any(t in s.tables for s in settings)]
    tasks = [n for n in KAREL_TASKS if any(n in s.tasks for s in settings)]
    present = [v for v in dict.fromkeys(v for t in tables for v in TABLE_VARIANTS[t])
               if any(_cell(sources, v, n)[0] for n in tasks)]
    lead = [v for v in (MAIN[-1], ABLATION[-1]) if v in present]
    head = ["task"] + [c for v in lead for c in (f"{v.label} reward", f"{v.label} time (s)",
                                                  f"paper {v.label} (s)")]
    large = "4" in tables and any(_large_cell(sources, n) for n in tasks)
    head += ["PBR at 100×100"] if large else []
    title = "PBR" if MAIN[-1] in lead else (lead[0].label if lead else "Karel")
    lines = [f"# Karel: {title} against the paper (Tables {', '.join(tables)})", "",
             "| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for n in tasks:
        row = [n]
        for v in lead:
            runs, s = _cell(sources, v, n)
            reward = f"{statistics.fmean(r['eval_reward'] for r in runs):.2f}" if runs else "-"
            row += [reward + (f" ({len(_solved(runs))}/{len(runs)} at 1.0)" if len(runs) > 1 else ""),
                    _median_cell(runs, s), _paper(v.label, n)]
        if large:
            vals = _large_cell(sources, n)
            row.append(f"{min(x['reward'] for x in vals):.3f} (min of {len(vals)})" if vals else "-")
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "Reward: the synthesized program's mean reward over the evaluation seeds, mean over trials (a trial is one "
        "synthesis run with its own run seed, so its own training worlds, in a fresh process). Time: search seconds "
        "until the program is found, median over trials; `>Bs`: not every trial reached 1.0 within B seconds. "
        "Paper: its Tables 2 and 6 (2-hour budget). The methods are the paper's (§5.1); how each runs here: "
        f"[synthesis]({link(str(ROOT / 'docs' / 'synthesis.md'), page_dir)})."
        + (" 100×100: the lowest reward of a trial's program on 100×100 worlds (Table 4)." if large else "")
        + (" DoorKey is not among the paper's tables; with a curriculum (the key first) PBR solves it: "
           "`pbrlang bench minigrid --curriculum tasks/karel/doorkey-curriculum/curriculum.toml`."
           if "doorkey" in tasks else ""),
        "",
        "## How it was run",
        "",
    ]
    for (path, data), s in zip(sources, settings):
        lines += [f"- `{s.command()}` → [`{path}`]({link(path, page_dir)}): {data.get('machine', '?')}, "
                  f"{data.get('date', '?')}; {s.trials} trial{'s' if s.trials > 1 else ''}, evaluation seeds 0..{s.eval_seeds - 1}."
                  + (f" {data['settings']['note']}" if data["settings"].get("note") else "")]
    lines += ["", "A cell comes from the last of these files that has it. Make this page again from them with "
              "`pbrlang bench karel " + " ".join(f"--from {p}" for p, _ in sources) + " --page PAGE`.", ""]
    lines += _tables(sources, tables, tasks, present)
    return "\n".join(lines)


def link(path: str, page_dir: Path) -> str:
    """``path`` as a relative link from a page in ``page_dir``."""
    return Path(os.path.relpath(Path(path).resolve(), page_dir.resolve())).as_posix()


def _tables(sources: list[Source], tables: list[str], tasks: list[str], present: list[Variant]) -> list[str]:
    lines = []
    head = "| method | " + " | ".join(tasks) + " |"
    rule = "|---|" + "---:|" * len(tasks)

    def table(title: str, variants, cell) -> None:
        rows = [v for v in variants if v in present]
        if rows:
            lines.extend([f"## {title}", "", head, rule])
            lines.extend(f"| {v.label} | " + " | ".join(cell(v, n) for n in tasks) + " |" for v in rows)
            lines.append("")

    def reward(v, n):
        return _mean_std([r["eval_reward"] for r in _cell(sources, v, n)[0]])

    def timing(v, n):
        return _time_cell(*_cell(sources, v, n))

    if "1" in tables:
        table("Table 1: mean reward (std)", MAIN, reward)
    if "2" in tables:
        table("Table 2: time in seconds, mean (std)", MAIN, timing)
    if "4" in tables:
        lines.extend(["## Table 4: PBR's programs at 100×100", "", "| task | reward per trial |", "|---|---|"])
        for n in tasks:
            if vals := _large_cell(sources, n):
                lines.append(f"| {n} | " + ", ".join(f"{x['reward']:.3f}" for x in vals)
                             + f" ({vals[0]['seeds']} seeds each) |")
        lines.append("")
    if "5" in tables:
        table("Table 5: mean reward (std), ground-truth sketch given", ABLATION + (MAIN[-1],), reward)
    if "6" in tables:
        table("Table 6: time in seconds, ground-truth sketch given", ABLATION + (MAIN[-1],), timing)
    if "7" in tables:
        table("Table 7: PBR's time in seconds by lambda", LAMBDA, timing)
    labels = {v.label for v in present}
    paper = []
    if "1" in tables:
        paper += ["## The paper's Table 1: mean reward", "", "| method | " + " | ".join(KAREL_TASKS[:6]) + " |",
                  "|---|" + "---:|" * 6]
        paper += [f"| {label} | " + " | ".join(f"{x:.2f}" for x in rs) + " |"
                  for label, rs in PAPER_REWARD.items() if label in labels]
        paper.append("")
    paper += ["## The paper's times (seconds; >2h: not found in 2 hours)", "",
              "| method | " + " | ".join(KAREL_TASKS[:6]) + " |", "|---|" + "---:|" * 6]
    paper += [f"| {label} | " + " | ".join(">2h" if x is None else f"{x:g}" for x in ts) + " |"
              for label, ts in PAPER_TIME.items() if label in labels]
    return lines + paper + [""]


def page_from(paths: list[Path], page_dir: Path) -> str:
    """The page made from recorded results alone (no search runs), for ``page_dir``."""
    sources = [(str(p), recorded(p, "karel", ("runs", "large"))) for p in paths]
    for path, data in sources:
        if not set(BenchSettings.__dataclass_fields__) - {"out", "page"} <= data["settings"].keys():
            raise ValueError(f"{path}: not the results of a pbrlang bench karel run")
    with malformed(paths):
        return render(sources, page_dir)


@contextlib.contextmanager
def malformed(paths: list[Path]):
    """Turn a record the page cannot read into an error that names the files."""
    try:
        yield
    except (KeyError, TypeError, AttributeError, IndexError, ValueError) as e:
        names = ", ".join(str(p) for p in paths)
        raise ValueError(f"{names}: malformed results ({type(e).__name__}: {e})") from None
