"""Line charts drawn straight into a PNG, without matplotlib: a run's own pictures cost a few
milliseconds instead of the ~0.35 s that importing and driving pyplot takes, which is more
than the paper scene's solve (docs/performance.md). Anti-aliased lines, markers and
lettering (DejaVu Sans glyphs stored in fsi/report/glyphs.py); numpy and zlib only.
Figures for reports still use matplotlib (fsi.report.plots.pyplot)."""

from __future__ import annotations

import base64
import math
import os
import struct
import zlib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from fsi.report.glyphs import ASCENT, DESCENT, GLYPHS

BLACK = (0, 0, 0)
GRID = (225, 225, 225)


def viridis(n: int) -> list[tuple[int, int, int]]:
    """n colours along viridis (dark blue to yellow-green), as matplotlib's defaults run."""
    stops = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98],
                      [253, 231, 37]], dtype=float)
    t = np.linspace(0.0, 0.9, max(n, 1)) * (len(stops) - 1)
    k = np.minimum(t.astype(int), len(stops) - 2)
    c = stops[k] + (t - k)[:, None] * (stops[k + 1] - stops[k])
    return [tuple(int(v) for v in row) for row in c]


@lru_cache(maxsize=None)
def _glyph(ch: str):
    advance, left, top, rows, cols, data = GLYPHS.get(ch, GLYPHS["?"])
    ink = np.frombuffer(zlib.decompress(base64.b64decode(data)), np.uint8).reshape(rows, cols)
    return advance, left, top, ink.astype(float) / 255.0


def text_width(text: str) -> float:
    return sum(_glyph(ch)[0] for ch in text)


def _text_coverage(text: str) -> np.ndarray:
    """The text's coverage (0..1), baseline at row round(ASCENT) + 1."""
    height = int(math.ceil(ASCENT + DESCENT)) + 3
    out = np.zeros((height, int(math.ceil(text_width(text))) + 4))
    pen, base = 0.0, int(round(ASCENT)) + 1
    for ch in text:
        advance, left, top, ink = _glyph(ch)
        # The stored bitmap has one row of padding above the ink (scripts/make_glyphs.py).
        r0, c0 = base - int(round(top)) - 1, int(round(pen + left))
        r1, c1 = min(r0 + ink.shape[0], height), min(c0 + ink.shape[1], out.shape[1])
        if r1 > max(r0, 0) and c1 > c0:
            out[max(r0, 0):r1, c0:c1] = np.maximum(out[max(r0, 0):r1, c0:c1],
                                                   ink[max(-r0, 0):r1 - r0, : c1 - c0])
        pen += advance
    return out


