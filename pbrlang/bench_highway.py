"""``pbrlang bench highway``: Table 3's Highway column (paper §5.3) and the domain's speed.

Each trial synthesizes a program from ``tasks/highway/highway.toml`` with run seed
``trial`` (its own training seeds, from 1,000,000 up) and evaluates it on seeds
0..E-1 (E = 1000), disjoint from every training seed.  The task's reward is the
domain's scaled by ``step_reward`` (so that the synthesizer's threshold, at most 1, is a
share of the horizon); the page reports the accumulated reward, reward / step_reward,
which is what the same runs earn at 1 a step.  ``<out>/highway.json`` is written after
every trial (a stopped bench resumes); ``--from`` makes the page again from it and,
given too, the speed results of ``benchmarks/highway_speed.py`` and the hand-written
programs' rewards of ``benchmarks/highway_ceiling.py``.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from pbrlang.bench import ROOT, _isolated, _load, link, malformed, recorded, save
from pbrlang.fileio import write_atomic

TASK = ROOT / "tasks" / "highway" / "highway.toml"
PAPER = {"PBR": 19, "DRL": -0.02, "DRL-abs": 6.98}  # Table 3, Highway (accumulated reward)
TARGET = 19.0
KEEP = ("status", "search_time_s", "wall_time_s", "candidates", "train_reward", "eval_seeds", "eval_reward",
        "eval_success_rate", "eval_crashed", "env", "env_args", "program")


@dataclass(frozen=True)
class HighwayBench:
    trials: int = 5
    eval_seeds: int = 1000
    budget: float | None = None
    """Seconds per synthesis; None: the task file's."""
    workers: int = 2
    out: Path = Path("out/bench")
    page: Path | None = None


def _key(trial: int, s: HighwayBench) -> str:
    return f"pbr|trial={trial}|budget={s.budget if s.budget is not None else 'task'}|eval={s.eval_seeds}"


def _trial(trial: int, s: HighwayBench) -> dict:
    from pbrlang.domains.base import make
    from pbrlang.synth import driver
    from pbrlang.synth.task import load_task, with_overrides

    task = load_task(TASK)
    over = {"eval_seeds": s.eval_seeds, **({"time_budget_s": s.budget} if s.budget is not None else {})}
    task = with_overrides(task, **over)
    domain = make(task.env, **task.env_args)
    syn = driver.synthesize(task, domain, task.sketch, trial, workers=s.workers)
    driver.write_outputs(syn, s.out / "highway" / f"trial{trial}", annotate=True)
    return {"trial": trial, **{k: syn.record.get(k) for k in KEEP}}


def bench_highway(s: HighwayBench, log: Callable[[str], None] = print) -> dict:
    """Run the missing trials, then write ``highway.json`` and the page."""
    s.out.mkdir(parents=True, exist_ok=True)
    path = s.out / "highway.json"
    data = _load(path, {"runs": {}})
    settings = {"trials": s.trials, "eval_seeds": s.eval_seeds, "budget": s.budget, "workers": s.workers}
    for trial in range(s.trials):
        key = _key(trial, s)
        if key in data["runs"]:
            continue
        log(f"highway trial {trial}")
        r = data["runs"][key] = _isolated(_trial, trial, s)
        log(f"highway trial {trial}: {r['status']}, accumulated reward {accumulated(r):.2f} over "
            f"{r['eval_seeds']} seeds, crash rate {crash_rate(r):.1%}, {r['search_time_s']:.0f} s")
        save(data, path, settings)
    save(data, path, settings)
    speed = s.out / "speed.json"
    page = s.page or s.out / "highway.md"
    sources = [path] + [f for f in (speed, s.out / "ceiling.json") if f.exists()]
    write_atomic(page, page_from(sources, page.parent))
    return data


def accumulated(r: dict) -> float:
    """The mean accumulated reward at 1 a step."""
    return r["eval_reward"] / (r.get("env_args") or {}).get("step_reward", 1.0)


def crash_rate(r: dict) -> float:
    return r["eval_crashed"] if r.get("eval_crashed") is not None else 1.0 - r["eval_success_rate"]


