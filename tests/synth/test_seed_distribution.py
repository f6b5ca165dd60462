"""benchmarks/seed_distribution.py: its statistics, and that the recorded page is what it
makes of the recorded results."""

import importlib.util
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("seed_distribution", ROOT / "benchmarks" / "seed_distribution.py")
sd = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sd)


def run(candidates, status="solved", seconds=1.0):
    return {"status": status, "candidates": candidates, "search_time_s": seconds, "eval_reward": 1.0}


def test_an_unsolved_run_counts_above_every_solved_one():
    runs = [run(c) for c in (10, 20, 30, 40, 50, 60, 70, 80, 90)] + [run(5, "budget")]
    s = sd.summary(runs)
    assert (s["median_candidates"], s["p90_candidates"], s["unsolved"]) == (50, 90, 1)
    assert not sd.meets_target(s)
    s = sd.summary(runs[:-1] + [run(100, "overfit")])
    assert s["overfit"] == 1 and s["unsolved"] == 1 and s["p90_candidates"] == 90
    assert sd.summary([run(1), run(2, "budget")])["p90_candidates"] == math.inf


def test_the_target_is_three_times_the_median_or_under_a_second():
    assert sd.meets_target(sd.summary([run(100)] * 9 + [run(300, seconds=5)]))
    assert not sd.meets_target(sd.summary([run(100)] * 8 + [run(301, seconds=5)] * 2))
    assert sd.meets_target(sd.summary([run(100, seconds=0.1)] * 8 + [run(10_000, seconds=0.5)] * 2))


def test_the_recorded_page_is_what_the_recorded_results_make():
    page = ROOT / "results" / "seed-robustness" / "distributions.md"
    import json

    sources = [json.loads((ROOT / "results" / "seed-robustness" / f"2026-12-18-{x}.json").read_text())
               for x in ("after", "before")]
    assert sd.render(sources, page.parent) == page.read_text()
