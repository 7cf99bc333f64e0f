#!/usr/bin/python3
"""Integration + meshing time of `ironkit fuse` against Debian's Open3D (python3-open3d 0.16,
ScalableTSDFVolume integrate + extract_triangle_mesh) on the same TUM-style sequence, the same
poses (groundtruth.txt), voxel, truncation, depth range and thread count.

    bench/fuse_vs_open3d.py SEQ [--ironkit build/ironkit] [--voxel 0.004] [--threads 2] [--json OUT]
    bench/fuse_vs_open3d.py SEQ --only-open3d   # Open3D alone (read, integrate, mesh, write), to
                                                # time as a whole process against `ironkit fuse`

Open3D is a benchmark-only comparison, never a dependency of ironkit: without it the script
says so and exits 77 (skipped). Frames are read before timing for Open3D; ironkit reports its
frame loading separately, so both figures are integration + meshing only.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time


def read_list(path):
    out = []
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].split()
            if line:
                out.append(line)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequence")
    ap.add_argument("--ironkit", default=os.path.join(os.path.dirname(__file__), "..", "build", "ironkit"))
    ap.add_argument("--voxel", type=float, default=0.004)
    ap.add_argument("--truncation", type=float, default=0.03)
    ap.add_argument("--max-depth", type=float, default=3.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", default="", help="also write the figures to this JSON file")
    ap.add_argument("--only-open3d", action="store_true", help="run Open3D alone and write its mesh (--output)")
    ap.add_argument("--output", default="", help="with --only-open3d: the mesh to write (PLY)")
    args = ap.parse_args()
    os.environ["OMP_NUM_THREADS"] = str(args.threads)
    try:
        import numpy as np
        import open3d as o3d
    except ImportError as e:
        print(f"skipped: open3d is not installed ({e}); apt-get install python3-open3d for this benchmark only")
        return 77
    import json

    seq = args.sequence
    with open(os.path.join(seq, "intrinsics.json")) as f:
        k = json.load(f)
    frames = read_list(os.path.join(seq, "associations.txt"))
    gt = {float(r[0]): [float(x) for x in r[1:]] for r in read_list(os.path.join(seq, "groundtruth.txt"))}

    if not args.only_open3d:
        # ironkit (its own timings: integrate and mesh, frame loading apart)
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "mesh.ply")
            t0 = time.time()
            r = subprocess.run([args.ironkit, "fuse", seq, "-o", out, "--poses", "groundtruth", "--voxel", str(args.voxel),
                                "--truncation", str(args.truncation), "--max-depth", str(args.max_depth),
                                "--threads", str(args.threads)], capture_output=True, text=True)
            wall = time.time() - t0
            if r.returncode != 0:
                print(r.stdout, r.stderr, file=sys.stderr)
                return 1
            m = re.search(r"(\d+) vertices, (\d+) triangles.*integrate ([\d.]+) s, mesh ([\d.]+) s; peak memory (\d+) MiB", r.stdout)
            ik_vertices, ik_triangles = int(m.group(1)), int(m.group(2))
            ik_integrate, ik_mesh, ik_peak = float(m.group(3)), float(m.group(4)), int(m.group(5))

    # Open3D, frames read first
    intr = o3d.camera.PinholeCameraIntrinsic(k["width"], k["height"], k["fx"], k["fy"], k["cx"], k["cy"])
    images = []
    for row in frames:
        t_rgb, rgb, t_depth, depth = float(row[0]), row[1], float(row[2]), row[3]
        color = o3d.io.read_image(os.path.join(seq, rgb))
        dimg = o3d.io.read_image(os.path.join(seq, depth))
        rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(
            color, dimg, depth_scale=1.0 / k["depth_scale"], depth_trunc=args.max_depth, convert_rgb_to_intensity=False)
        p = min(gt, key=lambda t: abs(t - t_depth))
        tx, ty, tz, qx, qy, qz, qw = gt[p]
        world_from_camera = np.eye(4)
        world_from_camera[:3, :3] = o3d.geometry.get_rotation_matrix_from_quaternion([qw, qx, qy, qz])
        world_from_camera[:3, 3] = [tx, ty, tz]
        images.append((rgbd, np.linalg.inv(world_from_camera)))
    vol = o3d.pipelines.integration.ScalableTSDFVolume(
        voxel_length=args.voxel, sdf_trunc=args.truncation, color_type=o3d.pipelines.integration.TSDFVolumeColorType.RGB8)
    t0 = time.time()
    for rgbd, extrinsic in images:
        vol.integrate(rgbd, intr, extrinsic)
    o3_integrate = time.time() - t0
    t0 = time.time()
    mesh = vol.extract_triangle_mesh()
    o3_mesh = time.time() - t0

    o3 = o3_integrate + o3_mesh
    if args.only_open3d:
        if args.output:
            o3d.io.write_triangle_mesh(args.output, mesh)
        print(f"Open3D {o3d.__version__}: integrate {o3_integrate:.2f} s + mesh {o3_mesh:.2f} s = {o3:.2f} s "
              f"({len(mesh.vertices)} vertices, {len(mesh.triangles)} triangles)")
        return 0
    ik = ik_integrate + ik_mesh
    print(f"sequence {seq}: {len(frames)} frames {k['width']}x{k['height']}, voxel {args.voxel * 1000:.1f} mm, "
          f"truncation {args.truncation * 1000:.0f} mm, {args.threads} threads")
    print(f"ironkit fuse : integrate {ik_integrate:.2f} s + mesh {ik_mesh:.2f} s = {ik:.2f} s "
          f"({ik_vertices} vertices, {ik_triangles} triangles; whole run {wall:.2f} s, peak {ik_peak} MiB)")
    print(f"Open3D {o3d.__version__}: integrate {o3_integrate:.2f} s + mesh {o3_mesh:.2f} s = {o3:.2f} s "
          f"({len(mesh.vertices)} vertices, {len(mesh.triangles)} triangles)")
    print(f"speed-up: {o3 / ik:.2f}x")
    if args.json:
        figures = {"sequence": seq, "frames": len(frames), "width": k["width"], "height": k["height"],
                   "voxel_m": args.voxel, "truncation_m": args.truncation, "max_depth_m": args.max_depth,
                   "threads": args.threads, "open3d_version": o3d.__version__,
                   "ironkit": {"integrate_s": ik_integrate, "mesh_s": ik_mesh, "vertices": ik_vertices,
                               "triangles": ik_triangles, "peak_mib": ik_peak},
                   "open3d": {"integrate_s": o3_integrate, "mesh_s": o3_mesh, "vertices": len(mesh.vertices),
                              "triangles": len(mesh.triangles)},
                   "speed_up": o3 / ik}
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
