# ironkit.fuse on small analytic frame folders (NAME.depth.png + NAME.intrinsics.json): a
# plane with a raised square seen from given poses, a bare plane tracked (degenerate: named as
# lost), and bad input (ironkit.Error / FileError naming the file).
import json
import struct
import zlib

import numpy as np
import pytest

import ironkit

W, H, F = 160, 120, 131.25  # 640x480's 525 px focal length at a quarter of the size
DEPTH_SCALE = 0.0002        # m per unit, TUM's 5000 per metre


def write_png16(path, depth_units):
    """A 16-bit greyscale PNG (standard library only: no imaging package is a test dependency)."""
    h, w = depth_units.shape
    raw = b"".join(b"\x00" + depth_units[v].astype(">u2").tobytes() for v in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    path.write_bytes(png)


def plane_depth(distance, square=0.0, shift_x=0.0):
    """Depth (m) of a camera looking straight at a plane `distance` away; with `square` > 0 a
    raised square (10 cm wide, `square` m towards the camera) in the middle, moved by shift_x."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    x, y = (u - (W - 1) / 2) / F, (v - (H - 1) / 2) / F
    depth = np.full((H, W), distance)
    if square > 0:
        top = distance - square
        inside = (np.abs(x * top - shift_x) < 0.05) & (np.abs(y * top) < 0.05)
        depth[inside] = top
    return depth


def write_frames(folder, depths, width=W):
    folder.mkdir(parents=True, exist_ok=True)
    for k, depth in enumerate(depths):
        name = f"f{k:02d}"
        write_png16(folder / f"{name}.depth.png", np.round(depth / DEPTH_SCALE).astype(np.uint16))
        intrinsics = {"fx": F, "fy": F, "cx": (width - 1) / 2, "cy": (H - 1) / 2, "width": width, "height": H,
                      "depth_scale": DEPTH_SCALE}
        (folder / f"{name}.intrinsics.json").write_text(json.dumps(intrinsics))
    return folder


def test_given_poses_give_the_plane_and_the_files(tmp_path):
    seq = write_frames(tmp_path / "frames", [plane_depth(1.0, square=0.05)] * 3)
    poses = tmp_path / "poses.txt"
    poses.write_text("".join(f"{k} 0 0 0 0 0 0 1\n" for k in range(3)))
    out = tmp_path / "mesh.ply"
    r = ironkit.fuse(str(seq), output=str(out), poses=str(poses), voxel=0.004, truncation=0.02)
    assert r["frames"] == 3
    pts, faces = r["points"], r["faces"]
    assert pts.shape[1] == 3 and pts.dtype == np.float32 and len(faces) > len(pts)
    assert faces.max() < len(pts)
    # Every vertex lies on the plane (z = 1 m) or on the square's top (z = 0.95 m) or its sides.
    on_plane = np.abs(pts[:, 2] - 1.0) < 0.002
    on_top = np.abs(pts[:, 2] - 0.95) < 0.002
    assert on_plane.mean() > 0.9 and on_top.sum() > 200  # the square is 1 % of the view
    top = pts[on_top]
    assert np.abs(top[:, 0]).max() < 0.05 + 0.006 and np.abs(top[:, 1]).max() < 0.05 + 0.006
    np.testing.assert_allclose(r["poses"], np.tile(np.eye(4), (3, 1, 1)), atol=1e-12)
    assert out.exists() and (tmp_path / "mesh.poses.txt").exists()
    assert "3 frames" in r["summary"]


def test_a_bare_plane_cannot_be_tracked_and_the_frame_is_named(tmp_path):
    # Depth only, one plane: a slide along it is invisible, so the second frame is degenerate.
    seq = write_frames(tmp_path / "plane", [plane_depth(1.0)] * 2)
    with pytest.raises(ironkit.Error, match=r"frame f01 .*tracking lost: degenerate"):
        ironkit.fuse(str(seq), voxel=0.004, truncation=0.02)


def test_bad_input_raises_ironkit_errors_naming_the_file(tmp_path):
    with pytest.raises(ironkit.FileError, match="nowhere"):
        ironkit.fuse(str(tmp_path / "nowhere"))
    # A depth image 160 wide whose intrinsics say 170: the size mismatch names the frame's file.
    seq = write_frames(tmp_path / "mismatch", [plane_depth(1.0, square=0.05)] * 2, width=W + 10)
    with pytest.raises(ironkit.Error, match=r"f00\.depth\.png"):
        ironkit.fuse(str(seq))
    poses = tmp_path / "bad_poses.txt"
    poses.write_text("0 0 0 0 0 0 0 2\n1 0 0 0 0 0 0 1\n")
    good = write_frames(tmp_path / "good", [plane_depth(1.0, square=0.05)] * 2)
    with pytest.raises(ironkit.FileError, match=r"bad_poses\.txt:1"):
        ironkit.fuse(str(good), poses=str(poses))
    with pytest.raises(ironkit.Error, match="voxel"):
        ironkit.fuse(str(good), voxel=-1.0)
