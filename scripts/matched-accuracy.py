#!/usr/bin/env python3
"""budge-sim (rapier 0.31) against pybullet 3.2.7 at matched accuracy, side by side in one run.

Both engines execute the same pushes from the same states (`engine_accuracy cases`: the README's
two 5 cm cube pushes and pushes planned on freshly dropped 10-object heaps, every friction 0.5,
so rapier's averaged and pybullet's multiplied pairs are equal with pybullet's set to sqrt(0.5);
pybullet gets rapier's masses and centres of mass). Each engine runs a grid of time steps and
solver settings and steps a fixed simulated second after the pusher has left, nothing asleep, so
both do the same work per simulated second and are compared at the same instant. A setting's
error is measured against that engine's own converged reference (dt 1/960 s with many
iterations), for the cube pushes as the largest over them and for the heap pushes as the median
over heaps of the largest object error (position of the object frame, mm; rotation angle,
degrees). For a tolerance, each engine's cheapest setting within it is picked, per group, and the
CPU ratio there is reported. The settings are run interleaved (one engine's setting, then the other's), each
`--repeats` times, and each setting's CPU is the median of its repeats' process CPU time summed
over the cases (pybullet: time.process_time around each push; budge-sim: the same clock inside
the example, excluding its start-up).

rapier's "iterations" are substeps of dt/n with one PGS pass each (rapier 0.31's
num_solver_iterations); pybullet's are PGS iterations at dt. The rest rules are
not used (fixed duration); the pusher's force limit is off in both.
Differences left in: pybullet computes a compound's inertia from its bounding box (rapier from
the convex pieces), and its pusher is a 1 kg box dragged by a fixed constraint (maxForce 1000 N),
as pybullet has no kinematic bodies.

    python3 scripts/matched-accuracy.py --heaps 8 --repeats 3 > sim-harness/matched-accuracy.md

Needs `pip install pybullet==3.2.7 numpy scipy` and a release build of the example
(`cargo build --release -p budge-sim --example engine_accuracy`, done here when absent).
Not part of CI (pybullet builds from source on machines without a wheel).
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pybullet as p
from scipy.spatial import ConvexHull

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
DEFAULT_DT = 1.0 / 240.0
# budge-sim's rest speeds (only reported here: both engines step a fixed time after the push).
REST_LINEAR, REST_ANGULAR = 1e-2, 1e-1
SETTLE_SECONDS = 1.0
PUSH_SPEED, VERTICAL_SPEED, CLEARANCE = 0.20, 0.50, 0.01

DTS = [1 / 60, 1 / 120, 1 / 240, 1 / 480]
RAPIER_ITERATIONS = [1, 2, 4, 10, 20]
PYBULLET_ITERATIONS = [5, 10, 25, 50, 100]
REFERENCE = {"budge-sim": (1 / 960, 50), "pybullet": (1 / 960, 200)}
DEFAULTS = {"budge-sim": (1 / 240, 10), "pybullet": (1 / 240, 50)}
TOLERANCES = [(1.0, 1.0), (2.0, 2.0), (5.0, 5.0)]  # (mm, degrees)


def example_binary():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(REPO, "target"))
    exe = os.path.join(target, "release", "examples", "engine_accuracy")
    if not os.path.exists(exe):
        subprocess.run(
            ["cargo", "build", "--release", "-q", "-p", "budge-sim", "--example", "engine_accuracy"],
            cwd=REPO,
            check=True,
        )
    return exe


# --- pybullet side -----------------------------------------------------------------------------


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def rotate(q, v):
    return np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3) @ np.asarray(v)


class PieceFiles:
    """Each case's convex pieces as OBJ hull files (written once, outside any timing)."""

    def __init__(self, tmp, cases):
        self.files = {}
        for case in cases:
            for body in case["objects"]:
                key = (case["name"], body["id"])
                names = []
                for k, piece in enumerate(body["pieces"]):
                    pts = np.asarray(piece, dtype=float) - np.asarray(body["local_com"])
                    hull = ConvexHull(pts)
                    f = os.path.join(tmp, f"{case['name']}-{body['id']}-{k}.obj")
                    with open(f, "w") as out:
                        idx = {int(v): i + 1 for i, v in enumerate(hull.vertices)}
                        for v in pts[hull.vertices]:
                            out.write("v %.9f %.9f %.9f\n" % tuple(v))
                        for tri in hull.simplices:
                            out.write("f %d %d %d\n" % tuple(idx[int(t)] for t in tri))
                    names.append(f)
                self.files[key] = names


