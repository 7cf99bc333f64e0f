#!/usr/bin/python3
"""Writes the robustness corpus: small bad inputs of every kind ironkit reads (a few kB each),
and cases.json listing how to run the CLI on each and which exit codes are right.

Usage: make_corpus.py OUTDIR

Each case: {"name", "args" (with {dir} for OUTDIR), "file" (the path a clean error message
must name, or null), "rc" (allowed exit codes), optionally "max_mb" (a peak-memory ceiling)}. run_corpus.py replays them. The classes are
those of issue 13: header lies, truncation, trailing data, strict counts, duplicated
properties, PCD sizes and LZF payloads, foreign files, directories as files, absurd
coordinates, option bounds, strict numbers, config keys, arm-log footers."""
import json
import math
import os
import random
import struct
import sys

OUT = os.path.abspath(sys.argv[1])
os.makedirs(os.path.join(OUT, "out"), exist_ok=True)  # outputs of the cases
CASES = []
rng = random.Random(13)


def path(name):
    return os.path.join(OUT, name)


def write(name, data):
    p = path(name)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return p


def case(name, args, file=None, rc=(1,), max_mb=None):
    CASES.append({"name": name, "args": args, "file": file, "rc": list(rc)})
    if max_mb is not None:  # a tighter memory ceiling than run_corpus.py's bound
        CASES[-1]["max_mb"] = max_mb


# ---------------------------------------------------------------- a small valid scene
# A 0.5 x 0.4 m grey board at z = 0 and a red 0.24 x 0.16 m cloth 8 mm above it with one
# ridge, 1 cm spacing (~2,000 vertices, 34 kB binary). Up is +z.
def scene():
    verts = []
    for i in range(50):
        for j in range(40):
            x, y = i * 0.01, j * 0.01
            cloth = 0.13 <= x <= 0.37 and 0.12 <= y <= 0.28
            z = 0.008 + 0.01 * math.exp(-((x - 0.25) / 0.02) ** 2) if cloth else 0.0
            col = (200, 30, 30) if cloth else (128, 128, 128)
            verts.append((x, y, z) + col + (1 if cloth and z > 0.012 else 0, 1 if cloth else 0))
    return verts


V = scene()
PROPS = ["float x", "float y", "float z", "uchar red", "uchar green", "uchar blue", "uchar label", "uchar garment"]
REC = struct.Struct("<fffBBBBB")


def header(n, fmt="binary_little_endian", props=PROPS, extra=""):
    return ("ply\nformat %s 1.0\nelement vertex %s\n" % (fmt, n) + "".join("property %s\n" % p for p in props) +
            extra + "end_header\n").encode()


def ply(verts, n=None, extra="", tail=b""):
    return header(len(verts) if n is None else n, extra=extra) + b"".join(REC.pack(*v) for v in verts) + tail


def ply_ascii(verts, n=None, tail=""):
    rows = "".join("%.6g %.6g %.6g %d %d %d %d %d\n" % v for v in verts)
    return header(len(verts) if n is None else n, "ascii") + (rows + tail).encode()


def perceive(name, p, rc=(1,), extra=()):
    case(name, ["perceive", p, "-o", "{dir}/out/" + name, "-q", "--up", "0,0,1"] + list(extra), p, rc)


def descriptor(name, p, rc=(1,), extra=()):
    case(name, ["descriptor", p, "--out", "{dir}/out/" + name + ".f32"] + list(extra), p, rc)


good = write("good.ply", ply(V))
small = V[:200]

# ---------------------------------------------------------------- PLY header lies and sizes
for n in ["2147483648", "400000000", "4294967296", "18446744073709551617", "-1", "0", "abc", "1e3", "2000abc",
          str(len(small) + 1), str(2 * len(small))]:
    perceive("ply_count_" + n.replace("-", "neg"), write("ply/count_%s.ply" % n, ply(small, n=n)))
