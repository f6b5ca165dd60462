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


def _ceiling(tmp_path):
    path = tmp_path / "ceiling.json"
    row = lambda setting, lit, env, crash: {  # noqa: E731
        "program": "benchmarks/highway_hand/pass-left.pbr", "setting": setting, "env": "highway-fast", "env_args": {},
        "seeds": 200, "rightmost": {"mean": lit, "std": 1.0, "wall_s": 1.0},
        "highway-env": {"mean": env, "std": 1.0, "wall_s": 1.0}, "crash_rate": crash}
    path.write_text(json.dumps({"kind": "ceiling", "settings": {"seeds": 200}, "command": "benchmarks/highway_ceiling.py",
                                "rows": [row("3 lanes", 5.5, 9.0, 0.25), row("4 lanes", 10.5, 15.2, 0.075)],
                                "machine": "m", "date": "d"}))
    return path


def test_the_page_reports_what_hand_written_programs_reach(tmp_path):
    bench, _ = _results(tmp_path)
    page = tmp_path / "page.md"
    assert main(["bench", "highway", "--from", str(bench), "--from", str(_ceiling(tmp_path)), "--page", str(page)]) == 0
    text = page.read_text()
    assert "| 3 lanes | 5.50 | 9.00 | 25.0% |" in text and "| 4 lanes | 10.50 | 15.20 | 7.5% |" in text
    assert "The best earns 10.50 of the paper's text's reward (8.50 short of 19) and 15.20 of highway-env's" in text
    assert f"--from {bench} --from {tmp_path / 'ceiling.json'}" in text
    assert "Neither hand-written program below reaches it: the better earns 10.50" in text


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
