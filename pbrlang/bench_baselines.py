"""``pbrlang bench karel --methods drl,drl-abs`` and ``pbrlang bench minigrid --methods drl``:
the paper's deep-RL rows (Table 1, §5.1's DoorKey, §5.2) on the tasks and evaluation seeds
PBR is measured on.

Every cell is ``trials`` runs of ``pbrlang baseline`` (training seeds 0..K-1), each in its
own process and evaluated on seeds 0..E-1 (1000 Karel, 5000 MiniGrid, as PBR).  Results go
to ``<out>/baselines-<suite>.json`` after every run (a stopped bench keeps what it
finished; running it again skips runs already there with the same settings), models to
``<out>/baselines/<suite>/``.  The page (``<out>/baselines.md`` or ``--page``) covers every
``baselines-*.json`` in ``<out>``, with a learning-curve picture per task beside it, and is
made again from recorded results alone by ``pbrlang bench baselines --from ...``.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.bench import KAREL_TASKS, ROOT, _load, link, malformed, recorded, save
from pbrlang.bench_minigrid import FIG20
from pbrlang.fileio import write_atomic

METHODS = {"drl": "ppo", "drl-abs": "ppo-abs"}
"""The bench's method names (the paper's rows) and the ``pbrlang baseline`` METHOD of each."""
LABELS = {"drl": "DRL", "drl-abs": "DRL-abs"}
SUITES = {"karel": (KAREL_TASKS, 1000), "minigrid": (FIG20, 5000)}
"""Each suite's tasks (``tasks/<suite>/<task>.toml``) and PBR's evaluation seeds."""
FAIR_TIMESTEPS = 500_000
"""The least budget per training run that counts as a fair baseline."""
PBR_RESULTS = {"karel": ("results/karel/pbr.json", "results/karel/pbr-cleanhouse.json"),
               "minigrid": ("results/minigrid/minigrid.json",)}
"""Recorded PBR results whose mean reward stands beside the baselines (same seeds)."""

_T1 = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester")
PAPER = {  # Table 1 (mean (std) over 1000 seeds), §5.1 on DoorKey (0.5), §5.2 on MiniGrid ("close to zero")
    ("karel", "drl"): {**dict(zip(_T1, ("0.00 (0.00)", "0.31 (0.07)", "0.00 (0.00)", "0.90 (0.00)",
                                        "0.31 (0.01)", "0.91 (0.04)"))), "doorkey": "0.5"},
    ("karel", "drl-abs"): {**dict(zip(_T1, ("0.99 (0.00)", "0.10 (0.12)", "0.01 (0.00)", "1.00 (0.00)",
                                            "0.39 (0.00)", "0.33 (0.17)"))), "doorkey": "0.5"},
    ("minigrid", "drl"): {"multiroom": "≈0", "lockedroom": "≈0"},
}
PAPER_LARGE = dict(zip(("stairclimber", "fourcorners", "topoff", "maze", "harvester"),
                       ("0.00", "0.00", "0.01", "0.00", "0.00")))  # Table 4's DRL-PPO at 100×100
KEEP = ("task", "method", "seed", "status", "timesteps", "timesteps_trained", "train_time_s", "timesteps_per_s",
        "wall_time_s", "workers", "eval_seeds", "eval_reward", "eval_std", "eval_success_rate", "training_curve")


@dataclass
class BaselineBench:
    suite: str
    tasks: tuple[str, ...]
    methods: tuple[str, ...]
    trials: int
    timesteps: int
    eval_seeds: int
    workers: int
    out: Path
    page: Path | None = None
    """Where the Markdown page goes (None: ``<out>/baselines.md``)."""

    def record(self) -> dict:
        return {"suite": self.suite, "tasks": list(self.tasks), "methods": list(self.methods), "trials": self.trials,
                "timesteps": self.timesteps, "eval_seeds": self.eval_seeds, "workers": self.workers}

    @classmethod
    def from_record(cls, r: dict) -> "BaselineBench":
        return cls(r["suite"], tuple(r["tasks"]), tuple(r["methods"]), r["trials"], r["timesteps"],
                   r["eval_seeds"], r["workers"], Path("."))

    def command(self, timesteps: int | None = None) -> str:
        """The ``pbrlang bench`` command line of these runs (at ``timesteps`` if given)."""
        parts = [f"pbrlang bench {self.suite} --methods {','.join(self.methods)}"]
        if self.tasks != SUITES[self.suite][0]:
            parts.append(f"--tasks {','.join(self.tasks)}")
        parts.append(f"--trials {self.trials} --timesteps {timesteps or self.timesteps}")
        if self.eval_seeds != SUITES[self.suite][1]:
            parts.append(f"--eval-seeds {self.eval_seeds}")
        return " ".join(parts + [f"--workers {self.workers}"])


def run_key(method: str, task: str, trial: int, s: BaselineBench) -> str:
    return f"{method}|{task}|trial={trial}|timesteps={s.timesteps}|eval={s.eval_seeds}"


def task_file(suite: str, task: str) -> Path:
    return ROOT / "tasks" / suite / f"{task}.toml"


class RunFailed(RuntimeError):
    """A ``pbrlang baseline`` run ended without a record (its exit status is kept)."""

    def __init__(self, what: str, returncode: int):
        super().__init__(f"{what} stopped (exit status {returncode}); the runs before it are kept")
        self.returncode = returncode


def _train(method: str, task: str, trial: int, s: BaselineBench) -> dict:
    """One ``pbrlang baseline`` run in its own process (its progress on our stderr)."""
    models = s.out / "baselines" / s.suite
    cmd = [sys.executable, "-m", "pbrlang", "baseline", METHODS[method], str(task_file(s.suite, task)),
           "--timesteps", str(s.timesteps), "--seed", str(trial), "--eval-seeds", str(s.eval_seeds),
           "--workers", str(s.workers), "--out", str(models)]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL)
    if r.returncode != 0:
        raise RunFailed(f"{LABELS[method]} on {task}, trial {trial}", r.returncode)
    return json.loads((models / f"{task}-{METHODS[method]}-seed{trial}.json").read_text())


def bench_baselines(s: BaselineBench, log: Callable[[str], None] = print) -> dict:
    """Run the missing runs, then write the results and the page (with its pictures)."""
    s.out.mkdir(parents=True, exist_ok=True)
    path = s.out / f"baselines-{s.suite}.json"
    data = _load(path, {"runs": {}})
    for method in s.methods:
        for task in s.tasks:
            for trial in range(s.trials):
                key = run_key(method, task, trial, s)
                if key in data["runs"]:
                    continue
                r = _train(method, task, trial, s)
                data["runs"][key] = {k: r.get(k) for k in KEEP}
                log(f"{LABELS[method]:8s} {task:13s} trial {trial}: eval {r['eval_reward']:.3f} after "
                    f"{r['timesteps_trained']:,} timesteps in {r['train_time_s']:.0f} s ({r['timesteps_per_s']:.0f}/s)")
                save(data, path, s.record())
    save(data, path, s.record())
    page = s.page or s.out / "baselines.md"
    sources = [(str(p), _recorded(p)) for p in sorted(s.out.glob("baselines-*.json"))]
    write_page(sources, page)
    return data


def write_page(sources: list["Source"], page: Path) -> str:
    """The page and its learning-curve pictures, beside it."""
    text = render(sources, page.parent)
    _pictures(sources, page.parent)
    write_atomic(page, text)
    return text


def _pictures(sources: list["Source"], page_dir: Path) -> None:
    from pbrlang.rl.curves import draw

    for name, runs in _curves(sources).items():
        draw(runs, page_dir / _picture(name), title=name)


# ----- the page ------------------------------------------------------------------------------

Source = tuple[str, dict]


def _runs(src: Source, method: str, task: str) -> list[dict]:
    s = BaselineBench.from_record(src[1]["settings"])
    return [r for t in range(s.trials) if (r := src[1]["runs"].get(run_key(method, task, t, s))) is not None]


def _cell(sources: list[Source], suite: str, method: str, task: str) -> list[dict]:
    """The runs of one cell: from the last source of ``suite`` that has them."""
    for src in reversed(sources):
        if src[1]["settings"]["suite"] == suite and (runs := _runs(src, method, task)):
            return runs
    return []


def _rows(sources: list[Source]) -> list[tuple[str, str]]:
    """(suite, task) of every task some source ran, suites and tasks in their order."""
    return [(suite, task) for suite, (tasks, _) in SUITES.items() for task in tasks
            if any(_cell(sources, suite, m, task) for m in METHODS)]


def _reward(runs: list[dict]) -> str:
    xs = [r["eval_reward"] for r in runs]
    if not xs:
        return "-"
    if len(xs) == 1:
        return f"{xs[0]:.2f} (1 run)"
    return f"{statistics.fmean(xs):.2f} ({statistics.pstdev(xs):.2f}; {len(xs)} runs)"


def _budget(runs: list[dict]) -> str:
    if not runs:
        return "-"
    steps = statistics.fmean(r["timesteps_trained"] for r in runs)
    secs = statistics.fmean(r["train_time_s"] for r in runs)
    return f"{steps:,.0f} · {secs:,.0f} s · {steps / secs:,.0f}/s"


def _pbr(suite: str, task: str) -> str:
    """PBR's mean reward over trials from the recorded results (the same evaluation seeds)."""
    rewards = []
    for rel in PBR_RESULTS[suite]:
        p = ROOT / rel
        if not p.exists():
            continue
        data = json.loads(p.read_text())
        if suite == "karel":
            rewards += [r["eval_reward"] for k, r in data["runs"].items()
                        if k.startswith("pbr|sketch=False|lambda=None|") and k.split("|")[3] == task]
        else:
            rewards += [r["eval_reward"] for k, r in data["curriculum"].items() if k.split("|")[1] == task]
    return f"{statistics.fmean(rewards):.2f}" if rewards else "-"