class Canvas:
    """An RGB image in pixels, y down, painted with anti-aliased coverage."""

    def __init__(self, width: int, height: int):
        self.rgb = np.full((height, width, 3), 255.0, dtype=np.float32)

    def _blend(self, row: int, col: int, coverage: np.ndarray, colour) -> None:
        h, w = self.rgb.shape[:2]
        r0, c0 = max(row, 0), max(col, 0)
        r1, c1 = min(row + coverage.shape[0], h), min(col + coverage.shape[1], w)
        if r1 <= r0 or c1 <= c0:
            return
        a = coverage[r0 - row:r1 - row, c0 - col:c1 - col]
        hit = a > 0.0  # a long line's box is mostly empty: paint only what it covers
        patch = self.rgb[r0:r1, c0:c1]
        alpha = a[hit][:, None]
        patch[hit] = patch[hit] * (1.0 - alpha) + np.asarray(colour, np.float32) * alpha

    def polyline(self, x, y, colour, width: float = 1.5) -> None:
        """A connected line through the points (pixels), its joints painted once."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        if len(x) == 0:
            return
        r = width / 2.0
        c0, c1 = int(math.floor(x.min() - r - 1)), int(math.ceil(x.max() + r + 1))
        r0, r1 = int(math.floor(y.min() - r - 1)), int(math.ceil(y.max() + r + 1))
        cover = np.zeros((r1 - r0 + 1, c1 - c0 + 1))
        for k in range(max(len(x) - 1, 1)):
            xa, ya = x[k], y[k]
            xb, yb = (x[k + 1], y[k + 1]) if len(x) > 1 else (xa, ya)
            lo_c, hi_c = int(min(xa, xb) - r - 1) - c0, int(max(xa, xb) + r + 2) - c0
            lo_r, hi_r = int(min(ya, yb) - r - 1) - r0, int(max(ya, yb) + r + 2) - r0
            cc, rr = np.meshgrid(np.arange(lo_c, hi_c) + c0, np.arange(lo_r, hi_r) + r0)
            dx, dy = xb - xa, yb - ya
            length2 = dx * dx + dy * dy
            t = 0.0 if length2 == 0 else np.clip(((cc - xa) * dx + (rr - ya) * dy) / length2,
                                                  0.0, 1.0)
            dist = np.hypot(cc - (xa + t * dx), rr - (ya + t * dy))
            part = np.clip(r + 0.5 - dist, 0.0, 1.0)
            cover[lo_r:hi_r, lo_c:hi_c] = np.maximum(cover[lo_r:hi_r, lo_c:hi_c], part)
        self._blend(r0, c0, cover, colour)

    def dots(self, x, y, colour, radius: float = 3.0) -> None:
        for xc, yc in zip(np.asarray(x, float), np.asarray(y, float)):
            n = int(math.ceil(radius)) + 1
            cc, rr = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
            col, row = int(round(xc)), int(round(yc))
            dist = np.hypot(cc + col - xc, rr + row - yc)
            self._blend(row - n, col - n, np.clip(radius + 0.5 - dist, 0.0, 1.0), colour)

    def text(self, x: float, y: float, text: str, anchor: str = "left", colour=BLACK,
             vertical: bool = False) -> None:
        """Text whose anchor ('left', 'centre', 'right') sits at x, vertically centred on y;
        vertical=True turns it a quarter turn anticlockwise (centred on (x, y))."""
        cover = _text_coverage(text)
        if vertical:
            cover = np.rot90(cover)
            self._blend(int(round(y - cover.shape[0] / 2)), int(round(x - cover.shape[1] / 2)),
                        cover, colour)
            return
        w = text_width(text)
        left = {"left": x, "centre": x - w / 2, "right": x - w}[anchor]
        self._blend(int(round(y - cover.shape[0] / 2)), int(round(left)), cover, colour)

    def save_png(self, path: Path) -> None:
        """Written beside its name and renamed when complete."""
        img = np.clip(np.rint(self.rgb), 0, 255).astype(np.uint8)
        h, w = img.shape[:2]
        raw = b"".join(b"\x00" + img[k].tobytes() for k in range(h))

        def chunk(kind: bytes, data: bytes) -> bytes:
            body = kind + data
            return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

        png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
               + chunk(b"IDAT", zlib.compress(raw, 3)) + chunk(b"IEND", b""))
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp.png")
        tmp.write_bytes(png)
        os.replace(tmp, path)


def nice_ticks(lo: float, hi: float, target: int = 6) -> np.ndarray:
    """Round tick values covering [lo, hi]: steps of 1, 2 or 5 times a power of ten."""
    # One value (or values alike to round-off: a held inlet pressure): a span around it.
    if not hi - lo > 1e-9 * max(abs(lo), abs(hi)):
        span = abs(lo) * 0.1 or 1.0
        lo, hi = lo - span, hi + span
    raw = (hi - lo) / target
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    return np.arange(first, hi + step * 1e-9, step)


def tick_label(v: float, step: float) -> str:
    decimals = max(0, -int(math.floor(math.log10(step) + 1e-9)))
    text = f"{v:.{decimals}f}" if abs(v) < 1e6 else f"{v:.3g}"
    if float(text) == 0.0:
        text = text.lstrip("-")  # no "-0"
    return text.replace("-", "−")


@dataclass
class Series:
    x: np.ndarray
    y: np.ndarray
    colour: tuple
    label: str = ""
    markers: bool = False
    line: bool = True  # False: markers alone (measured points)


@dataclass
class Panel:
    """One set of axes: its series, labels and the y direction."""

    xlabel: str
    ylabel: str
    series: list = field(default_factory=list)
    title: str = ""
    invert_y: bool = False


def draw(panels: list[Panel], path: Path, width: int = 960, height: int = 540) -> Path:
    """The panels side by side in one picture, each with a grid, ticks, axis labels, an
    optional title and a legend of its labelled series."""
    canvas = Canvas(width, height)
    cell = width / len(panels)
    for k, panel in enumerate(panels):
        _panel(canvas, panel, k * cell, cell, height)
    canvas.save_png(path)
    return Path(path)


def _panel(canvas: Canvas, panel: Panel, x0: float, w: float, h: float) -> None:
    xs = np.concatenate([s.x for s in panel.series]) if panel.series else np.zeros(1)
    ys = np.concatenate([s.y for s in panel.series]) if panel.series else np.zeros(1)
    xt, yt = nice_ticks(float(xs.min()), float(xs.max())), nice_ticks(float(ys.min()),
                                                                      float(ys.max()))
    ylabels = [tick_label(v, yt[1] - yt[0] if len(yt) > 1 else 1.0) for v in yt]
    left = x0 + 34 + max(text_width(t) for t in ylabels)
    right, top, bottom = x0 + w - 18, 34 if panel.title else 16, h - 52
    xlo, xhi = min(xt[0], xs.min()), max(xt[-1], xs.max())
    ylo, yhi = min(yt[0], ys.min()), max(yt[-1], ys.max())

    def px(v):
        return left + (np.asarray(v) - xlo) / (xhi - xlo or 1.0) * (right - left)

    def py(v):
        f = (np.asarray(v) - ylo) / (yhi - ylo or 1.0)
        return top + (f if panel.invert_y else 1.0 - f) * (bottom - top)

    for v in xt:
        canvas.polyline([px(v)] * 2, [top, bottom], GRID, 1.0)
        canvas.text(px(v), bottom + 13, tick_label(v, xt[1] - xt[0] if len(xt) > 1 else 1.0),
                    "centre")
    for v, label in zip(yt, ylabels):
        canvas.polyline([left, right], [py(v)] * 2, GRID, 1.0)
        canvas.text(left - 6, py(v), label, "right")
    for s in panel.series:
        if s.line:
            canvas.polyline(px(s.x), py(s.y), s.colour, 1.8)
        if s.markers:
            canvas.dots(px(s.x), py(s.y), s.colour)
    canvas.polyline([left, right, right, left, left], [top, top, bottom, bottom, top], BLACK,
                    1.0)
    canvas.text((left + right) / 2, h - 18, panel.xlabel, "centre")
    canvas.text(x0 + 11, (top + bottom) / 2, panel.ylabel, vertical=True)
    if panel.title:
        canvas.text((left + right) / 2, 15, panel.title, "centre")
    labelled = [s for s in panel.series if s.label]
    if labelled:  # the legend on white, where it hides the fewest points of the lines
        w_box = 44 + max(text_width(s.label) for s in labelled)
        h_box = 18 * len(labelled) + 8
        points = np.concatenate([np.column_stack([px(s.x), py(s.y)]) for s in panel.series])
        dense = _densify(points)
        spots = [(lx, ly) for ly in (top + 4, bottom - h_box - 4)
                 for lx in (right - w_box - 4, (left + right - w_box) / 2, left + 4)]
        lx, ly = min(spots, key=lambda c: int(np.sum(
            (dense[:, 0] >= c[0]) & (dense[:, 0] <= c[0] + w_box)
            & (dense[:, 1] >= c[1]) & (dense[:, 1] <= c[1] + h_box))))
        canvas._blend(int(ly), int(lx), np.ones((h_box, int(w_box))), (255, 255, 255))
        for k, s in enumerate(labelled):
            y = ly + 12 + 18 * k
            canvas.polyline([lx + 6, lx + 30], [y, y], s.colour, 1.8)
            canvas.text(lx + 36, y, s.label)


def _densify(points: np.ndarray, step: float = 4.0) -> np.ndarray:
    """Points every `step` pixels along the polyline through `points` (its segments too)."""
    out = [points]
    for a, b in zip(points[:-1], points[1:]):
        n = int(np.hypot(*(b - a)) // step)
        if n > 1:
            t = np.linspace(0.0, 1.0, n)[:, None]
            out.append(a + t * (b - a))
    return np.concatenate(out)
