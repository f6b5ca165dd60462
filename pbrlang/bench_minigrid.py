"""``pbrlang bench minigrid``: curriculum synthesis on MiniGrid (§5.2, Fig. 21, Table 8).

Three parts, all written to ``<out>/minigrid.json`` after every run (a stopped
bench keeps what it finished; running it again skips what is there) and
rendered to ``<out>/minigrid.md`` (or ``--page``); the JSON keeps the settings
and the curriculum's steps, so ``page_from`` makes the page again from it alone:

- **curriculum**: the curriculum file, ``trials`` times (run seed = trial), each
  trial with its own library ``<out>/minigrid/trial<k>/lib`` and its programs
  beside it; every task evaluated on ``eval_seeds`` seeds (Fig. 21: 5000).
- **scratch**: the same tasks by full PBR without the library, with the same
  budget (the paper's "without curriculum synthesis").
- **larger**: every curriculum program evaluated on larger rooms than it was
  synthesized on (``LARGER``).
"""

from __future__ import annotations

import dataclasses
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.bench import ROOT, _isolated, _load, link, malformed, recorded, save
from pbrlang.domains.base import make, registered
from pbrlang.fileio import write_atomic
from pbrlang.lang.errors import PbrError
from pbrlang.lang.parser import parse
from pbrlang.parallel import evaluator
from pbrlang.runtime.outcome import Budget
from pbrlang.synth import driver
from pbrlang.synth.curriculum import load_curriculum, procedure_name, run_curriculum
from pbrlang.synth.library import load_library
from pbrlang.synth.task import load_task, with_overrides

CURRICULUM = ROOT / "tasks" / "minigrid" / "curriculum.toml"
FIG20 = ("crossing", "lavacrossing", "multiroom", "lockedroom", "doorkey", "unlockpickup")
PAPER_TIME = {"findobject": 701.70, "multiroom": 706.69, "lockedroom": 1606.5}  # Table 8 (seconds)
LARGER = {  # env args for "larger rooms than synthesized on", by env id
    "minigrid-findobject": {"size": 10},
    "minigrid-crossing": {"size": 11},
    "minigrid-lavacrossing": {"size": 11},
    "minigrid-multiroom-open": {"max_room_size": 6},
    "minigrid-multiroom": {"max_room_size": 6},
    "minigrid-lockedroom": {"size": 25},
    "minigrid-doorkey": {"size": 12},
    "minigrid-unlockpickup": {"room_size": 8},
}
LARGER_SEEDS = 1000
SCRATCH_OVERRIDES = {  # task-file keys a run without the curriculum needs, by task name
    "lockedroom": {"max_loops": 2},  # its curriculum step is a straight line of two calls
}
PARTS = ("curriculum", "scratch", "larger")
KEEP = ("task", "env", "status", "search_time_s", "wall_time_s", "candidates", "train_reward", "eval_seeds",
        "eval_reward", "eval_std", "eval_raw_reward", "sketch_found", "mcts_iterations", "program", "seed")


@dataclass
class MiniGridBench:
    trials: int
    eval_seeds: int
    budget: float | None
    """Seconds per task; None keeps each task file's ``time_budget_s``."""
    workers: int
    out: Path
    scratch_tasks: tuple[str, ...] = FIG20
    curriculum: Path = CURRICULUM
    run_trials: tuple[int, ...] | None = None
    """The trials to run (None: all of ``0..trials-1``); the tables cover every trial in the JSON."""
    parts: tuple[str, ...] = PARTS
    """The parts to run; the others are only rendered from what the JSON holds."""
    page: Path | None = None
    """Where the Markdown page goes (None: ``<out>/minigrid.md``)."""

    def runs(self, part: str) -> list[int]:
        """The trials of ``part`` this bench runs."""
        if part not in self.parts:
            return []
        return [t for t in range(self.trials) if self.run_trials is None or t in self.run_trials]


def _record(s: MiniGridBench, files: dict[str, Path]) -> dict:
    """What the JSON keeps so that a page can be made from it alone."""
    try:
        curriculum = s.curriculum.resolve().relative_to(ROOT).as_posix()
    except ValueError:
        curriculum = str(s.curriculum)
    return {"curriculum": curriculum, "steps": [[n, procedure_name(load_task(f))] for n, f in files.items()],
            "scratch_tasks": list(s.scratch_tasks), "scratch_overrides": SCRATCH_OVERRIDES, "trials": s.trials,
            "eval_seeds": s.eval_seeds, "budget": s.budget, "workers": s.workers}


