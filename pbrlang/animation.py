"""An episode as an animation file whose format follows the file's extension.

``.gif`` is an animated GIF; ``.png`` an animated PNG (APNG), which viewers
without APNG support show as its first frame, the initial state; ``.mp4`` a
video in ffmpeg's default MP4 codec, written when ``ffmpeg`` is on the PATH and
refused otherwise with the command that converts a GIF.  The path
is checked before the episode runs, so a long run never ends on a mistyped or
unwritable path.  Frames are kept within a memory bound by halving the frame
rate of a long episode (every 2nd, 4th, ... step) rather than cutting its end.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Callable

FORMATS = {".gif": "GIF", ".png": "PNG"}
"""Extension -> Pillow format."""

FRAME_MS = 150
"""How long each frame shows, in milliseconds."""

MAX_FRAME_BYTES = 128 * 2**20
"""Raw RGB bytes of frames kept for one animation (a 12x12 Karel frame is 110 KB)."""


class AnimationError(ValueError):
    """The animation cannot be written to the path asked for."""


def check_target(path: Path) -> None:
    """Raise :class:`AnimationError` unless ``path`` names a format and a writable place."""
    ext = path.suffix.lower()
    if ext == ".mp4" and shutil.which("ffmpeg") is None:
        raise AnimationError(
            f"cannot write {path}: video needs ffmpeg on the PATH; write a .gif and convert it "
            f"(ffmpeg -i {path.with_suffix('.gif').name} {path.name})"
        )
    if ext not in FORMATS and ext != ".mp4":
        raise AnimationError(
            f"cannot write {path}: unknown format {ext or '(no extension)'}; "
            "use .gif (animated GIF), .png (animated PNG) or .mp4 (video, with ffmpeg)"
        )
    if path.is_dir():
        raise AnimationError(f"cannot write {path}: it is a directory")
    parent = path.parent
    if not parent.is_dir():
        raise AnimationError(f"cannot write {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise AnimationError(f"cannot write {path}: directory {parent} is not writable")


class Frames:
    """The frames of one episode: every ``stride``-th, within :data:`MAX_FRAME_BYTES`.

    ``add(draw)`` is called once per state; ``draw()`` makes the picture and runs
    only for the states kept, so a long episode costs a few renders per kept frame.
    """

    def __init__(self, limit: int = MAX_FRAME_BYTES) -> None:
        self.limit = limit
        self.frames: list[Any] = []
        self.nbytes = 0
        self.stride = 1
        self.seen = 0
        self.last_kept = True

    def add(self, draw: Callable[[], Any]) -> None:
        self.last_kept = self.seen % self.stride == 0
        self.seen += 1
        if not self.last_kept:
            return
        frame = draw()
        self.frames.append(frame)
        self.nbytes += frame.nbytes
        if self.nbytes > self.limit and len(self.frames) > 1:
            self.last_kept = len(self.frames) % 2 == 1  # frames[::2] keeps the newest one
            self.frames = self.frames[::2]
            self.stride *= 2
            self.nbytes = sum(f.nbytes for f in self.frames)

    def final(self, draw_last: Callable[[], Any]) -> list[Any]:
        """The kept frames, ending on the episode's last state (``draw_last()``)."""
        return self.frames if self.last_kept else self.frames + [draw_last()]


def write(path: Path, frames: list[Any]) -> None:
    """Write ``frames`` (``H x W x 3`` uint8 arrays) as an animation, atomically."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        if path.suffix.lower() == ".mp4":
            _write_video(tmp, frames)
        else:
            from PIL import Image

            images = [Image.fromarray(f) for f in frames]
            images[0].save(
                tmp, format=FORMATS[path.suffix.lower()], save_all=True, append_images=images[1:],
                duration=FRAME_MS, loop=0,
            )
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _write_video(tmp: Path, frames: list[Any]) -> None:
    """Pipe raw RGB frames to ffmpeg; sides are padded to even sizes, as H.264 needs."""
    h, w = frames[0].shape[:2]
    cmd = [
        "ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
        "-framerate", f"1000/{FRAME_MS}", "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
        "-pix_fmt", "yuv420p", "-f", "mp4", str(tmp),
    ]
    proc = subprocess.run(cmd, input=b"".join(f.tobytes() for f in frames), capture_output=True)
    if proc.returncode != 0:
        detail = proc.stderr.decode(errors="replace").strip().splitlines()
        raise OSError(f"ffmpeg failed: {detail[-1] if detail else f'exit status {proc.returncode}'}")