def _ceiling(source: tuple[str, dict], page_dir: Path) -> list[str]:
    """What hand-written programs earn: how far the DSL can drive at all."""
    cpath, cdata = source
    rows = cdata["rows"]
    lines = ["## What hand-written programs reach", "",
             "| program | traffic | accumulated reward, paper's text (of 50) | highway-env's reward (of 25) | "
             "crash rate |", "|---|---|---:|---:|---:|"]
    for r in rows:
        name = Path(r["program"]).name
        lines.append(f"| [`{name}`]({link(r['program'], page_dir)}) | {r['setting']} | "
                     f"{r['rightmost']['mean']:.2f} | {r['highway-env']['mean']:.2f} | {r['crash_rate']:.1%} |")
    best = max(r["rightmost"]["mean"] for r in rows)
    best_env = max(r["highway-env"]["mean"] for r in rows)
    lines += ["", f"Programs written by hand in the domain's DSL, on `highway-fast` (5 frames a step), evaluation "
              f"seeds 0..{rows[0]['seeds'] - 1}. The best earns {best:.2f} of the paper's text's reward "
              f"({TARGET - best:.2f} short of {TARGET:g}) and {best_env:.2f} of highway-env's own. "
              "The paper's text (1 a step in the right-most lane at the top speed) cannot give Table 3's "
              "DRL-abs 6.98 for a policy that always slows down (it earns 0 there) nor DRL's -0.02 (it is never "
              "negative); highway-env's own reward, unnormalized, comes near both (keeping right and slowing down "
              "earns at most 0.1 a step, about 5 an episode; a crash costs -1), so Table 3 was most likely "
              "measured with it (`--env-arg reward=highway-env`). Every crash of `pass-left.pbr` on 40 seeds of "
              "the 3-lane traffic was a rear-end collision at the lowest set-point, 20 m/s, behind a slower car "
              "with both side lanes taken: `slower()` cannot go below 20 m/s.", "",
              f"    .venv/bin/python {cdata['command']}", "",
              f"Results: [`{cpath}`]({link(cpath, page_dir)}) ({cdata.get('machine', '?')}, {cdata.get('date', '?')}).",
              ""]
    return lines