def _key(part: str, task: str, trial: int, s: MiniGridBench) -> str:
    return f"{part}|{task}|trial={trial}|budget={s.budget}|eval={s.eval_seeds}"


def _overrides(s: MiniGridBench) -> dict:
    return {"eval_seeds": s.eval_seeds, "time_budget_s": s.budget}


def _trial_dir(s: MiniGridBench, trial: int) -> Path:
    return s.out / "minigrid" / f"trial{trial}"


def _scratch(file: Path, s: MiniGridBench, trial: int) -> dict:
    task = load_task(file)
    task = with_overrides(task, **{**SCRATCH_OVERRIDES.get(task.name, {}), **_overrides(s)})
    domain = make(task.env, **task.env_args)
    syn = driver.synthesize(task, domain, task.sketch, trial, workers=s.workers)
    driver.write_outputs(syn, s.out / "minigrid" / "scratch", annotate=False)
    return syn.record


def bench_minigrid(s: MiniGridBench, log: Callable[[str], None] = print) -> dict:
    """Run the missing parts, then write ``minigrid.json`` and ``minigrid.md``."""
    s.out.mkdir(parents=True, exist_ok=True)
    path = s.out / "minigrid.json"
    data = _load(path, {"curriculum": {}, "scratch": {}, "larger": {}})
    cur = load_curriculum(s.curriculum)
    files = {load_task(f).name: f for f in cur.tasks}
    for trial in s.runs("curriculum"):
        if all(_key("curriculum", n, trial, s) in data["curriculum"] for n in files):
            continue

        def keep(result, trial=trial):
            if result.record is not None:  # a skipped step keeps the record of the run that made it
                data["curriculum"][_key("curriculum", result.task, trial, s)] = {k: result.record.get(k) for k in KEEP}
                save(data, path, _record(s, files))

        log(f"curriculum trial {trial}")
        run_curriculum(dataclasses.replace(cur, library=_trial_dir(s, trial) / "lib"), seed=trial,
                       workers=s.workers, log=log, out_dir=_trial_dir(s, trial), overrides=_overrides(s),
                       on_result=keep, skip=lambda task, trial=trial: _key("curriculum", task.name, trial, s)
                       in data["curriculum"])
    for name in s.scratch_tasks:
        if name not in files:
            continue
        for trial in s.runs("scratch"):
            key = _key("scratch", name, trial, s)
            if key not in data["scratch"]:
                r = _isolated(_scratch, files[name], s, trial)
                data["scratch"][key] = {k: r.get(k) for k in KEEP}
                log(f"without curriculum {name} trial {trial}: {r['status']}, eval {r['eval_reward']:.3f} "
                    f"in {r['search_time_s']:.1f} s")
                save(data, path, _record(s, files))
    _larger(data, files, s, log)
    save(data, path, _record(s, files))
    page = s.page or s.out / "minigrid.md"
    write_atomic(page, render(str(path), data, page.parent))
    return data


def _larger(data: dict, files: dict, s: MiniGridBench, log) -> None:
    for name, file in files.items():
        task = load_task(file)
        env = task.env
        if env not in LARGER:
            continue
        for trial in s.runs("larger"):
            key = _key("curriculum", name, trial, s)
            run = data["curriculum"].get(key)
            if run is None or run["status"] != "solved" or key in data["larger"]:
                continue
            domain = make(env, **{**task.env_args, **LARGER[env]})
            program = parse(run["program"])
            if program.imports:
                program = load_library(_trial_dir(s, trial) / "lib", domain.signature).link(program)
            n = min(LARGER_SEEDS, s.eval_seeds)
            ev = evaluator(s.workers).evaluate(program, domain, range(n), Budget())
            data["larger"][key] = {"task": name, "env_args": LARGER[env], "seeds": n, "reward": ev.mean_reward,
                                   "raw_reward": ev.extras.get("raw_reward")}
            log(f"larger rooms {name} {LARGER[env]} trial {trial}: {ev.mean_reward:.3f} over {n} seeds")


# ----- the page ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Recorded:
    """The settings a results file was made with, as the page needs them."""

    trials: int
    eval_seeds: int
    budget: float | None

    @classmethod
    def of(cls, data: dict) -> "_Recorded":
        r = data["settings"]
        return cls(r["trials"], r["eval_seeds"], r["budget"])


def _runs(data: dict, part: str, name: str, s) -> list[dict]:
    return [r for t in range(s.trials) if (r := data[part].get(_key(part, name, t, s))) is not None]