perceive("ply_count_minus1_trailing", write("ply/count_minus1.ply", ply(small, n=len(small) - 1)))
perceive("ply_count_half_trailing", write("ply/count_half.ply", ply(small, n=len(small) // 2)))
perceive("ply_ascii_count_plus1", write("ply/ascii_plus1.ply", ply_ascii(small, n=len(small) + 1)))
perceive("ply_ascii_count_minus1", write("ply/ascii_minus1.ply", ply_ascii(small, n=len(small) - 1)))
perceive("ply_ascii_count_4e8", write("ply/ascii_4e8.ply", ply_ascii(small, n=400000000)))
perceive("ply_ascii_trailing_row", write("ply/ascii_trailing.ply", ply_ascii(small, tail="1 2 3 4 5 6 7 8\n")))
perceive("ply_ascii_short_last_row", write("ply/ascii_short.ply", ply_ascii(small)[:-6] + b"\n"))
perceive("ply_ascii_one_line", write("ply/ascii_one_line.ply", header(len(small), "ascii") +
                                     " ".join("%g %g %g %d %d %d %d %d" % v for v in small).encode() + b"\n"))
perceive("ply_duplicate_label", write("ply/dup_label.ply",
                                      ply(small).replace(b"property uchar garment", b"property uchar label", 1)))
perceive("ply_duplicate_x", write("ply/dup_x.ply", ply(small).replace(b"property uchar garment", b"property uchar x", 1)))
perceive("ply_two_vertex_elements", write("ply/two_vertex.ply",
         ply(small, extra="element vertex 2\nproperty float x\nproperty float y\nproperty float z\n",
             tail=struct.pack("<6f", 0, 0, 0, 1, 1, 1))))
FACE = "element face 1\nproperty list %s int vertex_indices\n"
perceive("ply_face_count_0xffffffff", write("ply/face_uint_huge.ply",
         ply(small, extra=FACE % "uint", tail=struct.pack("<Iiii", 0xFFFFFFFF, 0, 1, 2))))
perceive("ply_face_count_negative", write("ply/face_neg.ply",
         ply(small, extra=FACE % "char", tail=struct.pack("<biii", -1, 0, 1, 2))))
perceive("ply_face_index_negative", write("ply/face_idx_neg.ply",
         ply(small, extra=FACE % "uchar", tail=struct.pack("<Biii", 3, 0, 1, -5))))
perceive("ply_face_4e9_no_data", write("ply/face_4e9.ply", ply(small, extra="element face 4000000000\n"
                                                               "property list uchar int vertex_indices\n")))
perceive("ply_junk_element_9e18", write("ply/junk_huge.ply", ply(small, extra="element junk 9000000000000000000\n"
                                                                "property uchar a\n")))
perceive("ply_no_end_header", write("ply/no_end.ply", ply(small).replace(b"end_header\n", b"")))
perceive("ply_format_unknown", write("ply/format_bad.ply", ply(small).replace(b"binary_little_endian", b"binary_middle_endian")))
perceive("ply_binary_bytes_in_header", write("ply/bytes_in_header.ply",
         ply(small, extra="\xff\xfe\x01\x1b[31m junk\n".encode("latin1").decode("latin1")).replace(b"\xc3\xbf\xc3\xbe", b"\xff\xfe")))
perceive("ply_random_bytes", write("ply/random.ply", b"ply\n" + bytes(rng.randrange(256) for _ in range(3000))))
perceive("ply_utf8_bom", write("ply/bom.ply", b"\xef\xbb\xbf" + ply(small)))
perceive("ply_empty", write("ply/empty.ply", b""))
perceive("ply_vertex_no_props", write("ply/no_props.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n"))
full = ply(small)
hl = full.index(b"end_header\n") + 11
for o in [0, 3, hl - 1, hl, hl + 1, hl + 17, len(full) // 2, len(full) - 1]:
    perceive("ply_truncated_at_%d" % o, write("ply/trunc_%d.ply" % o, full[:o]))
os.makedirs(path("ply/dir.ply"), exist_ok=True)
perceive("ply_directory", path("ply/dir.ply"))
perceive("ply_missing", path("ply/none.ply"))

# ---------------------------------------------------------------- coordinates
far = [((3e38, 3e38, 3e38) + v[3:]) if k % 100 == 0 else v for k, v in enumerate(V)]
descriptor("descriptor_1e38_outliers_ok", write("val/far.ply", ply(far)), rc=(0,))
nan = [((float("nan"),) + v[1:]) for v in small]
descriptor("descriptor_all_nan", write("val/all_nan.ply", ply(nan)))
big = [((v[0] + 1.0) * 2e6,) + v[1:] for v in small]  # every x beyond 1e6 m (x >= 2e6)
perceive("perceive_all_beyond_1e6m", write("val/all_far.ply", ply(big)))


# ---------------------------------------------------------------- PCD
def pcd_header(n, data, fields="x y z rgb label", size="4 4 4 4 4", typ="F F F U U", count="1 1 1 1 1",
               width=None, height=1, points=None):
    return ("# .PCD v0.7\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %s\nHEIGHT %s\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %s\nDATA %s\n" % (fields, size, typ, count, n if width is None else width,
                                                              height, n if points is None else points, data)).encode()


def rgb(v):
    return (v[3] << 16) | (v[4] << 8) | v[5]


def pcd_binary(verts, **kw):
    return pcd_header(len(verts), "binary", **kw) + b"".join(struct.pack("<fffII", *v[:3], rgb(v), v[6]) for v in verts)


def pcd_ascii(verts, **kw):
    return pcd_header(len(verts), "ascii", **kw) + "".join(
        "%.6g %.6g %.6g %d %d\n" % (v[0], v[1], v[2], rgb(v), v[6]) for v in verts).encode()


def lzf_literal(data):
    """A valid LZF stream made of literal runs only (at most 32 bytes each)."""
    out = bytearray()
    for k in range(0, len(data), 32):
        chunk = data[k:k + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_compressed(verts, height=1, width=None, csize=None, usize=None, fields_order=None):
    n = len(verts)
    cols = [b"".join(struct.pack("<f", v[0]) for v in verts), b"".join(struct.pack("<f", v[1]) for v in verts),
            b"".join(struct.pack("<f", v[2]) for v in verts), b"".join(struct.pack("<I", rgb(v)) for v in verts)]
    names = ["x", "y", "z", "rgb"]
    order = fields_order or [0, 1, 2, 3]
    soa = b"".join(cols[i] for i in order)
    comp = lzf_literal(soa)
    h = pcd_header(n, "binary_compressed", fields=" ".join(names[i] for i in order), size="4 4 4 4",
                   typ=" ".join("U" if i == 3 else "F" for i in order), count="1 1 1 1",
                   width=(n // height if width is None else width), height=height, points=n // height * height
                   if width is None else width * height)
    return h + struct.pack("<II", len(comp) if csize is None else csize, len(soa) if usize is None else usize) + comp


pv = V[:300]
descriptor("pcd_compressed_valid_ok", write("pcd/c_good.pcd", pcd_compressed(pv)), rc=(0,))
descriptor("pcd_compressed_permuted_fields_ok", write("pcd/c_permuted.pcd", pcd_compressed(pv, fields_order=[3, 0, 2, 1])),
           rc=(0,))
descriptor("pcd_ascii_valid_ok", write("pcd/a_good.pcd", pcd_ascii(pv)), rc=(0,))
descriptor("pcd_binary_valid_ok", write("pcd/b_good.pcd", pcd_binary(pv)), rc=(0,))
cgood = pcd_compressed(pv)
chl = cgood.index(b"DATA binary_compressed\n") + len(b"DATA binary_compressed\n")
for k in [1, 2, 8, 18]:
    descriptor("pcd_compressed_cut_%d" % k, write("pcd/c_cut_%d.pcd" % k, cgood[:-k]))
descriptor("pcd_compressed_usize_0", write("pcd/c_usize0.pcd", pcd_compressed(pv, usize=0)))
descriptor("pcd_compressed_usize_huge", write("pcd/c_usize_huge.pcd", pcd_compressed(pv, usize=0xFFFFFFF0)))
descriptor("pcd_compressed_csize_huge", write("pcd/c_csize_huge.pcd", pcd_compressed(pv, csize=0xFFFFFFF0)))
descriptor("pcd_compressed_csize_0", write("pcd/c_csize0.pcd", pcd_compressed(pv, csize=0)))
descriptor("pcd_compressed_height_halved", write("pcd/c_height_half.pcd",
           cgood.replace(b"HEIGHT 1\n", b"HEIGHT 1\n").replace(b"WIDTH 300", b"WIDTH 150").replace(b"POINTS 300", b"POINTS 150")))
# A header whose WIDTH agrees with a 4 GB uncompressed size, over a 100-byte payload: found
# by decoding without writing before anything is allocated.
lie_n = 0xFFFFFFF0 // 16
descriptor("pcd_compressed_usize_4gb_consistent_header", write("pcd/c_usize_lie.pcd",
           pcd_compressed(pv[:1], width=lie_n, csize=100, usize=lie_n * 16).split(b"DATA binary_compressed\n")[0] +
           b"DATA binary_compressed\n" + struct.pack("<II", 100, lie_n * 16) + b"\x1f" + b"\0" * 99))
descriptor("pcd_compressed_zero_padding_ok", write("pcd/c_padded.pcd", cgood + b"\0" * 4000), rc=(0,))
descriptor("pcd_compressed_trailing_junk", write("pcd/c_junk.pcd", cgood + b"\0" * 10 + b"junk"))
descriptor("pcd_compressed_bad_backref", write("pcd/c_backref.pcd", cgood[:chl + 8] + b"\xe0\xff\xff" + cgood[chl + 11:]))
descriptor("pcd_binary_width_2e31", write("pcd/b_width_huge.pcd", pcd_binary(pv, width=2 ** 31, points=2 ** 31)))
descriptor("pcd_binary_width_height_overflow", write("pcd/b_wh_overflow.pcd",
           pcd_binary(pv, width=2 ** 20, height=2 ** 20, points=2 ** 40)))
descriptor("pcd_binary_points_disagree", write("pcd/b_points.pcd", pcd_binary(pv, points=100)))
descriptor("pcd_binary_truncated", write("pcd/b_trunc.pcd", pcd_binary(pv)[:-7]))
descriptor("pcd_binary_trailing", write("pcd/b_trailing.pcd", pcd_binary(pv) + b"\0" * 20))
descriptor("pcd_ascii_short_last_row", write("pcd/a_short.pcd", pcd_ascii(pv).rstrip(b"\n").rsplit(b" ", 2)[0] + b"\n"))
descriptor("pcd_ascii_junk_token", write("pcd/a_junk.pcd", pcd_ascii(pv).replace(b"\n0", b"\nfoo", 1)))
descriptor("pcd_ascii_width_4e8", write("pcd/a_width.pcd", pcd_ascii(pv, width=400000000, points=400000000)))
descriptor("pcd_count_zero", write("pcd/count0.pcd", pcd_binary(pv, count="0 1 1 1 1")))
descriptor("pcd_count_huge", write("pcd/count_huge.pcd", pcd_binary(pv, count="1 1 1 1 100000000")))
descriptor("pcd_size_type_mismatch", write("pcd/size_type.pcd", pcd_binary(pv, size="2 4 4 4 4")))
descriptor("pcd_type_I_size_8", write("pcd/i8.pcd", pcd_binary(pv, size="4 4 4 4 8", typ="F F F U I")))
descriptor("pcd_data_unknown", write("pcd/data_zstd.pcd", pcd_binary(pv).replace(b"DATA binary", b"DATA binary_zstd")))
descriptor("pcd_no_x", write("pcd/no_x.pcd", pcd_ascii(pv, fields="q y z rgb label")))
descriptor("pcd_hash_only", write("pcd/hash.pcd", b"#"))
descriptor("pcd_version_only", write("pcd/version.pcd", b"VERSION 0.7"))
for k in [1, 5, 10]:
    descriptor("pcd_first_%d_bytes" % k, write("pcd/first_%d.pcd" % k, cgood[:k]))
descriptor("pcd_ply_content", write("pcd/ply_in.pcd", ply(small)))
descriptor("pcd_random_bytes", write("pcd/random.pcd", bytes(rng.randrange(256) for _ in range(3000))))
descriptor("pcd_empty", write("pcd/empty.pcd", b""))
os.makedirs(path("pcd/dir.pcd"), exist_ok=True)
descriptor("pcd_directory", path("pcd/dir.pcd"))

# ---------------------------------------------------------------- options
for s in ["segmentation.attempts=2000000000", "plane.max_planes=-2147483649", "plane.max_planes=2.7",
          "segmentation.clusters=1e20", "normals.radius=nan", "normals.radius=1e999", "normals.radius=abc",
          "region.dilation_size_px=100000", "projection.pixel_size=1e-5", "bogus.key=1", "normals=3", "=3",
          "plane.up=[1,2,3,4]"]:
    case("set_" + s, ["perceive", good, "-o", "{dir}/out/set", "-q", "--up", "0,0,1", "--set", s], None, (1, 2))
for name, text in [("dotted_key", '{"normals.radius": -5}'), ("unknown_key", '{"normals": {"radiuss": 0.02}}'),
                   ("inf_radius", '{"wild": {"radius": 1e999}}'), ("negative_radius", '{"normals": {"radius": -0.02}}'),
                   ("int_float", '{"plane": {"max_planes": 2.7}}'), ("not_json", "{"),
                   ("threads_negative", '{"threads": -3}')]:
    p = write("cfg/%s.json" % name, text)
    case("config_" + name, ["perceive", good, "-o", "{dir}/out/cfg", "-q", "--config", p], p)
os.makedirs(path("cfg/dir.json"), exist_ok=True)
case("config_directory", ["perceive", good, "-o", "{dir}/out/cfg", "-q", "--config", path("cfg/dir.json")],
     path("cfg/dir.json"))
for name, text in [("fifteen", " ".join(["1"] * 15)), ("trailing_junk", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 foo"),
                   ("strings", '[["1","0","0","0"],[0,1,0,0],[0,0,1,0],[0,0,0,1]]'), ("scaled", "[[2,0,0,0],[0,2,0,0],[0,0,2,0],[0,0,0,1]]")]:
    p = write("robot/%s.txt" % name, text)
    case("robot_" + name, ["perceive", good, "-o", "{dir}/out/robot", "-q", "--up", "0,0,1", "--robot-from-scan", p], p)
# 1e308,1e308,0: finite numbers whose length overflows (normalized to 0 0 0; issue 27 fuzz).
for up in ["1,2,3,4", "1,2", "nan,0,1", "1e999,0,0", "0,0,0", "a,b,c", "1,2,3x", "1e308,1e308,0"]:
    case("up_" + up, ["perceive", good, "-o", "{dir}/out/up", "-q", "--up", up], None, (1, 2))
case("threads_100000_ok", ["descriptor", good, "--out", "{dir}/out/t.f32", "--threads", "100000"], None, (0,))
case("threads_overflow", ["perceive", good, "-o", "{dir}/out/t", "--threads", "99999999999"], None, (2,))
case("bench_dense_4e9", ["bench", "--dense", "4000000000"], None, (2,))
os.makedirs(path("eval_ds"), exist_ok=True)
write("eval_ds/s.ply", ply(V))
case("eval_label_field_x", ["eval", path("eval_ds"), "-o", "{dir}/out/eval_x", "-q", "--no-tune", "--no-figures",
                            "--descriptors", "height", "--label-field", "x"], None, (2,))
case("eval_label_field_empty", ["eval", path("eval_ds"), "-o", "{dir}/out/eval_x", "-q", "--no-tune", "--no-figures",
                                "--descriptors", "height", "--label-field", ""], None, (2,))
# Issue 27 (fuzz dataset.json `up_huge`): an up axis whose length overflows is refused where it is
# read, naming dataset.json, on one line (it was normalized to 0 0 0 and the scan's run failed later
# with "plane.up = 0 0 0 is invalid", naming no file, on two lines).
os.makedirs(path("eval_up_huge"), exist_ok=True)
write("eval_up_huge/s.ply", ply(V))
write("eval_up_huge/dataset.json", json.dumps({"up_axis": [1e308, 1e308, 0]}))
case("eval_dataset_json_up_length_overflows", ["eval", path("eval_up_huge"), "-o", "{dir}/out/eval_uh", "-q", "--no-tune",
                                               "--no-figures", "--descriptors", "height"], path("eval_up_huge/dataset.json"))
case("render_range_nan", ["render", good, "--figure", "wild3d", "-o", "{dir}/out/r.png", "--range", "nan,nan", "-q"],
     None, (1, 2))
case("render_size_overflow", ["render", good, "--figure", "scene", "-o", "{dir}/out/r.png", "--size", "99999999999x2"],
     None, (1, 2))
case("render_size_trailing", ["render", good, "--figure", "scene", "-o", "{dir}/out/r.png", "--size", "100x100px"],
     None, (1, 2))
# A bad -o is found before the renderer is opened (it used to cost ~350 MB and a render).
case("render_output_extension", ["render", good, "--figure", "scene", "-o", path("out/r.xyz"), "-q"], path("out/r.xyz"))
case("render_output_folder_missing", ["render", good, "--figure", "scene", "-o", path("out/none/r.png"), "-q"],
     path("out/none/r.png"))
# Figure options, figure names and chart data are checked before the renderer module is opened
# (VTK + OSMesa: ~240 MB peak and ~1.1 s when it is; ~48 MB without): a 100 MB ceiling.
NO_RENDERER_MB = 100
for name, a in [("figure_unknown", ["--figure", "bogus"]), ("size_10x10", ["--figure", "scene", "--size", "10x10"]),
                ("range_reversed", ["--figure", "wild3d", "--range", "1,0"]),
                ("range_equal", ["--figure", "wild3d", "--range", "0.5,0.5"]),
                ("point_size_100", ["--figure", "scene", "--point-size", "100"]),
                ("point_size_nan", ["--figure", "scene", "--point-size", "nan"])]:
    case("render_" + name, ["render", good, "-o", "{dir}/out/r.png", "-q"] + a, None,
         (2,) if name == "figure_unknown" else (1, 2), NO_RENDERER_MB)
for name, text, fig in [("no_series", '{"series": []}', "wrinkleness"), ("empty_trial", '{"trials": [[]]}', "wrinkleness"),
                        ("bars_lengths", '{"categories": ["a"], "series": [{"name": "s", "values": [1, 2]}]}', "bars"),
                        ("bars_no_categories", '{"series": [{"name": "s", "values": [1]}]}', "bars")]:
    p = write("chart/%s.json" % name, text)
    case("render_chart_" + name, ["render", p, "--figure", fig, "-o", "{dir}/out/r.png", "-q"], p, (1,), NO_RENDERER_MB)
case("eval_figures_unknown", ["eval", path("eval_ds"), "-o", "{dir}/out/eval_f", "-q", "--no-tune", "--descriptors",
                              "height", "--figures", "labels,bogus"], None, (2,), NO_RENDERER_MB)
case("perceive_figures_unknown", ["perceive", good, "-o", "{dir}/out/pf", "-q", "--up", "0,0,1", "--figures", "scene,bogus"],
     None, (2,), NO_RENDERER_MB)
case("perceive_figures_labels", ["perceive", good, "-o", "{dir}/out/pf", "-q", "--up", "0,0,1", "--figures", "labels"],
     None, (2,), NO_RENDERER_MB)
case("descriptor_viewpoint_4", ["descriptor", good, "--out", "{dir}/out/v.f32", "--viewpoint", "1,2,3,4"], None, (1, 2))
case("descriptor_radius_nan", ["descriptor", good, "--out", "{dir}/out/v.f32", "--wild-radius", "nan"], None, (1, 2))
for a in [["--max-piece-length", "0"], ["--max-piece-length", "-1"], ["--max-piece-length", "nan"],
          ["--index", "2000000000"], ["--index", "-1"], ["--reach-centre", "nan", "nan"]]:
    case("iron_" + "_".join(a).strip("-"), ["iron", "-o", "{dir}/out/iron", "-q"] + a, None, (1, 2))


# ---------------------------------------------------------------- arm logs (read errors only)
def run_line(r, version=2):
    return json.dumps({"type": "run", "version": version, "run": r, "iteration": 0, "control_period": 0.02,
                       "arm_model": {}, "controller": {}, "path_robot": [[0.3, -0.3, 0.0], [0.35, -0.3, 0.0]]})


def step_line(r, k):
    return json.dumps({"type": "step", "run": r, "step": k, "t": 0.02 * k, "phase": "approach", "q": [0.0] * 6,
                       "wrench": [0.0] * 6, "command": {"mode": "none", "value": [0.0] * 6}})


def log(runs=2, steps=3, footer=True, edit=None):
    lines = []
    for r in range(runs):
        lines.append(run_line(r))
        lines += [step_line(r, k) for k in range(steps)]
    if footer:
        lines.append(json.dumps({"type": "end", "runs": runs, "steps": runs * steps}))
    if edit:
        lines = edit(lines)
    return "\n".join(lines) + "\n"


def arm(name, text):
    p = write("arm/%s.jsonl" % name, text)
    case("armlog_" + name, ["iron", "--arm", "recorded:" + p], p)


arm("last_run_removed", log(edit=lambda ls: ls[:4] + ls[-1:]))
arm("no_end_line", log(footer=False))
arm("cut_mid_line", log()[:-30])
arm("step_5_5", log(edit=lambda ls: ls[:2] + [ls[2].replace('"step": 1', '"step": 1.5')] + ls[3:]))
arm("step_1e300", log(edit=lambda ls: ls[:2] + [ls[2].replace('"step": 1', '"step": 1e300')] + ls[3:]))
arm("data_after_end", log(edit=lambda ls: ls + [step_line(1, 3)]))
arm("nul_bytes", log().replace("\n", "\n\0\0\n", 1))
arm("version_9", log().replace('"version": 2', '"version": 9'))
os.makedirs(path("arm/dir.jsonl"), exist_ok=True)
case("armlog_directory", ["iron", "--arm", "recorded:" + path("arm/dir.jsonl")], path("arm/dir.jsonl"))

# ---------------------------------------------------------------- depth frames and images (issue 27)
# A 64 x 48 16-bit depth frame (a tilted plane, mm), its intrinsics, and bad variants: PNGs
# whose header lies about the size (checked before allocating: IMAGE_MB is the ceiling),
# truncated/corrupt PNGs (one line, no "libpng error:" line first), intrinsics that turn every
# point non-finite, a ragged colour matrix, directories where files are expected.
import zlib

IMAGE_MB = 200  # a refused 40000 x 40000 claim must not allocate (the image module itself ~50 MB)


def png_chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)


def png(wd, ht, rows, bitdepth=16, ctype=0, claim=None):
    cw, ch = claim or (wd, ht)
    ihdr = struct.pack(">IIBBBBB", cw, ch, bitdepth, ctype, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", zlib.compress(b"".join(b"\0" + r for r in rows)))
            + png_chunk(b"IEND", b""))


FW, FH = 64, 48
depth_rows = [b"".join(struct.pack(">H", 800 + 2 * y + (40 if 20 <= x < 40 and 15 <= y < 30 else 0)) for x in range(FW)) for y in range(FH)]
DEPTH = png(FW, FH, depth_rows)
K = {"fx": 60.0, "fy": 60.0, "cx": 31.5, "cy": 23.5, "width": FW, "height": FH, "depth_scale": 0.001}


def frame(name, depth=DEPTH, k=K, color=None, extra=None):
    d = "frames/" + name
    write(d + "/f.depth.png", depth)
    if k is not None:
        write(d + "/f.intrinsics.json", k if isinstance(k, (str, bytes)) else json.dumps(k))
    if color is not None:
        write(d + "/f.color.png", color)
    for fn, data in (extra or {}).items():
        write(d + "/" + fn, data)
    return path(d + "/f.depth.png")


def perceive_frame(name, named, rc=(1,), extra=(), max_mb=IMAGE_MB, **kw):
    p = frame(name, **kw)
    case("frame_" + name, ["perceive", p, "-o", "{dir}/out/frame_" + name, "-q", "--no-images"] + list(extra),
         path("frames/%s/%s" % (name, named)), rc, max_mb)


perceive_frame("valid", "f.depth.png", rc=(0, 4))
perceive_frame("png_truncated_half", "f.depth.png", depth=DEPTH[:len(DEPTH) // 2])
perceive_frame("png_truncated_ihdr_only", "f.depth.png", depth=DEPTH[:33])
perceive_frame("png_corrupt_idat", "f.depth.png", depth=DEPTH[:45] + b"\xff" * 16 + DEPTH[61:])
perceive_frame("header_claims_40000x40000", "f.depth.png", depth=png(FW, FH, depth_rows[:1], claim=(40000, 40000)))
perceive_frame("header_claims_20000x20000_intrinsics_agree", "f.depth.png",
               depth=png(FW, FH, depth_rows[:1], claim=(20000, 20000)), k=dict(K, width=20000, height=20000, cx=9999.5, cy=9999.5))
perceive_frame("header_claims_800x600_in_100_bytes", "f.depth.png", depth=png(FW, FH, depth_rows[:1], claim=(800, 600)),
               k=dict(K, width=800, height=600, cx=399.5, cy=299.5))
perceive_frame("depth_8bit", "f.depth.png", depth=png(FW, FH, [bytes(FW)] * FH, 8, 0))
perceive_frame("color_header_claims_20000x20000", "f.color.png", color=png(FW, FH, [bytes(3 * FW)], 8, 2, claim=(20000, 20000)))
perceive_frame("color_gif_named_png", "f.color.png", color=b"GIF89a nonsense")
perceive_frame("color_truncated", "f.color.png", color=png(FW, FH, [bytes(3 * FW)] * FH, 8, 2)[:60])
perceive_frame("color_grey_alpha", "f.depth.png", rc=(0, 4), color=png(FW, FH, [b"\x80\xff" * FW] * FH, 8, 4))
for key, value in [("cx", 1e308), ("fx", 1e-300), ("depth_scale", 1e300), ("cx", -1e6), ("fy", 1e300)]:
    perceive_frame("intrinsics_%s_%g" % (key, value), "f.intrinsics.json", k=dict(K, **{key: value}))
perceive_frame("intrinsics_inf_1e999", "f.intrinsics.json", k=json.dumps(K).replace("60.0", "1e999", 1))
ident = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
same_cam = {k: K[k] for k in ("fx", "fy", "cx", "cy", "width", "height")}
perceive_frame("intrinsics_color_from_depth_ragged", "f.intrinsics.json", color=png(FW, FH, [bytes(3 * FW)] * FH, 8, 2),
               k=dict(K, color=dict(same_cam, color_from_depth=[[1, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])))
os.makedirs(path("frames/intrinsics_is_directory/f.intrinsics.json"), exist_ok=True)
perceive_frame("intrinsics_is_directory", "f.intrinsics.json", k=None)
perceive_frame("flag_depth_scale_1e300", "f.depth.png", extra=["--depth-scale", "1e300"])
p = frame("flag_depth_scale_nan_dataset_json", extra={"dataset.json": json.dumps({"description": "frames"})})
case("frame_flag_depth_scale_nan_dataset_json", ["perceive", p, "-o", "{dir}/out/fnan", "-q", "--depth-scale", "nan"], None, (2,))
p = frame("dataset_json_depth_scale_negative", extra={"dataset.json": json.dumps({"depth_scale": -1})})
case("frame_dataset_json_depth_scale_negative", ["perceive", p, "-o", "{dir}/out/fdsn", "-q"],
     path("frames/dataset_json_depth_scale_negative/dataset.json"))
os.makedirs(path("frames/cam_dir.json"), exist_ok=True)
case("frame_flag_intrinsics_is_directory", ["perceive", frame("flag_intrinsics_dir", k=None), "-o", "{dir}/out/fkd", "-q",
                                            "--intrinsics", path("frames/cam_dir.json")], path("frames/cam_dir.json"))

# TIFF depth frames are read by ironkit_io through libtiff (tiff_read.h), checked before
# allocating like PNG: through OpenImageIO's module a valid 64x48 TIFF frame peaked at ~170 MB,
# over the corpus bound of 2 x file + 128 MB (fuzz frames valid_tif_le 192 MB, depth_tiff_truncated
# 172 MB); and no decoder line on stderr.
def tiff(wd, ht, samples, bits=16, sample_format=1, claim=None):
    """A little-endian, uncompressed, one-strip, one-channel TIFF of `samples` (bytes as stored)."""
    cw, ch = claim or (wd, ht)
    tags = [(256, 4, cw), (257, 4, ch), (258, 3, bits), (259, 3, 1), (262, 3, 1), (273, 4, 8), (277, 3, 1),
            (278, 4, ch), (279, 4, len(samples)), (339, 3, sample_format)]
    pad = len(samples) & 1
    ifd = struct.pack("<H", len(tags)) + b"".join(
        struct.pack("<HHIHH", t, k, 1, v, 0) if k == 3 else struct.pack("<HHII", t, k, 1, v) for t, k, v in tags)
    return b"II*\0" + struct.pack("<I", 8 + len(samples) + pad) + samples + b"\0" * pad + ifd + struct.pack("<I", 0)


DEPTH_LE = b"".join(struct.pack("<H", struct.unpack(">H", r[i:i + 2])[0]) for r in depth_rows for i in range(0, len(r), 2))
for name, data, rc in [("valid", tiff(FW, FH, DEPTH_LE), (0, 4)),
                       ("truncated", tiff(FW, FH, DEPTH_LE)[:len(DEPTH_LE) // 2], (1,)),
                       ("header_claims_40000x40000", tiff(FW, FH, DEPTH_LE, claim=(40000, 40000)), (1,)),
                       ("float32", tiff(FW, FH, struct.pack("<%df" % (FW * FH), *([0.8] * (FW * FH))), 32, 3), (1,)),
                       ("not_a_tiff", b"II*\0garbage", (1,))]:
    d = "frames/tiff_" + name
    write(d + "/f.depth.tif", data)
    write(d + "/f.intrinsics.json", json.dumps(K))
    case("frame_tiff_" + name, ["perceive", path(d + "/f.depth.tif"), "-o", "{dir}/out/frame_tiff_" + name, "-q",
                                "--no-images"], path(d + "/f.depth.tif"), rc, IMAGE_MB)

with open(path("cases.json"), "w") as f:
    json.dump(CASES, f, indent=1)
print("%d cases in %s" % (len(CASES), OUT))