def render(path: str, data: dict, speed: tuple[str, dict] | None, page_dir: Path,
           ceiling: tuple[str, dict] | None = None) -> str:
    runs = sorted(data["runs"].values(), key=lambda r: r["trial"])
    st = data["settings"]
    lines = ["# Highway driving: Table 3's Highway column", ""]
    if runs:
        rewards = [accumulated(r) for r in runs]
        n = runs[0]["eval_seeds"]
        lines += ["| trial | mean accumulated reward | crash rate | synthesis time | candidates | status |",
                  "|---:|---:|---:|---:|---:|---|"]
        for r in runs:
            lines.append(f"| {r['trial']} | {accumulated(r):.2f} | {crash_rate(r):.1%} | {r['search_time_s']:.0f} s | "
                         f"{r['candidates']:,} | {r['status']} |")
        lines += ["", f"PBR's synthesized programs on `{runs[0]['env']}`, {len(runs)} synthesis trial"
                  f"{'s' if len(runs) != 1 else ''}, each evaluated on {n:,} seeds: the mean accumulated reward "
                  "over the 50-step horizon (50 is the most an episode can earn)."]
        mean = statistics.fmean(rewards)
        met = sum(x >= TARGET for x in rewards)
        lines += ["", "| method | Highway (accumulated reward) | paper (Table 3) |", "|---|---:|---:|",
                  f"| PBR | {mean:.2f} (mean of {len(runs)} trial{'s' if len(runs) != 1 else ''}) | {PAPER['PBR']} |",
                  f"| DRL | not run here (`pbrlang baseline ppo`) | {PAPER['DRL']} |",
                  f"| DRL-abs | not run here (`pbrlang baseline ppo-abs`) | {PAPER['DRL-abs']} |", "",
                  f"Target: at least {TARGET:g} in each of 5 trials. Result: {met} of {len(runs)} trials reach it "
                  f"(best {max(rewards):.2f}, worst {min(rewards):.2f})"
                  + ("." if met == len(runs) == 5 else f"; the target is not met ({TARGET - min(rewards):.2f} "
                     "short in the worst trial)." if met < len(runs) else "; fewer than 5 trials were run.")
                  + (f" Neither hand-written program below reaches it: the better earns "
                     f"{max(r['rightmost']['mean'] for r in ceiling[1]['rows']):.2f} "
                     "([below](#what-hand-written-programs-reach))." if ceiling else ""), "",
                  "The setting: `highway-fast` with its defaults (highway-fast-v0's 3 lanes and 20 other "
                  "vehicles, ttc threshold 3 s), horizon 50 policy steps, reward 1 per step in the right-most "
                  "lane at the top speed set-point ([domain page](../domains/highway.md)). The crash rate is the "
                  "share of evaluation episodes that end in a collision. `highway` (highway-v0's 50 vehicles, 15 "
                  "frames a step) is not benchmarked: on this machine it runs at a tenth of the speed.", "",
                  "The program of each trial:", ""]
        for r in runs:
            lines += [f"Trial {r['trial']}:", "", "```pbr", r["program"].rstrip(), "```", ""]
    if ceiling is not None:
        lines += _ceiling(ceiling, page_dir)
    if speed is not None:
        spath, sdata = speed
        lines += ["## Speed: skill calls against raw `env.step`", "",
                  "| id | stock env | policy steps timed | raw `env.step`/s | skill calls/s | speed-up | "
                  "raw step time in: observation / neighbour search / collision checks / reward and info |",
                  "|---|---|---:|---:|---:|---:|---|"]
        for r in sdata["rows"]:
            sh = r["raw_profile_shares"]
            lines.append(f"| `{r['id']}` | `{r['stock']}` | {r['steps']} | {r['raw_steps_per_s']:.2f} | "
                         f"{r['skill_calls_per_s']:.2f} | {r['speedup']:.2f}x | "
                         f"{sh.get('Kinematics observation', 0):.0%} / {sh.get('neighbour search', 0):.0%} / "
                         f"{sh.get('collision checks', 0):.0%} / {sh.get('reward terms and info', 0):.0%} |")
        lines += ["", "Both columns run the same seeds and random meta-actions in one process, interleaved per "
                  "seed (highway-env "
                  f"{sdata.get('highway_env', '?')}, CPython {sdata.get('python', '?')}). A skill skips the "
                  "observation, reward terms and info of `env.step` and uses an exact neighbour search and "
                  "collision pre-filter "
                  "([domain page](../domains/highway.md#speed)); `tests/domains/test_highway_speed.py` checks "
                  "that every trajectory is unchanged. Shares are of cProfile's total for raw `env.step`.", "",
                  f"    .venv/bin/python {sdata['command']}", "",
                  f"Results: [`{spath}`]({link(spath, page_dir)}).", ""]
    lines += ["## How it was run", ""]
    if runs:
        budget = f" --budget {st['budget']:g}" if st.get("budget") is not None else ""
        lines += [f"    pbrlang bench highway --trials {st['trials']} --eval-seeds {st['eval_seeds']}{budget} "
                  f"--workers {st['workers']} --out DIR", "",
                  "Each trial is `pbrlang synth tasks/highway/highway.toml --seed TRIAL --eval-seeds "
                  f"{st['eval_seeds']}`: full PBR (PBR_Sket and PBR_Prog) on `highway-fast`, training seeds from "
                  "1,000,000 up, evaluation seeds 0..E-1. The DRL and DRL-abs rows are `pbrlang baseline` "
                  "runs on the same env id and evaluation seeds; their numbers here are the paper's only.", "",
                  f"Machine: {data.get('machine', '?')}. Date: {data.get('date', '?')}. Results: "
                  f"[`{path}`]({link(path, page_dir)}).", ""]
    sources = " ".join(f"--from {p}" for p in [path] + [x[0] for x in (speed, ceiling) if x])
    lines += [f"This page again from the results: `pbrlang bench highway {sources} --page PAGE`.", ""]
    return "\n".join(lines)


def page_from(paths: list[Path], page_dir: Path) -> str:
    """The page from a bench results file and, optionally, speed and hand-program results."""
    bench = speed = ceiling = None
    for p in paths:
        data = recorded(p, "highway", ()) if p.suffix == ".json" else None
        if data is not None and data.get("kind") == "ceiling" and "rows" in data:
            ceiling = (str(p), data)
        elif data is not None and "rows" in data and "command" in data:
            speed = (str(p), data)
        elif data is not None and "runs" in data:
            bench = (str(p), data)
        else:
            raise ValueError(f"{p}: not pbrlang bench highway results, nor benchmarks/highway_speed.py's or "
                             "highway_ceiling.py's")
    if bench is None:
        raise ValueError("the highway page needs the bench results (highway.json) among --from")
    with malformed(paths):
        return render(bench[0], bench[1], speed, page_dir, ceiling)
