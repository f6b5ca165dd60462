"""`pbrlang run` in process: seed and size limits, --env-arg parsing, --render, --trace."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from rich.console import Console

from pbrlang import cli
from pbrlang.domains.base import Domain
from pbrlang.domains.karel.tasks.fourcorners import FourCorners

FIG26 = Path(__file__).parents[1] / "data" / "paper" / "fig26_fourcorners.pbr"
RUN = ["run", str(FIG26), "--env", "karel-fourcorners"]


@pytest.fixture
def wide(monkeypatch):
    """Tables wide enough that no cell wraps."""
    monkeypatch.setattr(cli, "out", Console(width=400, highlight=False, soft_wrap=True))


def run(capsys, *args):
    rc = cli.main([*RUN, *map(str, args)])
    o, e = capsys.readouterr()
    assert "Traceback" not in o + e and "internal error" not in e
    return rc, o, e


# ----------------------------------------------------------------------- seeds
@pytest.mark.parametrize("n", [1_000_001, 10**20])
def test_seed_counts_over_the_bound_exit_2(capsys, n):
    # 10**20 once raised OverflowError building a list of seeds (10**9: MemoryError).
    rc, o, e = run(capsys, "--seeds", n)
    assert rc == 2 and o == ""
    assert f"--seeds {n}: one run evaluates at most 1,000,000 seeds" in e and "--first-seed" in e


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--seeds", "0"], "--seeds must be at least 1"),
        (["--seeds", "-5"], "--seeds must be at least 1"),
        (["--seed", "-1"], "seeds are non-negative integers, got -1"),
        (["--first-seed", "-3"], "seeds are non-negative integers, got -3"),
        (["--horizon", "0"], "--horizon must be at least 1, got 0"),
        (["--fuel", "-1"], "--fuel must be at least 1, got -1"),
    ],
)
def test_impossible_seeds_and_budgets_exit_2(capsys, args, fragment):
    rc, o, e = run(capsys, *args)
    assert rc == 2 and o == "" and fragment in e


def test_seeds_are_streamed_as_a_range(capsys, monkeypatch):
    from pbrlang.runtime.evaluate import SerialEvaluator

    given = []
    evaluate = SerialEvaluator.evaluate
    monkeypatch.setattr(SerialEvaluator, "evaluate", lambda self, p, d, seeds, *a, **k: (
        given.append(seeds), evaluate(self, p, d, seeds, *a, **k))[1])
    first = 10**30
    rc, o, _ = run(capsys, "--first-seed", first, "--seeds", 3, "--json")
    rec = json.loads(o)
    assert rc == 0 and given == [range(first, first + 3)]
    assert rec["seeds"] == [first, first + 2] and [e["seed"] for e in rec["per_episode"]] == [first, first + 1, first + 2]
    assert list(rec)[-1] == "per_episode" and rec["per_episode"][0] == {
        "seed": first, "reward": 1.0, "steps": 42, "status": "terminated", "success": True}


# ---------------------------------------------------------------------- env args
@pytest.mark.parametrize(
    "arg, fragment",
    [
        ("size", "expects key=value"),
        ("=3", "expects key=value"),
        (" =3", "expects key=value"),
        ("size=1e400", "size=1e400: the number is out of range"),
        ("size=" + "9" * 5000, "size: the integer has 5000 digits, too many"),
        ("size=100000", "env arg size must be <= 1000 (allowed: 4..1000), got 100000"),
        ("height=" + "9" * 40, "env arg height must be <= 1000"),
    ],
)
def test_malformed_env_args_exit_2(capsys, arg, fragment):
    rc, o, e = run(capsys, "--env-arg", arg)
    assert rc == 2 and o == "" and fragment in e and len(e.splitlines()) <= 3


def test_an_env_arg_given_twice_exits_2(capsys):
    rc, _, e = run(capsys, "--env-arg", "size=6", "--env-arg", "size=7")
    assert rc == 2 and "--env-arg size is given twice" in e


def test_env_arg_values_keep_their_types():
    assert cli.parse_env_args(["size=7", "p=0.5", "flag=True", "mode=crash", " k = inf"]) == {
        "size": 7, "p": 0.5, "flag": True, "mode": "crash", "k": float("inf")}


# ------------------------------------------------------------------------ render
@pytest.mark.parametrize(
    "name, fragment",
    [
        ("missing/x.gif", "directory {tmp}/missing does not exist"),
        ("x.jpg", "unknown format .jpg; use .gif (animated GIF), .png (animated PNG) or .mp4 (video, with ffmpeg)"),
        ("x", "unknown format (no extension)"),
        ("x.mp4", "video needs ffmpeg on the PATH; write a .gif and convert it (ffmpeg -i x.gif x.mp4)"),
        ("dir.gif", "it is a directory"),
    ],
)
def test_a_bad_render_path_is_refused_before_running(capsys, tmp_path, monkeypatch, name, fragment):
    monkeypatch.setenv("PATH", str(tmp_path / "no-bin"))  # no ffmpeg
    (tmp_path / "dir.gif").mkdir()
    rc, o, e = run(capsys, "--seeds", 3, "--render", tmp_path / name)
    assert rc == 2 and o == ""  # nothing ran
    assert fragment.format(tmp=tmp_path) in e
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.gif"]


@pytest.mark.parametrize("ext, fmt", [(".gif", "GIF"), (".png", "PNG"), (".PNG", "PNG")])
def test_the_render_format_follows_the_extension(capsys, tmp_path, ext, fmt):
    from PIL import Image

    path = tmp_path / f"ep{ext}"
    rc, _, e = run(capsys, "--seed", 3, "--render", path)
    assert rc == 0 and f"wrote 43 frames to {path}" in e  # the initial state and 42 steps
    with Image.open(path) as im:
        assert im.format == fmt and im.n_frames == 43 and im.size == (192, 192)


def _fake_ffmpeg(tmp_path, monkeypatch, body: str) -> Path:
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "ffmpeg"
    exe.write_text("#!/bin/sh\n" + body)
    exe.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.defpath}")  # the fake comes first
    return tmp_path / "ffmpeg-args"


def test_mp4_pipes_the_frames_to_ffmpeg(capsys, tmp_path, monkeypatch):
    log = _fake_ffmpeg(tmp_path, monkeypatch, f'echo "$@" > {tmp_path}/ffmpeg-args\nfor a; do out=$a; done\ncat > "$out"\n')
    path = tmp_path / "ep.mp4"
    rc, _, e = run(capsys, "--seed", 3, "--render", path)
    assert rc == 0 and f"wrote 43 frames to {path}" in e
    assert path.stat().st_size == 43 * 192 * 192 * 3  # what the fake ffmpeg was sent
    args = log.read_text()
    assert "-f rawvideo -pix_fmt rgb24 -s 192x192 -framerate 1000/150 -i -" in args and "-f mp4" in args


def test_a_failing_ffmpeg_is_reported_after_the_results(capsys, tmp_path, monkeypatch):
    _fake_ffmpeg(tmp_path, monkeypatch, "cat > /dev/null\necho 'Unknown encoder libx264' >&2\nexit 1\n")
    rc, o, e = run(capsys, "--seeds", 2, "--render", tmp_path / "ep.mp4")
    assert rc == 2 and "mean reward" in o and "ffmpeg failed: Unknown encoder libx264" in e
    assert not (tmp_path / "ep.mp4").exists() and not list(tmp_path.glob(".ep.mp4*"))


def test_a_render_that_fails_to_write_comes_after_the_results(capsys, tmp_path, monkeypatch):
    def refuse(path, frames):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("pbrlang.animation.write", refuse)
    rc, o, e = run(capsys, "--seeds", 2, "--render", tmp_path / "ep.gif")
    assert rc == 2 and "mean reward" in o
    assert f"--render: cannot write {tmp_path / 'ep.gif'}: Permission denied" in e


def test_a_domain_without_pictures_refuses_render(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(FourCorners, "render_rgb", Domain.render_rgb)
    rc, o, e = run(capsys, "--render", tmp_path / "ep.gif")
    assert rc == 2 and o == "" and "--render: karel-fourcorners draws no pictures" in e


# ------------------------------------------------------------------------- trace
def _rows(text: str) -> dict[int, list[str]]:
    """Trace rows by step: [line, action, reward, what changed]."""
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("│")[1:-1]]
        if len(cells) == 5 and cells[0].isdigit():
            rows[int(cells[0])] = cells[1:]
    return rows


def test_trace_shows_the_initial_state_then_what_changed(capsys, wide):
    rc, o, _ = run(capsys, "--seed", 3, "--trace")
    assert rc == 0
    assert "initial abstract state: frontIsClear() leftIsClear() !rightIsClear() !present(marker)\n" in o
    rows = _rows(o)
    assert len(rows) == 42
    assert rows[1] == ["6", "move()", "0", "·"]
    assert rows[8] == ["6", "move()", "0", "!frontIsClear()"]
    assert rows[9] == ["3", "put(marker)", "+0.25", "present(marker)"]
    assert rows[10][3] == "frontIsClear()" and rows[11][3] == "!present(marker)"


def test_trace_of_minigrid_shows_changes_not_all_30_predicates(capsys, tmp_path, wide):
    pytest.importorskip("minigrid")
    prog = tmp_path / "p.pbr"
    prog.write_text("move();\nmove();\nmove();\nturnLeft();\n")
    rc = cli.main(["run", str(prog), "--env", "minigrid-findobject", "--seed", "0", "--trace"])
    o = capsys.readouterr().out
    assert rc == 0
    initial = next(line for line in o.splitlines() if line.startswith("initial abstract state: "))
    assert len(initial.split()) == 3 + 30
    rows = _rows(o)
    assert [r[3] for r in rows.values()] == ["·", "·", "leftIs(goal)", "!leftIs(goal) !leftIs(wall) rightIs(wall)"]


def test_a_long_trace_prints_its_first_rows(capsys, wide, monkeypatch):
    monkeypatch.setattr(cli, "MAX_TRACE_ROWS", 5)
    rc, o, _ = run(capsys, "--seed", 3, "--trace")
    assert rc == 0 and sorted(_rows(o)) == [1, 2, 3, 4, 5]
    assert "... 37 more steps (the trace shows the first 5)" in o
