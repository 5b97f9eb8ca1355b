"""budge.sim: heaps, pushes, the oracle, the camera, and heap files."""

import json
import threading

import numpy as np
import pytest

import budge
from budge import sim
from conftest import run_sim_cli


@pytest.fixture(scope="module")
def heap():
    return sim.Heap.sample(11, objects=4)


def test_sample_is_deterministic(heap):
    again = sim.Heap.sample(11, objects=4)
    assert again.to_json() == heap.to_json()
    assert len(heap) == 4 and heap.seed == 11
    assert heap.report and "objects kept" in heap.report
    assert 0.2 <= heap.friction <= 0.9


def test_save_load_round_trip(heap, tmp_path):
    path = tmp_path / "heap.json"
    heap.save(path)
    loaded = sim.Heap.load(path)
    assert loaded.to_json() == heap.to_json()
    assert loaded.report is None
    assert json.loads(path.read_text())["seed"] == 11


def test_scene_plan_push_quality(heap):
    scene = heap.scene()
    assert len(scene) == len(heap) and scene.object_ids == heap.object_ids
    before = heap.quality(3)
    assert 0.0 <= before.q_jaw <= 1.0 and 0.0 <= before.q_suction <= 1.0
    assert before.q_overall == max(before.q_jaw, before.q_suction)
    assert before.seed == 3
    if before.best_overall is not None:
        assert before.best_overall.object_id in heap.object_ids
        assert before.best_overall.quality == before.q_overall
        assert "gripper" in before.best_overall.grasp
    assert len(before.to_dict()["objects"]) == len(heap)
    push = budge.plan(scene, "max_clearance")
    assert push.object_id == scene.object_ids[push.target]
    after, outcome = heap.push(push)
    assert isinstance(after, sim.Heap) and isinstance(outcome, sim.PushOutcome)
    assert after.to_json() != heap.to_json()
    moved = outcome.displacement
    assert set(moved) <= set(heap.object_ids)
    assert moved[push.object_id] > 0.005, "the target moved"
    assert not outcome.pusher_crossed_wall
    assert outcome.motion_steps > 0
    again, _ = heap.push(push)
    assert again.to_json() == after.to_json(), "same push, same bits"
    q = after.quality(3)
    assert 0.0 <= q.q_overall <= 1.0
    assert heap.quality(3).q_overall == before.q_overall


def test_scan_segment_plan(heap):
    scan = heap.scan()
    assert scan.is_organised and scan.points.shape == (scan.width * scan.height, 3)
    assert scan.camera_to_bin.shape == (4, 4)
    assert scan.valid_count == int(np.isfinite(scan.points[:, 0]).sum())
    seg = budge.segment(scan, min_cluster_size=100)
    assert len(seg) >= 1 and seg.method == "grid"
    assert list(seg.counts)[:3] == ["valid", "in_bin", "above_floor"]
    assert "cluster" in seg.timings_ms
    assert all(c.shape[1] == 3 and len(c) <= budge.MAX_POINTS for c in seg.clusters)
    result = budge.plan(seg.scene(), "all")
    assert len(result) == 5
    kd = budge.segment(scan, min_cluster_size=100, method="kdtree")
    assert kd.method == "kdtree"


def test_sim_errors(tmp_path):
    with pytest.raises(budge.SimError, match="missing.json"):
        sim.Heap.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(budge.SimError, match="bad.json"):
        sim.Heap.load(bad)
    with pytest.raises(budge.SimError, match="invalid parameter"):
        sim.Heap.sample(1, objects=0)
    with pytest.raises(budge.SimError, match="nowhere"):
        sim.Heap.sample(1, assets=tmp_path / "nowhere")
    assert issubclass(budge.SimError, budge.BudgeError)


def test_threads_run_the_oracle(heap):
    want = heap.quality(5).q_overall
    got = []
    threads = [threading.Thread(target=lambda: got.append(heap.quality(5).q_overall)) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == [want] * 3


def test_same_bits_as_budge_sim_push(heap, tmp_path):
    """Every policy planned and executed from Python equals `budge-sim push` on the heap file."""
    path = tmp_path / "heap.json"
    heap.save(path)
    out = tmp_path / "push"
    run_sim_cli("push", "--heap", path, "--policy", "all", "--out-dir", out)
    loaded = sim.Heap.load(path)
    results = budge.plan(loaded.scene(), "all", seed=loaded.seed)
    for policy, result in zip(budge.Policy.all(), results):
        push_file = out / f"{policy.label}.push.json"
        if not isinstance(result, budge.Push):
            assert not push_file.exists(), policy
            continue
        theirs = json.loads(push_file.read_text())
        assert theirs["target_id"] == result.object_id
        assert np.array(theirs["start"], dtype=np.float32).tobytes() == result.start.tobytes()
        assert np.array(theirs["end"], dtype=np.float32).tobytes() == result.end.tobytes()
        after, _ = loaded.push(result)
        assert json.loads(after.to_json()) == json.loads((out / f"{policy.label}.heap.json").read_text())
