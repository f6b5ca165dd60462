"""Animation files: frames kept within their memory bound, formats by extension."""

from __future__ import annotations

import numpy as np
import pytest

from pbrlang.animation import AnimationError, Frames, check_target, write


def _frame(i: int) -> np.ndarray:
    return np.full((10, 10, 3), i % 256, dtype=np.uint8)  # 300 bytes


def _episode(frames: Frames, n: int) -> tuple[list, list[int]]:
    """Offer ``n`` states; return the pictures and the states drawn."""
    shots = [_frame(i) for i in range(n)]
    drawn: list[int] = []

    def draw(i):
        drawn.append(i)
        return shots[i]

    for i in range(n):
        frames.add(lambda i=i: draw(i))
    return shots, drawn


def test_a_short_episode_keeps_every_frame():
    frames = Frames(limit=10_000)
    shots, drawn = _episode(frames, 20)
    assert frames.stride == 1 and drawn == list(range(20))
    assert list(map(id, frames.final(lambda: pytest.fail("the last state is kept")))) == list(map(id, shots))


@pytest.mark.parametrize("n", [101, 1000, 4097])
def test_a_long_episode_halves_its_frame_rate_and_keeps_its_end(n):
    frames = Frames(limit=3_000)  # ten frames
    shots, drawn = _episode(frames, n)
    kept = frames.final(lambda: shots[-1])
    assert sum(f.nbytes for f in frames.frames) <= 3_000
    assert kept[0] is shots[0] and kept[-1] is shots[-1]
    stride = frames.stride
    assert stride & (stride - 1) == 0 and stride > 1  # a power of two
    assert list(map(id, kept[:-1])) == list(map(id, shots[::stride][: len(kept) - 1]))
    assert len(drawn) < 60  # states not kept are never drawn


def test_png_is_an_animated_png(tmp_path):
    from PIL import Image

    write(tmp_path / "a.png", [_frame(0), _frame(100), _frame(200)])
    with Image.open(tmp_path / "a.png") as im:
        assert im.format == "PNG" and im.n_frames == 3
    assert [p.name for p in tmp_path.iterdir()] == ["a.png"]  # no temporary file left


def test_check_target_accepts_a_writable_gif_or_png(tmp_path):
    check_target(tmp_path / "a.gif")
    check_target(tmp_path / "a.PNG")
    with pytest.raises(AnimationError, match="unknown format .webm"):
        check_target(tmp_path / "a.webm")
