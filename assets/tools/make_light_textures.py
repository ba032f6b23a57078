#!/usr/bin/env python3
"""Writes the light textures in assets/textures/ (standard library only):

  stained_glass.png  48 x 32, a stained-glass window: a 6 x 4 grid of
                     coloured panes, each a flat sRGB colour, between dark
                     lead lines one texel wide, and one clear pane.

Run from the repository root: python3 assets/tools/make_light_textures.py
The output is deterministic (no randomness, fixed zlib level).
"""
import struct
import zlib

PANES = [
    (200, 40, 40), (230, 180, 40), (40, 90, 200), (40, 160, 80), (150, 50, 170), (230, 120, 30),
    (40, 90, 200), (255, 255, 255), (200, 40, 40), (230, 180, 40), (40, 160, 80), (40, 90, 200),
    (230, 120, 30), (40, 160, 80), (150, 50, 170), (40, 90, 200), (200, 40, 40), (230, 180, 40),
    (230, 180, 40), (200, 40, 40), (40, 90, 200), (230, 120, 30), (40, 160, 80), (150, 50, 170),
]
W, H, COLS, ROWS = 48, 32, 6, 4
LEAD = (12, 12, 12)


def texel(x, y):
    pw, ph = W // COLS, H // ROWS
    if x % pw == 0 or y % ph == 0 or x == W - 1 or y == H - 1:
        return LEAD
    return PANES[(y // ph) * COLS + x // pw]


def png(width, height, rows):
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


rows = [[texel(x, y) for x in range(W)] for y in range(H)]
with open("assets/textures/stained_glass.png", "wb") as f:
    f.write(png(W, H, rows))
