#!/usr/bin/env python3
"""Renders README's strip of the daylight sky through a day (docs/math.md
section 18): `closedlight render MODEL --sky HOUR` at each hour, side by
side, each labelled with its hour. Needs Pillow.

    python3 assets/tools/sky_strip.py [--bin target/release/closedlight]
"""
import argparse
import subprocess
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw

HOURS = [5.5, 8.0, 10.5, 13.0, 15.5, 18.5]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/closedlight")
    ap.add_argument("--model", default="assets/models/suzanne.glb")
    ap.add_argument("--size", default="240x180")
    ap.add_argument("--exposure", default="-5")
    ap.add_argument("--out", default="docs/images/sky-day.png")
    a = ap.parse_args()
    frames = []
    with tempfile.TemporaryDirectory() as d:
        for h in HOURS:
            out = Path(d) / f"sky-{h}.png"
            subprocess.run(
                [a.bin, "render", a.model, "--sky", str(h), "--size", a.size,
                 "--exposure", a.exposure, "--quiet", "--out", str(out)],
                check=True,
            )
            img = Image.open(out).convert("RGB")
            ImageDraw.Draw(img).text((6, 4), f"{h:g}h", fill=(255, 255, 255))
            frames.append(img)
    w, h = frames[0].size
    strip = Image.new("RGB", (w * len(frames), h))
    for i, f in enumerate(frames):
        strip.paste(f, (i * w, 0))
    strip.save(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