def make_bin(bin_, mu):
    (x0, y0), (x1, y1) = bin_["min"], bin_["max"]
    h, t = bin_["wall_height"], bin_["wall_thickness"]
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    hx, hy = 0.5 * (x1 - x0) + t, 0.5 * (y1 - y0) + t
    boxes = [
        ((cx, cy, -0.05), (hx, hy, 0.05)),
        ((x0 - 0.5 * t, cy, 0.5 * h), (0.5 * t, hy, 0.5 * h)),
        ((x1 + 0.5 * t, cy, 0.5 * h), (0.5 * t, hy, 0.5 * h)),
        ((cx, y0 - 0.5 * t, 0.5 * h), (hx, 0.5 * t, 0.5 * h)),
        ((cx, y1 + 0.5 * t, 0.5 * h), (hx, 0.5 * t, 0.5 * h)),
    ]
    for pos, half in boxes:
        s = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        b = p.createMultiBody(0, s, basePosition=pos)
        p.changeDynamics(b, -1, lateralFriction=mu)


def pybullet_case(case, files, dt, iterations):
    """The case's push in pybullet; returns (CPU seconds, poses by id, settled, lost ids)."""
    p.resetSimulation()
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=dt, numSolverIterations=iterations)
    mu = math.sqrt(case["friction"])  # multiplied pairs equal rapier's averaged ones
    make_bin(case["bin"], mu)
    bodies = []
    top = case["bin"]["wall_height"]
    for body in case["objects"]:
        names = files.files[(case["name"], body["id"])]
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_MESH] * len(names), fileNames=names, meshScales=[[1, 1, 1]] * len(names)
        )
        com = np.asarray(body["translation"]) + rotate(body["rotation"], body["local_com"])
        b = p.createMultiBody(body["mass"], shape, basePosition=com.tolist(), baseOrientation=body["rotation"])
        p.changeDynamics(b, -1, lateralFriction=mu, linearDamping=0.0, angularDamping=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        bodies.append((body, b))
        for piece in body["pieces"]:
            pts = (np.asarray(piece) @ np.array(p.getMatrixFromQuaternion(body["rotation"])).reshape(3, 3).T)
            top = max(top, float(pts[:, 2].max()) + body["translation"][2])

    thickness, width, height = case["pusher"]
    half = (0.5 * thickness, 0.5 * width, 0.5 * height)
    (sx, sy, z), (ex, ey, _) = case["start"], case["end"]
    yaw = math.atan2(ey - sy, ex - sx)
    q_yaw = p.getQuaternionFromEuler((0, 0, yaw))
    z_push = z + half[2]
    z_high = max(top + CLEARANCE + half[2], z_push)

    t0 = time.process_time()
    s = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
    pusher = p.createMultiBody(1.0, s, basePosition=(sx, sy, z_high), baseOrientation=q_yaw)
    p.changeDynamics(pusher, -1, lateralFriction=mu)
    c = p.createConstraint(pusher, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [sx, sy, z_high],
                           childFrameOrientation=q_yaw)

    def move(a, b_, speed):
        n = max(1, math.ceil(math.dist(a, b_) / (speed * dt)))
        for k in range(1, n + 1):
            t = k / n
            p.changeConstraint(c, [a[i] + t * (b_[i] - a[i]) for i in range(3)], q_yaw, maxForce=1000)
            p.stepSimulation()
        return n

    move((sx, sy, z_high), (sx, sy, z_push), VERTICAL_SPEED)
    move((sx, sy, z_push), (ex, ey, z_push), PUSH_SPEED)
    move((ex, ey, z_push), (ex, ey, z_high), VERTICAL_SPEED)
    p.removeConstraint(c)
    p.removeBody(pusher)
    for _ in range(max(1, round(SETTLE_SECONDS / dt))):
        p.stepSimulation()
    settled = all(
        np.linalg.norm(v) < REST_LINEAR and np.linalg.norm(w) < REST_ANGULAR
        for v, w in (p.getBaseVelocity(b) for _, b in bodies)
    )
    cpu = time.process_time() - t0

    poses, lost = {}, []
    (x0, y0), (x1, y1) = case["bin"]["min"], case["bin"]["max"]
    for body, b in bodies:
        com, q = p.getBasePositionAndOrientation(b)
        frame = np.asarray(com) - rotate(q, body["local_com"])
        if not (x0 < frame[0] < x1 and y0 < frame[1] < y1) or frame[2] < -0.01:
            lost.append(body["id"])
        poses[body["id"]] = (frame, list(q))
    return cpu, poses, settled, lost


def run_pybullet(cases, files, dt, iterations):
    out = []
    for case in cases:
        cpu, poses, settled, lost = pybullet_case(case, files, dt, iterations)
        out.append({"name": case["name"], "cpu": cpu, "poses": poses, "settled": settled, "lost": lost})
    return out


# --- budge-sim side ----------------------------------------------------------------------------


def run_budge_sim(exe, folder, dt, iterations):
    r = subprocess.run(
        [exe, "run", folder, "--dt", repr(dt), "--iterations", str(iterations),
         "--settle-seconds", repr(SETTLE_SECONDS)],
        check=True, capture_output=True, text=True,
    )
    data = json.loads(r.stdout)
    out = []
    for c in data["cases"]:
        poses = {q["id"]: (np.asarray(q["translation"]), q["rotation"]) for q in c["poses"]}
        out.append({"name": c["name"], "cpu": c["cpu_seconds"], "poses": poses, "settled": c["settled"],
                    "lost": c["lost"]})
    return out


# --- comparison --------------------------------------------------------------------------------


def angle_deg(a, b):
    d = abs(sum(x * y for x, y in zip(a, b)))
    return math.degrees(2 * math.acos(min(1.0, d)))


def case_error(run, ref):
    """Largest object error of one case against the reference: (mm, degrees). A lost object
    (in one and not the other) counts as infinitely wrong."""
    if set(run["poses"]) != set(ref["poses"]):
        return math.inf, math.inf
    pos = max(1000 * float(np.linalg.norm(run["poses"][i][0] - ref["poses"][i][0])) for i in ref["poses"])
    rot = max(angle_deg(run["poses"][i][1], ref["poses"][i][1]) for i in ref["poses"])
    return pos, rot


GROUPS = {"cube": lambda name: name.startswith("cube"), "heap": lambda name: not name.startswith("cube")}


def group_error(runs, ref, group):
    """Cube pushes: the largest error over them; heap pushes: the median over heaps."""
    errs = [case_error(r, f) for r, f in zip(runs, ref) if GROUPS[group](r["name"])]
    pick = max if group == "cube" else statistics.median
    return pick(e[0] for e in errs), pick(e[1] for e in errs)


def yaw_deg(q):
    x, y, z, w = q
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def fmt_dt(dt):
    return f"1/{round(1 / dt)}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heaps", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="also write every measurement here")
    a = ap.parse_args()
    exe = example_binary()
    load_start = os.getloadavg()
    p.connect(p.DIRECT)
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(tmp, "cases")
        subprocess.run([exe, "cases", "--heaps", str(a.heaps), "--out", folder], check=True,
                       capture_output=True)
        cases = json.load(open(os.path.join(folder, "cases.json")))
        files = PieceFiles(tmp, cases)
        grids = {
            "budge-sim": [(dt, n) for dt in DTS for n in RAPIER_ITERATIONS] + [REFERENCE["budge-sim"]],
            "pybullet": [(dt, n) for dt in DTS for n in PYBULLET_ITERATIONS] + [REFERENCE["pybullet"]],
        }
        runners = {
            "budge-sim": lambda dt, n: run_budge_sim(exe, folder, dt, n),
            "pybullet": lambda dt, n: run_pybullet(cases, files, dt, n),
        }
        results = {e: {} for e in grids}
        # Interleaved: one setting of each engine in turn, every repeat.
        order = []
        for k in range(max(len(g) for g in grids.values())):
            for e in grids:
                if k < len(grids[e]):
                    order.append((e, grids[e][k]))
        for rep in range(a.repeats):
            for e, s in order:
                runs = runners[e](*s)
                results[e].setdefault(s, []).append(runs)
                print(f"repeat {rep + 1}/{a.repeats} {e} dt {fmt_dt(s[0])} it {s[1]}", file=sys.stderr)

    load = os.getloadavg()
    table = {}
    for e, by_setting in results.items():
        ref = by_setting[REFERENCE[e]][0]
        for s, reps in by_setting.items():
            for g in GROUPS:
                cpu = statistics.median(sum(c["cpu"] for c in runs if GROUPS[g](c["name"])) for runs in reps)
                pos, rot = group_error(reps[0], ref, g)
                cases_g = [c for c in reps[0] if GROUPS[g](c["name"])]
                table[(g, e, s)] = {"cpu": cpu, "pos_mm": pos, "rot_deg": rot,
                                    "moving": sum(not c["settled"] for c in cases_g),
                                    "lost": sum(len(c["lost"]) for c in cases_g)}

    n_cube = sum(GROUPS["cube"](c["name"]) for c in cases)
    print("# budge-sim vs pybullet at matched accuracy\n")
    print(f"{len(cases)} pushes ({n_cube} cube, {len(cases) - n_cube} heap), {a.repeats} repeats, "
          f"{SETTLE_SECONDS:g} s simulated after each push, pybullet {p.getAPIVersion()} (3.2.7); "
          f"{os.cpu_count()} cores; load average (1 / 5 / 15 min) at the start {load_start[0]:.1f} / "
          f"{load_start[1]:.1f} / {load_start[2]:.1f}, at the end {load[0]:.1f} / {load[1]:.1f} / "
          f"{load[2]:.1f}.\n")
    print("Error against the engine's own reference (budge-sim dt 1/960 s, 50 substeps; pybullet dt "
          "1/960 s, 200 iterations): cube pushes, the largest over them; heap pushes, the median over "
          "heaps of the largest object error. CPU: the group's pushes in one repeat, median of the "
          "repeats. Moving: pushes with an object above 1 cm/s or 0.1 rad/s at the end.\n")

    def cheapest(g, e, pos_tol, rot_tol):
        ok = [(r["cpu"], s) for (gg, en, s), r in table.items()
              if gg == g and en == e and s != REFERENCE[e] and r["pos_mm"] <= pos_tol
              and r["rot_deg"] <= rot_tol and r["lost"] == 0]
        return min(ok) if ok else None

    for g in GROUPS:
        print(f"## {g} pushes\n")
        print("| engine | dt (s) | iterations | CPU (s) | position error (mm) | rotation error (°) | moving | lost |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for (gg, e, s), r in table.items():
            if gg != g:
                continue
            mark = " (default)" if s == DEFAULTS[e] else (" (reference)" if s == REFERENCE[e] else "")
            print(f"| {e} | {fmt_dt(s[0])} | {s[1]}{mark} | {r['cpu']:.3f} | {r['pos_mm']:.2f} | "
                  f"{r['rot_deg']:.2f} | {r['moving']} | {r['lost']} |")
        print(f"\nCheapest {g}-push setting of each engine within a tolerance:\n")
        print("| tolerance | budge-sim setting | budge-sim CPU (s) | pybullet setting | pybullet CPU (s) | pybullet / budge-sim |")
        print("| --- | --- | --- | --- | --- | --- |")
        pb_default = table[(g, "pybullet", DEFAULTS["pybullet"])]
        tolerances = [(pb_default["pos_mm"], pb_default["rot_deg"], "(pybullet default's error)")] + [
            (a_, b_, "") for a_, b_ in TOLERANCES]
        for pos_tol, rot_tol, label in tolerances:
            r, b = cheapest(g, "budge-sim", pos_tol, rot_tol), cheapest(g, "pybullet", pos_tol, rot_tol)
            name = f"{pos_tol:.2f} mm, {rot_tol:.2f}° {label}".strip()
            rs = f"dt {fmt_dt(r[1][0])}, {r[1][1]} substeps" if r else "none in the grid"
            bs = f"dt {fmt_dt(b[1][0])}, {b[1][1]} iterations" if b else "none in the grid"
            ratio = f"{b[0] / r[0]:.2f}x" if r and b and r[0] > 0 else "-"
            print(f"| {name} | {rs} | {f'{r[0]:.3f}' if r else '-'} | {bs} | {f'{b[0]:.3f}' if b else '-'} | {ratio} |")
        print()
        # The whole trade-off: at the error of each pybullet setting that no cheaper pybullet
        # setting beats, budge-sim's cheapest setting within it.
        front, best = [], (math.inf, math.inf)
        for cpu, s in sorted((r["cpu"], s) for (gg, en, s), r in table.items()
                             if gg == g and en == "pybullet" and s != REFERENCE["pybullet"]
                             and r["lost"] == 0):
            r = table[(g, "pybullet", s)]
            if r["pos_mm"] < best[0] or r["rot_deg"] < best[1]:
                front.append((cpu, s, r))
                best = (min(best[0], r["pos_mm"]), min(best[1], r["rot_deg"]))
        print(f"At the error of each pybullet setting no cheaper one beats ({g} pushes):\n")
        print("| pybullet setting | pybullet CPU (s) | its error (mm, °) | budge-sim setting within it | budge-sim CPU (s) | pybullet / budge-sim |")
        print("| --- | --- | --- | --- | --- | --- |")
        for cpu, s, r in front:
            b = cheapest(g, "budge-sim", r["pos_mm"], r["rot_deg"])
            bs = f"dt {fmt_dt(b[1][0])}, {b[1][1]} substeps" if b else "none in the grid"
            ratio = f"{cpu / b[0]:.2f}x" if b and b[0] > 0 else "-"
            print(f"| dt {fmt_dt(s[0])}, {s[1]} iterations | {cpu:.3f} | {r['pos_mm']:.2f}, {r['rot_deg']:.2f} | "
                  f"{bs} | {f'{b[0]:.3f}' if b else '-'} | {ratio} |")
        print()

    print("## The cube pushes, engine against engine\n")
    print("| push | settings | x budge-sim - pybullet (mm) | y (mm) | yaw budge-sim / pybullet (°) |")
    print("| --- | --- | --- | --- | --- |")
    for label, key in [("defaults", DEFAULTS), ("references", REFERENCE)]:
        rr = results["budge-sim"][key["budge-sim"]][0]
        pr = results["pybullet"][key["pybullet"]][0]
        for r, b in zip(rr, pr):
            if not r["name"].startswith("cube"):
                continue
            d = 1000 * (r["poses"][0][0] - b["poses"][0][0])
            print(f"| {r['name']} | {label} | {d[0]:+.2f} | {d[1]:+.2f} | "
                  f"{yaw_deg(r['poses'][0][1]):+.2f} / {yaw_deg(b['poses'][0][1]):+.2f} |")

    if a.json:
        with open(a.json, "w") as f:
            json.dump({f"{g} {e} {s[0]} {s[1]}": r for (g, e, s), r in table.items()}, f, indent=1)


if __name__ == "__main__":
    main()
