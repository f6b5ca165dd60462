"""``pbrlang bench highway --from``: the page made from recorded results, nothing run."""

from __future__ import annotations

import json

from pbrlang.cli import main


def _results(tmp_path):
    runs = {f"pbr|trial={t}|budget=task|eval=1000": {
        "trial": t, "status": "budget", "search_time_s": 600.0 + t, "wall_time_s": 900.0, "candidates": 500,
        "train_reward": 0.1, "eval_seeds": 1000, "eval_reward": r, "eval_success_rate": 0.8, "eval_crashed": 0.2,
        "env": "highway-fast", "env_args": {"step_reward": 0.02}, "program": "while (not crashed()) {\n    faster();\n}\n",
    } for t, r in ((0, 0.4), (1, 0.3))}
    bench = tmp_path / "highway.json"
    bench.write_text(json.dumps({"runs": runs, "settings": {"trials": 2, "eval_seeds": 1000, "budget": None,
                                                            "workers": 2}, "machine": "m", "date": "d"}))
    speed = tmp_path / "speed.json"
    speed.write_text(json.dumps({"command": "benchmarks/highway_speed.py --steps 40", "python": "3.11",
                                 "highway_env": "1.12.2", "settings": {}, "rows": [
                                     {"id": "highway-fast", "stock": "highway-fast-v0", "steps": 60,
                                      "raw_steps_per_s": 10.0, "skill_calls_per_s": 20.0, "speedup": 2.0,
                                      "raw_profile_shares": {"neighbour search": 0.37,
                                                             "Kinematics observation": 0.2}}]}))
    return bench, speed


def test_the_page_reports_accumulated_reward_crash_rate_and_speed(tmp_path, capsys):
    bench, speed = _results(tmp_path)
    page = tmp_path / "page.md"
    assert main(["bench", "highway", "--from", str(bench), "--from", str(speed), "--page", str(page)]) == 0
    text = page.read_text()
    assert "| 0 | 20.00 | 20.0% | 600 s |" in text and "| 1 | 15.00 |" in text  # reward / step_reward
    assert "| PBR | 17.50 (mean of 2 trials) | 19 |" in text and "| DRL-abs | not run here" in text
    assert "1 of 2 trials reach it" in text and "4.00 short in the worst trial" in text
    assert "| `highway-fast` | `highway-fast-v0` | 60 | 10.00 | 20.00 | 2.00x | 20% / 37% / 0% / 0% |" in text
    assert text == capsys.readouterr().out


def test_the_page_needs_the_bench_results(tmp_path, capsys):
    _, speed = _results(tmp_path)
    assert main(["bench", "highway", "--from", str(speed), "--page", str(tmp_path / "p.md")]) == 2
    assert "needs the bench results" in capsys.readouterr().err