def _stat(xs: list[float], digits: int = 3) -> str:
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    if len(xs) == 1:
        return f"{xs[0]:.{digits}f}"
    return f"{statistics.fmean(xs):.{digits}f} ({statistics.pstdev(xs):.{digits}f})"


def _time(runs: list[dict]) -> str:
    if not runs:
        return "-"
    solved = [r["search_time_s"] for r in runs if r["status"] == "solved"]
    if not solved:
        return f"unsolved ({max(r['search_time_s'] for r in runs):.1f} s)"
    cell = _stat(solved, 1)
    if len(solved) > 1:
        cell += f"; median {statistics.median(solved):.1f}"
    return cell + ("" if len(solved) == len(runs) else f"; {len(solved)}/{len(runs)} solved")


def _with_calls(data: dict, task_of: dict[str, str], name: str, s) -> list[float] | None:
    """Per trial, the search seconds of ``name`` and of every step whose procedure its
    program calls, directly or not (``task_of``: procedure name to step); None when it
    calls none.  A trial where one of them is missing or unsolved is left out."""
    totals, calls = [], False
    for t in range(s.trials):
        total, todo, seen = 0.0, [name], set()
        while todo:
            n = todo.pop()
            if n in seen:
                continue
            seen.add(n)
            run = data["curriculum"].get(_key("curriculum", n, t, s))
            if run is None or run["status"] != "solved":
                break
            total += run["search_time_s"]
            todo += [task_of[i.path] for i in parse(run["program"]).imports if i.path in task_of]
        else:
            totals.append(total)
            calls |= len(seen) > 1
    return totals if calls else None


def _chain_cell(chain: list[float] | None) -> str:
    if not chain:
        return "-"
    return _stat(chain, 1) + (f"; median {statistics.median(chain):.1f}" if len(chain) > 1 else "")


def _solved_cell(runs: list[dict]) -> str:
    if not runs:
        return "-"
    solved = sum(r["status"] == "solved" for r in runs)
    return f"{statistics.fmean(r['eval_reward'] for r in runs):.3f} ({solved}/{len(runs)} solved)"


