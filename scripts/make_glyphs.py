"""Regenerate fsi/report/glyphs.py: the anti-aliased glyphs of DejaVu Sans that the
matplotlib-free pictures of `fsi run` are lettered with (fsi/report/raster.py).

    scripts/fsi-env python scripts/make_glyphs.py

Rendered once by FreeType (matplotlib's ft2font) and stored as data, so drawing a run's
pictures needs neither matplotlib nor a font at run time.
"""

from __future__ import annotations

import base64
import zlib
from pathlib import Path

import numpy as np
from matplotlib import font_manager, ft2font

SIZE_PX = 15  # em height in pixels: legible at the pictures' 1000 x 560 pixels
CHARS = [chr(c) for c in range(32, 127)] + ["µ", "−", "×", "°", "Δ", "·"]
OUT = Path(__file__).resolve().parents[1] / "fsi" / "report" / "glyphs.py"


def main() -> None:
    path = font_manager.findfont("DejaVu Sans")
    font = ft2font.FT2Font(path)
    font.set_size(SIZE_PX, 72)  # points at 72 dpi: one point is one pixel
    ascent, descent = font.ascender * SIZE_PX / font.units_per_EM, \
        -font.descender * SIZE_PX / font.units_per_EM
    rows = []
    for ch in CHARS:
        glyph = font.load_char(ord(ch))
        font.set_text(ch, 0.0)
        font.draw_glyphs_to_bitmap(antialiased=True)
        ink = np.asarray(font.get_image(), dtype=np.uint8)
        left, top = glyph.horiBearingX / 64, glyph.horiBearingY / 64
        advance = glyph.linearHoriAdvance / 65536
        data = base64.b64encode(zlib.compress(ink.tobytes(), 9)).decode()
        rows.append(f"    {ch!r}: ({advance:.3f}, {left:.3f}, {top:.3f}, {ink.shape[0]}, "
                    f"{ink.shape[1]}, {data!r}),")
    OUT.write_text(
        '"""Anti-aliased glyphs of DejaVu Sans (Bitstream Vera licence) at '
        f'{SIZE_PX} px, written by\nscripts/make_glyphs.py: char -> (advance, left bearing, '
        'top bearing, rows, columns,\nbase64 of the zlib-compressed 8-bit coverage), '
        'lengths in pixels."""\n\n'
        f"SIZE_PX = {SIZE_PX}\nASCENT = {ascent:.3f}\nDESCENT = {descent:.3f}\n\n"
        "GLYPHS = {\n" + "\n".join(rows) + "\n}\n")
    print(f"{OUT}: {len(CHARS)} glyphs")


if __name__ == "__main__":
    main()
