#!/usr/bin/env python3
"""Scaling of normals + WiLD (issue 25): `ironkit bench` on generated wavy sheets over point
counts and radii, ironkit's fast path against the PCL way (--reference) and, where Debian's
python3-open3d is installed, Open3D's estimate_normals on the same points. Writes
OUT/scaling.json and OUT/scaling_chart.json, and draws OUT/scaling.png with `ironkit render`.

  /usr/bin/python3 scripts/bench_scaling.py --ironkit build/src/cli/ironkit --out reports/bench

Open3D is used for benchmarking only (never a dependency of ironkit)."""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

KINFU = 2.2e5   # points per m^2: ~620 neighbours within 3 cm, as the KinectFusion-like scan
DENSE = 1e6 / 0.47  # the issue-6 dense scene: ~6000 neighbours within 3 cm


def bench(ironkit, points, density, radius, threads, reference, save=None):
    cmd = [ironkit, "bench", "--dense", str(points), "--density", str(density),
           "--normal-radius", str(radius), "--wild-radius", str(radius),
           "--threads", str(threads), "--json"]
    if reference:
        cmd.append("--reference")
    if save:
        cmd += ["--save", save]
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def open3d_normals(ply, radius, threads):
    """Seconds of Open3D's estimate_normals (radius search) in a child with OMP threads."""
    code = ("import sys, time, open3d as o3d\n"
            "pc = o3d.io.read_point_cloud(sys.argv[1])\n"
            "t = time.perf_counter()\n"
            "pc.estimate_normals(o3d.geometry.KDTreeSearchParamRadius(float(sys.argv[2])))\n"
            "print(time.perf_counter() - t)\n")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run(["/usr/bin/python3", "-c", code, ply, str(radius)], check=True,
                         capture_output=True, text=True, env=env).stdout
    return float(out.strip().splitlines()[-1])


