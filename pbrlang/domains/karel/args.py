"""Karel env args: parsers that accept ints, floats and strings, and the grid's bounds.

Each parser raises :class:`~pbrlang.domains.base.BadEnvArg` naming the arg and,
where there is one, the allowed range, so a bad task file or ``--env-arg`` is
refused before a world is built.
"""

from __future__ import annotations

from typing import Any, Callable

from pbrlang.domains.base import BadEnvArg
from pbrlang.domains.karel.world import BLOCKED_MOVES

MAX_SIDE = 1000
"""The largest grid side: a 1000x1000 world is 1 MB a buffer and resets in seconds
(Maze); far larger grids would exhaust memory before the first step."""


def int_arg(name: str, lo: int = 1, hi: int | None = None) -> Callable[[Any], int]:
    """A parser of integer arg ``name`` in ``lo..hi`` (integral floats and numeric strings too)."""

    def parse(v: Any) -> int:
        if isinstance(v, bool):
            raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}")
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, str):
            try:
                v = int(v.strip())
            except ValueError:
                raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}") from None
        if not isinstance(v, int):
            raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}")
        if v < lo:
            raise BadEnvArg(f"env arg {name} must be >= {lo}, got {v}")
        if hi is not None and v > hi:
            raise BadEnvArg(f"env arg {name} must be <= {hi} (allowed: {lo}..{hi}), got {v}")
        return v

    return parse


def prob_arg(name: str) -> Callable[[Any], float]:
    """A parser of probability arg ``name``: a number in [0, 1]."""

    def parse(v: Any) -> float:
        if isinstance(v, bool):
            raise BadEnvArg(f"env arg {name} must be a number in [0, 1], got {v!r}")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise BadEnvArg(f"env arg {name} must be a number in [0, 1], got {v!r}") from None
        if not 0.0 <= x <= 1.0:
            raise BadEnvArg(f"env arg {name} must be in [0, 1], got {x}")
        return x

    return parse


def choice_arg(name: str, choices: tuple[str, ...]) -> Callable[[Any], str]:
    """A parser of arg ``name`` that takes one of ``choices`` (any case, spaces trimmed)."""

    def parse(v: Any) -> str:
        if not isinstance(v, str) or v.strip().lower() not in choices:
            raise BadEnvArg(f"env arg {name} must be one of {', '.join(choices)}, got {v!r}")
        return v.strip().lower()

    return parse


def blocked_arg(v: Any) -> str:
    """``blocked_move``: what ``move`` into a wall does (:data:`~pbrlang.domains.karel.world.BLOCKED_MOVES`)."""
    if not isinstance(v, str) or v.strip().lower() not in BLOCKED_MOVES:
        raise BadEnvArg(f"env arg blocked_move must be one of {', '.join(BLOCKED_MOVES)}, got {v!r}")
    return v.strip().lower()


def grid_size(
    env_args: dict[str, Any], min_side: int, default: tuple[int, int], fixed: bool, who: str
) -> tuple[int, int]:
    """``(height, width)`` from ``size``/``height``/``width``, each side in ``min_side..MAX_SIDE``.

    Unset sides take ``default``; a ``fixed`` task (one hand-drawn map) refuses any
    other size rather than drawing a map it does not have.
    """
    lo, hi = min_side, MAX_SIDE
    size = int_arg("size", lo, hi)(env_args["size"]) if env_args.get("size") is not None else None
    h = int_arg("height", lo, hi)(env_args["height"]) if env_args.get("height") is not None else None
    w = int_arg("width", lo, hi)(env_args["width"]) if env_args.get("width") is not None else None
    if size is not None:
        if (h is not None and h != size) or (w is not None and w != size):
            raise BadEnvArg(f"env arg size={size} contradicts height={h} / width={w}")
        h = w = size
    h = default[0] if h is None else h
    w = default[1] if w is None else w
    if fixed and (h, w) != default:
        raise BadEnvArg(
            f"{who} uses a fixed {default[0]}x{default[1]} map and cannot be resized "
            f"(got {h}x{w}); leave size/height/width unset"
        )
    return h, w