def _picture(name: str) -> str:
    return f"baselines-{name.replace('/', '-')}.png"


def _curves(sources: list[Source]) -> dict[str, list[tuple[str, list]]]:
    """Per task (``suite/task``), each run's ``(label, training curve)``."""
    return {f"{suite}/{task}": [(f"{LABELS[m]} seed {r['seed']}", r["training_curve"])
                                for m in METHODS for r in _cell(sources, suite, m, task)]
            for suite, task in _rows(sources)}


def _estimate(sources: list[Source]) -> tuple[float, str]:
    """Hours for the fair budget (every task; DRL and DRL-abs on Karel, DRL on MiniGrid; 3
    training seeds) at the training rate and evaluation time measured per method and suite
    (a suite not measured is estimated from the other, and says so)."""
    measured: dict[tuple[str, str], list[dict]] = {}
    for src in sources:
        for r in src[1]["runs"].values():
            measured.setdefault((src[1]["settings"]["suite"], r["method"]), []).append(r)
    seconds, basis = 0.0, []
    for suite, method in (("karel", "ppo"), ("karel", "ppo-abs"), ("minigrid", "ppo")):
        runs, note = measured.get((suite, method)), ""
        if not runs:
            runs = [r for (su, m), rs in measured.items() if m == method for r in rs]
            note = " (the other suite's rate: not measured)"
        if not runs:
            continue
        rate = statistics.fmean(r["timesteps_per_s"] for r in runs)
        evaluation = statistics.fmean(r["wall_time_s"] - r["train_time_s"] for r in runs)
        seconds += len(SUITES[suite][0]) * 3 * (FAIR_TIMESTEPS / rate + evaluation)
        basis.append(f"{suite} {method} {rate:,.0f} timesteps/s and {evaluation:,.0f} s to evaluate{note}")
    return seconds / 3600, "; ".join(basis)


