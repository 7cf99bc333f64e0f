# The Python module against the CLI and analytic answers.
import json
import os
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

import ironkit
from conftest import BUILD, ROOT

PAPER10_00 = ROOT / "datasets" / "paper10" / "paper10_00.ply"


def test_read_scan_gives_arrays():
    scan = ironkit.read_scan(str(PAPER10_00))
    points = scan["points"]
    assert points.dtype == np.float32 and points.ndim == 2 and points.shape[1] == 3
    assert points.shape[0] > 1000
    assert np.isfinite(points).all()
    assert scan["colors"].dtype == np.uint8 and scan["colors"].shape == points.shape
    assert scan["input_index"].shape == (points.shape[0],)
    assert scan["input_vertex_count"] == points.shape[0] + scan["dropped_nonfinite"]
    assert "label" in scan["properties"]
    assert scan["properties"]["label"].shape == (scan["input_vertex_count"],)


def cli_result(tmp_path, scan):
    binary = BUILD / "src" / "cli" / "ironkit"
    out = tmp_path / "cli"
    run = subprocess.run([str(binary), "perceive", str(scan), "-o", str(out), "--no-images", "-q"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert sorted(os.listdir(out)) == ["garment.ply", "path.csv", "result.json"]
    return json.loads((out / "result.json").read_text())


def without_timings(j):
    j = dict(j)
    j.pop("timings_s", None)
    j.pop("timings", None)
    return j


def test_perceive_gives_the_numbers_of_the_cli(tmp_path):
    expected = cli_result(tmp_path, PAPER10_00)
    r = ironkit.perceive(str(PAPER10_00))
    assert r["status"] == expected["status"] == "ok"
    # The whole result.json (plane, garment, wrinkleness, grid, path in every frame, options)
    # is the same; only the stage times differ.
    assert without_timings(r["result_json"]) == without_timings(expected)
    assert len(r["garment"]) == r["descriptor"].shape[0] == r["garment_wrinkle"].shape[0]
    assert r["path"]["board"].shape == (len(r["path"]["pixels"]), 3)
    assert r["path"]["scan"].shape == r["path"]["board"].shape
    assert r["path"]["robot"] is None
    assert r["images"]["mask"].shape == (r["grid"]["rows"], r["grid"]["cols"])
    assert set(r["images"]["mask"].ravel().tolist()) <= {0, 255}
    # Wrinkleness G counts the garment points projected onto the board only (overhang left out).
    points = r["result_json"]["wrinkleness_points"]
    assert 0 < points <= len(r["garment"])
    assert abs(r["wrinkleness"] - r["garment_wrinkle"].sum() / points) < 1e-9
    assert r["timings"] and all(t >= 0 for t in r["timings"].values())


def test_a_depth_frame_is_read_as_the_cli_reads_it(tmp_path):
    # A simulated RGB-D frame (tests/tools/write_frames: NAME.depth.png, .color.png,
    # .intrinsics.json); its PNGs are read through the image module, opened on first use.
    writer = BUILD / "tests" / "write_frames"
    if not writer.exists():
        pytest.skip("write_frames (tests/tools) is not built")
    subprocess.run([str(writer), str(tmp_path / "frames"), "paper10", "3", "1"], check=True, capture_output=True)
    frames = sorted((tmp_path / "frames").glob("*.depth.png"))
    assert len(frames) == 1
    scan = ironkit.read_scan(str(frames[0]))
    assert scan["points"].shape[0] > 1000 and scan["colors"] is not None
    expected = cli_result(tmp_path, frames[0])
    r = ironkit.perceive(str(frames[0]))
    assert r["result_json"]["frame"] == expected["frame"]
    assert without_timings(r["result_json"]) == without_timings(expected)


def test_perceive_on_arrays_matches_the_file(tmp_path):
    from_file = ironkit.perceive(str(PAPER10_00))
    scan = ironkit.read_scan(str(PAPER10_00))
    r = ironkit.perceive(scan["points"], colors=scan["colors"], up=list(from_file["up_scan"]))
    assert r["status"] == from_file["status"]
    # Array input: indices are point indices; the file's are the same points.
    np.testing.assert_array_equal(r["garment"], from_file["garment"])
    np.testing.assert_array_equal(r["garment_wrinkle"], from_file["garment_wrinkle"])
    np.testing.assert_allclose(r["path"]["scan"], from_file["path"]["scan"])


def test_options_by_set_names_and_robot_frame():
    robot_from_scan = np.eye(4)
    robot_from_scan[:3, 3] = [1.0, 2.0, 3.0]
    r = ironkit.perceive(str(PAPER10_00), detector="wild", options={"region.lower_threshold": 0.5},
                         robot_from_scan=robot_from_scan)
    assert r["detector"] == "wild"
    assert r["result_json"]["options"]["region"]["lower_threshold"] == 0.5
    if len(r["path"]["scan"]):
        np.testing.assert_allclose(r["path"]["robot"], r["path"]["scan"] + [1.0, 2.0, 3.0], atol=1e-9)


def test_errors_are_exceptions_with_the_cli_messages(tmp_path):
    with pytest.raises(ironkit.FileError, match=r"missing\.ply: no such file"):
        ironkit.read_scan(str(tmp_path / "missing.ply"))
    with pytest.raises(ironkit.Error, match="nope"):
        ironkit.perceive(str(PAPER10_00), options={"region.nope": 1})
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n")
    with pytest.raises(ironkit.FileError, match="bad.ply"):
        ironkit.perceive(str(bad))
    with pytest.raises(ironkit.Error, match="N x 3"):
        ironkit.perceive(np.zeros((10, 2)))
    assert issubclass(ironkit.FileError, ironkit.Error)


def test_threads_out_of_range_is_an_error_naming_it():
    # As --threads (issue 27): an ironkit.Error naming the argument, not pybind11's signature dump.
    points = np.zeros((10, 3), np.float32)
    for call in (lambda: ironkit.perceive(str(PAPER10_00), threads=2**40),
                 lambda: ironkit.perceive(str(PAPER10_00), threads=-1),
                 lambda: ironkit.normals(points, threads=2**40),
                 lambda: ironkit.wild(points, points, threads=-2)):
        with pytest.raises(ironkit.Error, match=r"threads = -?\d+ is invalid"):
            call()


def test_normals_and_wild_of_a_plane():
    xs, ys = np.meshgrid(np.arange(40) * 0.005, np.arange(40) * 0.005)
    points = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.3)], axis=1)
    n = ironkit.normals(points, radius=0.02)
    inner = (xs.ravel() > 0.03) & (xs.ravel() < 0.16) & (ys.ravel() > 0.03) & (ys.ravel() < 0.16)
    np.testing.assert_allclose(n["normals"][inner], np.tile([0.0, 0.0, 1.0], (inner.sum(), 1)), atol=1e-5)
    w = ironkit.wild(points, n["normals"], radius=0.03)
    assert w.shape == (points.shape[0],)
    np.testing.assert_allclose(w[inner], 1.0, atol=1e-5)  # all normals parallel: mean dot product 1


