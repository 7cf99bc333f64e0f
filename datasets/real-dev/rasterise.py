#!/usr/bin/python3
"""Rasterises the hand traces (traces/NAME.json: crease centre lines in the frame's own pixels,
each with a width) into NAME.vertex_labels.png: 8-bit grey, the frame's size, pixel (u, v) =
input vertex v*width+u, value = the crease's id (0 = not a wrinkle), with the PNG text
"ironkit:label-start" saying how the labels were made (eval reports it). `ironkit eval` reads it
(datasets/README.md, "vertex label images"); each id is one labelled region.

  rasterise.py [--width 640 --height 480] [--overlay DIR]   (run in datasets/real-dev)

Standard library + numpy only."""
import argparse, glob, json, os, struct, sys, zlib
import numpy as np

PROVENANCE = "empty: blind hand traces (datasets/real-dev/traces), no detector run or shown"

def write_png_grey(path, values, text=None):
    values = values.astype(np.uint8); h, w = values.shape
    raw = b"".join(b"\x00" + values[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                (chunk(b"tEXt", b"ironkit:label-start\0" + text.encode()) if text else b"") +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))

def rasterise(creases, w, h):
    """Pixels whose centre is within width/2 of a crease's polyline get its id (a later crease
    wins where two overlap, so crossing creases stay two regions)."""
    out = np.zeros((h, w), np.uint8)
    v, u = np.mgrid[0:h, 0:w].astype(float)
    for c in creases:
        cid = int(c["id"])
        if not 1 <= cid <= 255: sys.exit(f"crease id {cid} must be 1..255")
        pts = np.asarray(c["points"], float); r = float(c["width_px"]) / 2
        if len(pts) < 2: sys.exit(f"crease {cid}: needs >= 2 points")
        d2 = np.full((h, w), np.inf)
        for a, b in zip(pts[:-1], pts[1:]):
            ab = b - a; t = np.clip(((u - a[0]) * ab[0] + (v - a[1]) * ab[1]) / max(ab @ ab, 1e-9), 0, 1)
            d2 = np.minimum(d2, (u - a[0] - t * ab[0]) ** 2 + (v - a[1] - t * ab[1]) ** 2)
        out[d2 <= r * r] = cid
    return out

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=640); ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--overlay", help="also write NAME.overlay.png (labels over the relief view NAME.relief.png found there)")
    a = ap.parse_args()
    for path in sorted(glob.glob("traces/*.json")):
        name = os.path.basename(path)[: -len(".json")]
        t = json.load(open(path))
        m = rasterise(t["creases"], a.width, a.height)
        write_png_grey(f"{name}.vertex_labels.png", m, PROVENANCE)
        print(f"{name}: {len(t['creases'])} creases, {int((m > 0).sum())} px labelled")

if __name__ == "__main__":
    main()
