"""The scan path from Python: read_scan, segment, plan_scan, and their errors."""

import numpy as np
import pytest

import budge
from conftest import box_points


def write_ply(path, points):
    header = (
        "ply\nformat ascii 1.0\n"
        f"element vertex {len(points)}\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n"
    )
    body = "\n".join(f"{x:.6f} {y:.6f} {z:.6f}" for x, y, z in points)
    path.write_text(header + body + "\n")


@pytest.fixture
def scan_file(tmp_path):
    """Two boxes' points and a floor, bin frame = camera frame, metres."""
    floor = np.array([[x, y, 0.0] for x in np.arange(0.01, 0.5, 0.02) for y in np.arange(0.01, 0.4, 0.02)])
    boxes = [box_points(0.10, 0.10, 0.14, 0.14, 0.04, 0.004), box_points(0.25, 0.20, 0.29, 0.25, 0.05, 0.004)]
    tops = [b[b[:, 2] > 0.01] for b in boxes]
    path = tmp_path / "scan.ply"
    write_ply(path, np.vstack([floor] + tops))
    return path


BIN = budge.Bin((0.0, 0.0), (0.5, 0.4), 0.12)


def test_read_segment_plan(scan_file):
    scan = budge.read_scan(scan_file, BIN, units="metres")
    assert not scan.is_organised and scan.points.dtype == np.float32
    assert np.array_equal(scan.camera_to_bin, np.eye(4))
    seg = budge.segment(scan, min_cluster_size=20, cluster_tolerance=0.006)
    assert len(seg) == 2 and seg.method == "grid"
    assert seg.summaries[0]["points"] >= seg.summaries[1]["points"]
    push = budge.plan(seg.scene(), "free_space")
    assert isinstance(push, budge.Push)
    result, seg2 = budge.plan_scan(
        scan_file, BIN, units="metres", policy="free_space", min_cluster_size=20, cluster_tolerance=0.006
    )
    assert np.array_equal(result.end, push.end)
    assert len(seg2) == 2
    assert budge.Segmentation.defaults()["min_cluster_size"] is None
    assert budge.Segmentation.defaults()["min_cluster_area"] == pytest.approx(4e-4)


def test_extrinsics_as_matrix(scan_file):
    shift = np.eye(4)
    shift[0, 3] = 0.01
    scan = budge.read_scan(scan_file, BIN, extrinsics=shift, units="metres")
    assert scan.camera_to_bin[0, 3] == 0.01
    with pytest.raises(ValueError, match="extrinsics"):
        budge.read_scan(scan_file, BIN, extrinsics=np.eye(4) * 2, units="metres")


def test_scan_errors(scan_file, tmp_path):
    with pytest.raises(budge.ScanError, match="nope.ply"):
        budge.read_scan(tmp_path / "nope.ply", BIN)
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nend_header\n")
    with pytest.raises(budge.ScanError, match="bad.ply"):
        budge.read_scan(bad, BIN)
    xyz = tmp_path / "scan.xyz"
    xyz.write_text("0.1 0.2 0.3\n")
    with pytest.raises(ValueError, match="unknown scan format"):
        budge.read_scan(xyz, BIN)
    with pytest.raises(budge.ScanError, match="nobin.toml"):
        budge.read_scan(scan_file, tmp_path / "nobin.toml")
    tif = tmp_path / "depth.tif"
    tif.write_bytes(b"II*\x00")
    with pytest.raises(ValueError, match="intrinsics"):
        budge.read_scan(tif, BIN)
    scan = budge.read_scan(scan_file, BIN, units="metres")
    # The area minimum keeps this scan's small clusters; a point minimum above its size leaves none.
    with pytest.raises(budge.SegmentError, match="scan.ply: no cluster found"):
        budge.segment(scan, min_cluster_size=10**6)
    with pytest.raises(budge.SegmentError, match="bad segmentation parameters"):
        budge.segment(scan, cluster_tolerance=-1.0)
    with pytest.raises(TypeError, match="unknown segmentation parameter `tolerance`"):
        budge.segment(scan, tolerance=0.01)
    far = budge.read_scan(scan_file, BIN, extrinsics=[[1, 0, 0, 5.0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], units="metres")
    with pytest.raises(budge.SegmentError, match="inside the bin"):
        budge.segment(far)


def test_bin_file(scan_file, tmp_path):
    bin_file = tmp_path / "bin.toml"
    bin_file.write_text("version = 1\n[bin]\nmin = [0.0, 0.0]\nmax = [0.5, 0.4]\nwall_height = 0.12\n")
    scan = budge.read_scan(scan_file, bin_file, units="metres")
    assert scan.bin == BIN
