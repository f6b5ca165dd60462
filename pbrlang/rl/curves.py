"""Learning-curve pictures for the baselines' benchmark page, drawn with Pillow (a core
dependency; no plotting library is needed to make the page)."""

from __future__ import annotations

import os
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

SIZE = (640, 360)
MARGIN = (64, 28, 16, 40)  # left, top, right, bottom
COLOURS = {"DRL": (31, 119, 180), "DRL-abs": (214, 39, 40)}


def draw(runs: list[tuple[str, list]], path: Path, title: str) -> None:
    """One line per ``(label, curve)``, a curve being ``[timesteps, mean return, seconds]``
    rows (a None return, before the first episode ended, is skipped); the colour is the
    label's method (its first word)."""
    points = [[(x, y) for x, y, *_ in curve if y is not None] for _, curve in runs]
    xs = [x for p in points for x, _ in p] or [0, 1]
    ys = [y for p in points for _, y in p] or [0.0, 1.0]
    x0, x1 = 0, max(max(xs), 1)
    y0, y1 = min(min(ys), 0.0), max(max(ys), 1.0)
    img = Image.new("RGB", SIZE, "white")
    g = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    left, top, right, bottom = MARGIN[0], MARGIN[1], SIZE[0] - MARGIN[2], SIZE[1] - MARGIN[3]

    def at(x: float, y: float) -> tuple[float, float]:
        return (left + (x - x0) / (x1 - x0) * (right - left), bottom - (y - y0) / (y1 - y0) * (bottom - top))

    for y in sorted({y0, 0.0, y1}):
        _, py = at(x0, y)
        g.line([left, py, right, py], fill=(220, 220, 220))
        g.text((4, py - 6), f"{y:.2f}", fill=(0, 0, 0), font=font)
    g.rectangle([left, top, right, bottom], outline=(0, 0, 0))
    g.text((left, bottom + 6), "0", fill=(0, 0, 0), font=font)
    g.text((right - 80, bottom + 6), f"{x1:,} timesteps", fill=(0, 0, 0), font=font)
    g.text((left, 8), f"{title}: mean training return", fill=(0, 0, 0), font=font)
    seen = []
    for (label, _), p in zip(runs, points):
        method = label.split()[0]
        colour = COLOURS.get(method, (90, 90, 90))
        if len(p) > 1:
            g.line([at(x, y) for x, y in p], fill=colour, width=2)
        elif p:
            cx, cy = at(*p[0])
            g.ellipse([cx - 2, cy - 2, cx + 2, cy + 2], fill=colour)
        if method not in seen:
            g.text((right - 70, top + 6 + 14 * len(seen)), method, fill=colour, font=font)
            seen.append(method)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    img.save(tmp, format="PNG")
    os.replace(tmp, path)