def test_jsi_is_the_jaccard_index():
    s = ironkit.jsi(np.array([1, 1, 0, 0]), np.array([True, False, True, False]))
    assert s["jsi"] == pytest.approx(1.0 / 3.0)
    assert (s["intersection"], s["union"], s["detected"], s["labelled"]) == (1, 3, 2, 2)
    # Nothing labelled and nothing detected is a correct "nothing": JSI 1 (issue 23 item 4).
    assert ironkit.jsi([0, 0], [0, 0])["jsi"] == 1.0
    with pytest.raises(ironkit.Error):
        ironkit.jsi([1, 0, 1], [1, 0])


def test_jsi_of_a_perceive_result_against_the_labels():
    scan = ironkit.read_scan(str(PAPER10_00))
    r = ironkit.perceive(str(PAPER10_00))
    s = ironkit.jsi(scan["properties"]["label"], r["wrinkle_input_mask"])
    assert 0.0 < s["jsi"] <= 1.0


def test_long_calls_release_the_gil():
    done = threading.Event()
    result = {}

    def work():
        result["r"] = ironkit.perceive(str(PAPER10_00))
        done.set()

    t = threading.Thread(target=work)
    t.start()
    spins = 0
    while not done.is_set():  # runs only while perceive has released the GIL
        spins += 1
    t.join()
    assert result["r"]["status"] == "ok"
    assert spins > 10000


def test_tmp_path_is_under_the_build_tree(tmp_path):
    # Tests write only under the build tree (issue 24 item 6; conftest.py), not in /tmp: tmp_path,
    # and TMPDIR of the ironkit processes the tests start.
    build = BUILD.resolve()
    assert build in tmp_path.resolve().parents, tmp_path
    assert build in Path(os.environ["TMPDIR"]).resolve().parents, os.environ.get("TMPDIR")