def have_open3d():
    return subprocess.run(["/usr/bin/python3", "-c", "import open3d"],
                          capture_output=True).returncode == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ironkit", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sizes", default="100000,300000,1000000,3000000,10000000")
    ap.add_argument("--radii", default="0.01,0.02,0.03,0.04")
    ap.add_argument("--radius-points", type=int, default=200000,
                    help="points of the sheets of the radius sweep (the PCL way runs there)")
    ap.add_argument("--pcl-max-points", type=int, default=1000000,
                    help="size sweep: the PCL way only up to this many points (it is 20-40x slower than "
                         "the fast path); above, it is not run (said in the JSON and the plot)")
    ap.add_argument("--keep-radius-sweep", metavar="SCALING_JSON",
                    help="take the radius sweep's runs from this earlier scaling.json instead of "
                         "running them again (each run keeps the machine line it was measured with)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    runs = []
    o3d = have_open3d()
    tmp = tempfile.mkdtemp(prefix="ironkit_scaling_")
    # Sizes at the KinectFusion density, the paper's radius (2 cm for both): the fast path, and
    # the PCL way up to --pcl-max-points.
    for n in [int(s) for s in args.sizes.split(",")]:
        cmd_r = 0.02
        j = bench(args.ironkit, n, KINFU, cmd_r, args.threads, reference=n <= args.pcl_max_points)
        runs.append({"sweep": "size", "density": KINFU, "radius": cmd_r, "result": j,
                     "machine": machine_line()})
    if args.keep_radius_sweep:
        with open(args.keep_radius_sweep) as f:
            earlier = json.load(f)
        for run in earlier["runs"]:
            if run["sweep"].startswith("radius"):
                run.setdefault("machine", earlier["machine"])
                runs.append(run)
    # Radii at both densities, with the PCL way (and Open3D) where it finishes in minutes.
    for density, name in ((KINFU, "kinfu"), (DENSE, "dense")) if not args.keep_radius_sweep else ():
        for r in [float(s) for s in args.radii.split(",")]:
            # The PCL way at the dense scene's density above 2 cm takes many minutes per run.
            reference = density == KINFU or r <= 0.02
            ply = os.path.join(tmp, f"{name}_{r}.ply") if o3d else None
            j = bench(args.ironkit, args.radius_points, density, r, args.threads, reference, ply)
            run = {"sweep": "radius_" + name, "density": density, "radius": r, "result": j,
                   "machine": machine_line()}
            if o3d:
                run["open3d_normals_s"] = open3d_normals(ply, r, args.threads)
                os.remove(ply)
            runs.append(run)
    pcl_note = (f"size sweep: the PCL way was run up to {args.pcl_max_points:,} points only and "
                "not above (not extrapolated): at 20-40x the fast path's time it would take 5-20 minutes "
                "per size on 2 cores")
    with open(os.path.join(args.out, "scaling.json"), "w") as f:
        json.dump({"threads": args.threads, "machine": machine_line(), "open3d": o3d,
                   "pcl_way_sizes": pcl_note, "runs": runs}, f, indent=1)

    # Chart: log10 microseconds per point against log10 neighbours per ball.
    series = {}

    def add(name, k, seconds, n):
        if k > 0 and seconds > 0:
            s = series.setdefault(name, {"name": name, "x": [], "y": []})
            s["x"].append(round(math.log10(k), 4))
            s["y"].append(round(math.log10(seconds / n * 1e6), 4))

    for run in runs:
        if not run["sweep"].startswith("radius"):
            continue
        j, n = run["result"], run["result"]["points"]
        tag = " (dense)" if run["sweep"].endswith("dense") else ""
        add("ironkit normals" + tag, j["mean_normal_neighbors"], j["fast"]["normals_s"], n)
        add("ironkit WiLD" + tag, j["mean_wild_neighbors"], j["fast"]["wild_s"], n)
        if "pcl" in j:
            add("PCL way normals" + tag, j["mean_normal_neighbors"], j["pcl"]["normals_s"], n)
            add("PCL way WiLD" + tag, j["mean_wild_neighbors"], j["pcl"]["wild_s"], n)
        if "open3d_normals_s" in run:
            add("Open3D normals" + tag, j["mean_normal_neighbors"], run["open3d_normals_s"], n)
    chart = {"title": f"time per point vs neighbours per ball ({args.threads} threads)",
             "x_label": "log10 neighbours per ball", "y_label": "log10 microseconds per point",
             "series": list(series.values())}
    draw(args.ironkit, chart, os.path.join(args.out, "scaling_chart.json"), os.path.join(args.out, "scaling.png"))

    # Chart: log10 microseconds per point against log10 points (the size sweep).
    series = {}
    for run in runs:
        if run["sweep"] != "size":
            continue
        j, n = run["result"], run["result"]["points"]
        add("ironkit normals", n, j["fast"]["normals_s"], n)
        add("ironkit WiLD", n, j["fast"]["wild_s"], n)
        if "pcl" in j:
            add("PCL way normals", n, j["pcl"]["normals_s"], n)
            add("PCL way WiLD", n, j["pcl"]["wild_s"], n)
    chart = {"title": f"time per point vs points (2 cm; PCL way up to {args.pcl_max_points:,} only)",
             "x_label": "log10 points", "y_label": "log10 microseconds per point",
             "series": list(series.values())}
    draw(args.ironkit, chart, os.path.join(args.out, "scaling_size_chart.json"),
         os.path.join(args.out, "scaling_size.png"))


def machine_line():
    return {"uname": " ".join(os.uname()), "cpus": os.cpu_count(), "load": os.getloadavg(),
            "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime())}


def draw(ironkit, chart, chart_path, png):
    with open(chart_path, "w") as f:
        json.dump(chart, f, indent=1)
    subprocess.run([ironkit, "render", chart_path, "--figure", "wrinkleness", "-o", png], check=True)


if __name__ == "__main__":
    main()
