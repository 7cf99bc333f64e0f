#!/usr/bin/python3
"""Relief and colour views of the real development frames, in the frame's own pixels, for
labelling by eye (datasets/real-dev/README.md). No detector is run: the views come from the
raw depth alone (a table plane fitted by least squares with trimming, the height above it, the
height minus a smoothed copy), drawn with a coordinate grid every 20 px (labels every 100 px).

  views.py FRAME OUT_PREFIX [--box x0,y0,x1,y1]

FRAME: a CloPeMa depth PNG (16-bit mm, decoded here) or an organised PCD (binary or
binary_compressed). Writes OUT_PREFIX.relief.png, .height.png, .color.png (when coloured)
and 2x crops of the cloth OUT_PREFIX.relief_z{0,1,..}.png. Standard library + numpy only."""
import argparse, os, struct, subprocess, sys, tempfile, zlib
import numpy as np

FX = FY = 525.0; CX, CY = 319.5, 239.5  # the Kinect-like default (../shared/data/real/README.md)

def read_png16(path):
    """A non-interlaced 16-bit greyscale PNG (the CloPeMa depth), decoded with zlib."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path + ": not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, = struct.unpack(">I", data[pos : pos + 4]); t = data[pos + 4 : pos + 8]; body = data[pos + 8 : pos + 8 + n]
        if t == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 16 and ctype == 0 and interlace == 0, path + ": not 16-bit grey"
        elif t == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 2 * w)
    bpp, stride = 2, 2 * w
    out = np.zeros((h, stride), np.int32); prev = np.zeros(stride, np.int32)
    for y in range(h):
        ft, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if ft == 0: cur = line
        elif ft == 2: cur = (line + prev) & 255
        else:
            cur = np.zeros(stride, np.int32)
            for x in range(stride):
                a = cur[x - bpp] if x >= bpp else 0; b = prev[x]; c = prev[x - bpp] if x >= bpp else 0
                if ft == 1: pr = a
                elif ft == 3: pr = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pr) & 255
        out[y] = cur; prev = cur
    return (out[:, 0::2] * 256 + out[:, 1::2]).astype(np.float64)

def depth_png_points(path):
    d = read_png16(path)
    z = d / 1000.0
    v, u = np.mgrid[0 : d.shape[0], 0 : d.shape[1]]
    pts = np.stack([(u - CX) * z / FX, (v - CY) * z / FY, z], axis=-1)
    pts[d == 0] = np.nan
    return pts, None

def lzf_decompress(src, size):
    """LZF (liblzf's format, as PCD binary_compressed uses)."""
    out = bytearray(size); i = o = 0; n = len(src)
    while i < n:
        ctrl = src[i]; i += 1
        if ctrl < 32:
            ln = ctrl + 1; out[o : o + ln] = src[i : i + ln]; i += ln; o += ln
        else:
            ln = ctrl >> 5
            if ln == 7: ln += src[i]; i += 1
            ref = o - ((ctrl & 31) << 8) - src[i] - 1; i += 1; ln += 2
            if ref + ln <= o: out[o : o + ln] = out[ref : ref + ln]; o += ln
            else:
                for _ in range(ln): out[o] = out[ref]; o += 1; ref += 1
    return bytes(out)

def pcd_points(path):
    """An organised PCD v0.7 with fields x y z rgb(a), binary_compressed or binary."""
    with open(path, "rb") as f:
        data = f.read()
    header, pos = {}, 0
    while True:
        end = data.index(b"\n", pos); line = data[pos:end].decode(); pos = end + 1
        if line.startswith("#"): continue
        k, *v = line.split(); header[k] = v
        if k == "DATA": break
    w, h = int(header["WIDTH"][0]), int(header["HEIGHT"][0]); n = w * h
    fields = header["FIELDS"]; sizes = list(map(int, header["SIZE"]))
    if header["DATA"][0] == "binary_compressed":
        csize, usize = struct.unpack("<II", data[pos : pos + 8])
        raw = lzf_decompress(data[pos + 8 : pos + 8 + csize], usize)
        cols, off = {}, 0  # field-major
        for f_, s_ in zip(fields, sizes):
            cols[f_] = raw[off : off + n * s_]; off += n * s_
    else:
        rec = sum(sizes); raw = np.frombuffer(data[pos : pos + n * rec], np.uint8).reshape(n, rec)
        cols, off = {}, 0
        for f_, s_ in zip(fields, sizes):
            cols[f_] = raw[:, off : off + s_].tobytes(); off += s_
    pts = np.stack([np.frombuffer(cols[c], "<f4") for c in "xyz"], -1).astype(np.float64).reshape(h, w, 3)
    col = None
    cf = "rgba" if "rgba" in cols else ("rgb" if "rgb" in cols else None)
    if cf:
        rgb = np.frombuffer(cols[cf], "<u4")
        col = np.stack([(rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255], -1).astype(np.uint8).reshape(h, w, 3)
    return pts, col

def fit_plane(pts):
    """Least-squares plane of the valid points, refitted on the 60 % closest to it (the table
    dominates the frame; the garment rises above it). Returns (n, d) with n toward the sensor."""
    p = pts.reshape(-1, 3); p = p[np.isfinite(p).all(1)]
    keep = p
    for _ in range(6):
        c = keep.mean(0); _, _, vt = np.linalg.svd(keep - c, full_matrices=False)
        n = vt[2]
        if n[2] > 0: n = -n  # the sensor is at the origin looking along +z: up is toward -z
        d = -n @ c
        dist = p @ n + d
        # the table is the far (lower) part: keep the points nearest the plane below the median+
        keep = p[np.abs(dist) < np.quantile(np.abs(dist), 0.6)]
    return n, d

def blur(img, valid, sigma):
    """Normalised Gaussian blur (separable, numpy) that ignores invalid pixels."""
    r = int(3 * sigma); x = np.arange(-r, r + 1); k = np.exp(-0.5 * (x / sigma) ** 2); k /= k.sum()
    def sep(a):
        a = np.apply_along_axis(lambda m: np.convolve(m, k, mode="same"), 1, a)
        return np.apply_along_axis(lambda m: np.convolve(m, k, mode="same"), 0, a)
    num = sep(np.where(valid, img, 0.0)); den = sep(valid.astype(float))
    with np.errstate(invalid="ignore", divide="ignore"):
        return num / den

FONT = {  # 3x5 digits
    "0": "111101101101111", "1": "010110010010111", "2": "111001111100111", "3": "111001111001111",
    "4": "101101111001001", "5": "111100111001111", "6": "111100111101111", "7": "111001001001001",
    "8": "111101111101111", "9": "111101111001111"}

def text(img, x, y, s, color, scale=2):
    for i, ch in enumerate(s):
        bits = FONT[ch]
        for b in range(15):
            if bits[b] == "1":
                yy, xx = y + (b // 3) * scale, x + i * 4 * scale + (b % 3) * scale
                img[yy : yy + scale, xx : xx + scale] = color

def grid(img, step=20, major=100, scale=1, x0=0, y0=0, numbered=None):
    """Grid lines in frame pixels (img may be a crop at (x0, y0) zoomed by `scale`)."""
    h, w = img.shape[:2]
    for u in range((x0 // step) * step, x0 + w // scale + 1, step):
        X = (u - x0) * scale
        if 0 <= X < w:
            img[:, X] = img[:, X] * 0.4 + (np.array([255, 255, 0]) if u % major == 0 else np.array([90, 90, 90])) * 0.6
            if u % (numbered or major) == 0: text(img, X + 2, 2, str(u), (255, 255, 0))
    for v in range((y0 // step) * step, y0 + h // scale + 1, step):
        Y = (v - y0) * scale
        if 0 <= Y < h:
            img[Y, :] = img[Y, :] * 0.4 + (np.array([255, 255, 0]) if v % major == 0 else np.array([90, 90, 90])) * 0.6
            if v % (numbered or major) == 0: text(img, 2, Y + 2, str(v), (255, 255, 0))

def write_png(path, rgb):
    rgb = np.clip(rgb, 0, 255).astype(np.uint8); h, w = rgb.shape[:2]
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))

def diverging(x, lim):
    """Blue (below) - white - red (above), clipped at +-lim."""
    t = np.clip(x / lim, -1, 1)
    r = np.where(t > 0, 255, 255 * (1 + t)); b = np.where(t < 0, 255, 255 * (1 - t)); g = 255 * (1 - np.abs(t))
    return np.stack([r, g, b], -1)

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("frame"); ap.add_argument("out")
    ap.add_argument("--sigma", type=float, default=12.0, help="smoothing, px (~2.4 cm at 1 m)")
    ap.add_argument("--box", help="x0,y0,x1,y1: the garment's box in frame pixels for the zoomed crops")
    ap.add_argument("--relief-mm", type=float, default=4.0, help="colour limit of the relief, mm")
    a = ap.parse_args()
    pts, col = pcd_points(a.frame) if a.frame.endswith(".pcd") else depth_png_points(a.frame)
    valid = np.isfinite(pts).all(-1)
    n, d = fit_plane(pts)
    h = np.where(valid, np.nan_to_num(pts) @ n + d, np.nan)
    cloth = valid & (h > 0.004)
    hs = blur(np.nan_to_num(h), cloth, a.sigma)
    rel = np.where(cloth, h - hs, 0.0)
    img = diverging(rel * 1000, a.relief_mm)
    img[~valid] = (0, 0, 0); img[valid & ~cloth] = (200, 230, 200)
    # hill shade mixed in for the shape of the cloth
    gy, gx = np.gradient(np.nan_to_num(np.where(cloth, h, 0)))
    shade = np.clip(0.5 - 150 * (gx + gy), 0, 1)[..., None]
    img = np.where(cloth[..., None], img * (0.55 + 0.45 * shade), img)
    base = img.copy()
    grid(img); write_png(a.out + ".relief.png", img)
    hv = np.clip(np.nan_to_num(h) / max(0.01, np.nanquantile(h[cloth], 0.99) if cloth.any() else 0.01), 0, 1)
    himg = np.stack([hv * 255] * 3, -1); himg[~valid] = (60, 0, 0); grid(himg); write_png(a.out + ".height.png", himg)
    if col is not None:
        c = col.astype(float); grid(c); write_png(a.out + ".color.png", c)
    # Zoomed halves of the cloth's bounding box (rows/columns with a fair share of cloth).
    rows = np.where(cloth.sum(1) > 15)[0]; cols = np.where(cloth.sum(0) > 15)[0]
    if len(rows) and len(cols):
        y0, y1, x0, x1 = max(0, rows[0] - 5), rows[-1] + 6, max(0, cols[0] - 5), cols[-1] + 6
        if a.box: x0, y0, x1, y1 = map(int, a.box.split(","))
        halves = [(y0, (y0 + y1) // 2 + 10), ((y0 + y1) // 2 - 10, y1)] if (y1 - y0) <= (x1 - x0) * 1.2 else None
        if halves is None:  # tall: split in three
            t = (y1 - y0) // 3
            halves = [(y0, y0 + t + 10), (y0 + t - 10, y0 + 2 * t + 10), (y0 + 2 * t - 10, y1)]
        for q, (ya, yb) in enumerate(halves):
            for name, src in [("relief", base)] + ([("color", col.astype(float))] if col is not None else []):
                crop = np.repeat(np.repeat(src[ya:yb, x0:x1], 2, 0), 2, 1).astype(float)
                grid(crop, step=10, major=50, scale=2, x0=x0, y0=ya); write_png(f"{a.out}.{name}_z{q}.png", crop)
    if a.box:  # 4x tiles of 180 x 140 px over the box, numbered every 20 px
        x0, y0, x1, y1 = map(int, a.box.split(","))
        k = 0
        for ty in range(y0, y1, 130):
            for tx in range(x0, x1, 170):
                for name, src in [("relief", base)] + ([("color", col.astype(float))] if col is not None else []):
                    crop = np.repeat(np.repeat(src[ty:ty + 140, tx:tx + 180], 4, 0), 4, 1).astype(float)
                    grid(crop, step=10, major=50, scale=4, x0=tx, y0=ty, numbered=20)
                    write_png(f"{a.out}.{name}_t{k}.png", crop)
                k += 1
    print(f"{a.frame}: plane n={np.round(n, 3)}, cloth px {cloth.sum()}, height p99 {np.nanquantile(h[cloth], 0.99) * 1000:.1f} mm")

if __name__ == "__main__":
    main()