def render(path: str, data: dict, page_dir: Path) -> str:
    """The page: the paper's tasks against Fig. 21 and Table 8, what was run, then every step."""
    rec, s = data["settings"], _Recorded.of(data)
    steps = [n for n, _ in rec["steps"]]
    task_of = {proc: n for n, proc in rec["steps"]}
    default = rec["curriculum"] == CURRICULUM.relative_to(ROOT).as_posix()
    paper_tasks = [n for n in steps if n in FIG20 or n in PAPER_TIME or n == steps[-1]]
    budget = "each task file's time_budget_s" if s.budget is None else f"{s.budget:g} s per task"
    title = ("MiniGrid: curriculum synthesis against Fig. 21 and Table 8" if default
             else f"Curriculum synthesis: `{rec['curriculum']}`")
    lines = [f"# {title}", "",
             "| task | reward with curriculum | time with curriculum (s) | paper time (s) | reward without "
             "curriculum | on larger rooms |", "|---|---:|---:|---:|---:|---:|"]
    for name in paper_tasks:
        runs = _runs(data, "curriculum", name, s)
        chain = _with_calls(data, task_of, name, s)
        larger = [v["reward"] for t in range(s.trials) if (v := data["larger"].get(_key("curriculum", name, t, s)))]
        paper = f"{PAPER_TIME[name]:g}" if name in PAPER_TIME else "-"
        lines.append(f"| {name} | {_solved_cell(runs)} | {_chain_cell(chain) if chain else _time(runs)} | {paper} | "
                     f"{_solved_cell(_runs(data, 'scratch', name, s))} | "
                     + (f"{min(larger):.3f}–{max(larger):.3f}" if larger else "-") + " |")
    changed = [f"{n}: " + ", ".join(f"{k} = {v}" for k, v in o.items())
               for n, o in rec.get("scratch_overrides", {}).items() if n in rec["scratch_tasks"]]
    handwritten = _handwritten_steps(rec["curriculum"])
    programs = Path(path).parent / "minigrid" / "trial0"
    lines += [
        "",
        f"Reward: success (1.0 on reaching the goal, as the paper counts) over seeds 0..{s.eval_seeds - 1}, mean "
        f"over {_trials(s.trials)} (run seeds 0..{s.trials - 1}). Time with curriculum: search seconds of the "
        "solved trials, mean (std) and median, of the task and of every step whose procedure its program calls, "
        "directly or not. Paper time: Table 8. Without curriculum: full PBR, no library, the same budget"
        + (f" ({'; '.join(changed)})" if changed else "") + ". Larger rooms: the lowest and highest reward of "
        "the trials' programs on the rooms of the last table."
        + (f" **A hand-written decomposition:** {len(handwritten)} of the curriculum's {len(steps)} steps "
           f"({', '.join(handwritten)}) are sub-tasks whose rewards or start states were written by hand for "
           "this curriculum, not the paper's environments; the result says what that decomposition reaches, "
           "not what the curriculum reaches from the tasks' own rewards." if handwritten else "")
        + (f" The steps and why they are cut so: [MiniGrid domains]"
           f"({link(str(ROOT / 'docs' / 'domains' / 'minigrid.md'), page_dir)})." if default else ""),
        "",
        "## How it was run",
        "",
        f"    pbrlang bench minigrid{'' if default else ' --curriculum ' + rec['curriculum']}"
        f"{'' if tuple(rec['scratch_tasks']) == FIG20 else ' --tasks ' + ','.join(rec['scratch_tasks'])} "
        f"--trials {s.trials} --eval-seeds {s.eval_seeds}"
        f"{'' if s.budget is None else f' --budget {s.budget:g}'} --workers {rec['workers']} --out DIR",
        "",
        f"Budget: {budget}. Machine: {data.get('machine', '?')}. Date: {data.get('date', '?')}. Results, every "
        f"program included: [`{path}`]({link(path, page_dir)})"
        + (f"; trial 0's programs and library: [`{programs.as_posix()}/`]({link(str(programs), page_dir)})"
           if programs.is_dir() else "")
        + f". This page again from them: `pbrlang bench minigrid --from {path} --page PAGE`."
        + (f" Note: {rec['note']}" if rec.get("note") else ""),
        "",
        "## Every step of the curriculum",
        "",
        "| task | reward | raw reward | time (s) | with the steps it calls (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    for name in steps:
        runs = _runs(data, "curriculum", name, s)
        lines.append(f"| {name} | {_stat([r['eval_reward'] for r in runs])} | "
                     f"{_stat([r.get('eval_raw_reward') for r in runs])} | {_time(runs)} | "
                     f"{_chain_cell(_with_calls(data, task_of, name, s))} |")
    lines += ["", "Raw reward: the domain's own reward (MiniGrid's is time-discounted); -: it has none.", ""]
    scratch = [(n, runs) for n in rec["scratch_tasks"] if (runs := _runs(data, "scratch", n, s))]
    if scratch:
        lines += ["## Without curriculum", "", "| task | reward | raw reward | time (s) |", "|---|---:|---:|---:|"]
        lines += [f"| {name} | {_stat([r['eval_reward'] for r in runs])} | "
                  f"{_stat([r.get('eval_raw_reward') for r in runs])} | {_time(runs)} |" for name, runs in scratch]
        lines.append("")
    larger = [(n, vals) for n in steps
              if (vals := [v for t in range(s.trials) if (v := data["larger"].get(_key("curriculum", n, t, s)))])]
    if larger:
        lines += ["## Curriculum programs on larger rooms", "", "| task | env args | reward per trial |", "|---|---|---|"]
        lines += [f"| {name} | " + ", ".join(f"{k}={v}" for k, v in vals[0]["env_args"].items()) + " | "
                  + ", ".join(f"{v['reward']:.3f}" for v in vals) + f" ({vals[0]['seeds']} seeds) |"
                  for name, vals in larger]
        lines.append("")
    return "\n".join(lines)


def _trials(n: int) -> str:
    return f"{n} trial" + ("s" if n > 1 else "")


def _handwritten_steps(curriculum: str) -> list[str]:
    """The curriculum's steps whose domain is a hand-written sub-task (registry group
    ``curriculum``), read from its task files; none if they are gone."""
    try:
        tasks = [load_task(f) for f in load_curriculum(ROOT / curriculum).tasks]
    except (OSError, PbrError):
        return []
    groups = {s.id: s.group for s in registered()}
    return [t.name for t in tasks if groups.get(t.env) == "curriculum"]


def page_from(paths: list[Path], page_dir: Path) -> str:
    """The page made from one recorded results file (no search runs), for ``page_dir``."""
    if len(paths) != 1:
        raise ValueError("a minigrid page is made from one results file (one --from)")
    data = recorded(paths[0], "minigrid", ("curriculum", "scratch", "larger"))
    if not {"curriculum", "steps", "scratch_tasks", "trials", "eval_seeds", "budget", "workers"} <= data["settings"].keys():
        raise ValueError(f"{paths[0]}: not the results of a pbrlang bench minigrid run")
    with malformed(paths):
        return render(str(paths[0]), data, page_dir)