def render(sources: list[Source], page_dir: Path) -> str:
    """The result table against the paper, the budget, then how it was run."""
    rows = _rows(sources)
    methods = [m for m in METHODS if any(_cell(sources, suite, m, task) for suite, task in rows)]
    head = ["task"] + [c for m in methods for c in (f"{LABELS[m]} reward", f"paper {LABELS[m]}",
                                                     f"{LABELS[m]} timesteps · train time · rate")] + ["PBR"]
    lines = ["# Deep-RL baselines against the paper (Table 1, §5.1 DoorKey, §5.2)", "",
             "| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for suite, task in rows:
        cells = [f"{suite}/{task}"]
        for m in methods:
            runs = _cell(sources, suite, m, task)
            cells += [_reward(runs), PAPER.get((suite, m), {}).get(task, "-"), _budget(runs)]
        lines.append("| " + " | ".join(cells + [_pbr(suite, task)]) + " |")
    budgets = sorted({src[1]["settings"]["timesteps"] for src in sources}, reverse=True)
    hours, basis = _estimate(sources)
    reduced = budgets and budgets[-1] < FAIR_TIMESTEPS
    lines += [
        "",
        "Reward: the deterministic policy's mean reward over the evaluation seeds (PBR's: Karel 0..999, MiniGrid "
        "0..4999), mean (std) over the runs (training seeds 0..K-1). Timesteps · train time · rate: per training "
        "run, mean over the seeds, on this 2-core machine while other jobs ran on it (the rate varies with them). "
        "Paper: Table 1; DoorKey's 0.5 and MiniGrid's \"close to zero\" (MultiRoom, LockedRoom) are the paper's "
        "words (§5.1, §5.2), Fig. 21 has no DRL numbers. PBR: its mean reward on the same "
        "seeds, from the recorded PBR results (Karel DoorKey: PBR without a curriculum; with one it reaches 1.0, "
        "[Karel DoorKey by a curriculum](" + link(str(ROOT / "docs" / "benchmarks" / "karel-doorkey.md"), page_dir)
        + ")). The methods: [baselines](" + link(str(ROOT / "docs" / "baselines.md"), page_dir) + ").",
        "",
    ]
    if reduced:
        lines += [f"**Reduced budget — not the issue's fair budget.** Each run trained "
                  f"{' or '.join(f'{b:,}' for b in budgets)} timesteps, not the {FAIR_TIMESTEPS:,} a fair baseline "
                  "needs; read these rewards as where the curves stand after that budget, not as the baselines' "
                  "results.", ""]
    lines += [f"The fair budget, {FAIR_TIMESTEPS:,} timesteps per run on every task, would take about "
              f"{hours:,.0f} hours on this machine at the measured rates ({basis}), one run at a time:", "",
              f"    pbrlang bench karel --methods drl,drl-abs --trials 3 --timesteps {FAIR_TIMESTEPS}",
              f"    pbrlang bench minigrid --methods drl --trials 3 --timesteps {FAIR_TIMESTEPS}", "",
              "Table 4's DRL-PPO row (100×100: " + ", ".join(f"{t} {v}" for t, v in PAPER_LARGE.items())
              + ") is not made: Appendix E's CNN on a 100×100×16 grid has a 512 × 32·96·96 linear layer "
              "(151 M weights).", "",
              "## How it was run", ""]
    for path, data in sources:
        s = BaselineBench.from_record(data["settings"])
        lines.append(f"- `{s.command()}` → [`{path}`]({link(path, page_dir)}): {data.get('machine', '?')}, "
                     f"{data.get('date', '?')}; {len(data['runs'])} runs.")
    lines += ["", "Make this page and its pictures again from them with `pbrlang bench baselines "
              + " ".join(f"--from {p}" for p, _ in sources) + " --page PAGE`.", "",
              "## Learning curves", "",
              "Mean return of the last 100 training episodes against timesteps, one line per run.", ""]
    lines += [f"![{name}]({_picture(name)})" for name in _curves(sources)]
    return "\n".join(lines + [""])


def _recorded(path: Path) -> dict:
    data = recorded(path, "baselines", ("runs",))
    if not {"suite", "tasks", "methods", "trials", "timesteps", "eval_seeds", "workers"} <= data["settings"].keys():
        raise ValueError(f"{path}: not the results of a pbrlang bench baselines run")
    return data


def page_from(paths: list[Path], page_dir: Path) -> str:
    """The page made from recorded results alone (no training), for ``page_dir``."""
    sources = [(str(p), _recorded(p)) for p in paths]
    with malformed(paths):
        return render(sources, page_dir)


def pictures_from(paths: list[Path], page_dir: Path) -> None:
    """``--from``: the page's learning-curve pictures from recorded results alone."""
    sources = [(str(p), _recorded(p)) for p in paths]
    with malformed(paths):
        _pictures(sources, page_dir)
