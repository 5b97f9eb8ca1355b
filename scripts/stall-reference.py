#!/usr/bin/env python3
"""Validate's truth stalls replayed in pybullet 3.2.7 (the paper's simulator) beside budge-sim.

The pushes of truth validate runs (every stalled `target_travel` break, `--controls` pushes
that kept every promise without a stall, `--stalled-held` stalled pushes that kept every
promise, spread evenly over each run) are rebuilt from identical states by `engine_accuracy
journal` (each heap sampled again as validate sampled it, the segment from the run's journal) and
executed by both engines with the same pusher motion and the same stall rule: the net contact
force on the pusher, averaged over 33 ms, above 5 N stops the push (lowering included), which is
then raised; a push that ran to its end is first held still for 0.4 s, and the pusher rises free
of the objects (its contacts with them off), as `PushParams::hold_before_raise` and
`SimParams::pusher_free_raise` release it (`--raise-at-once`: raised at once through its
contacts, budge-sim's motion before them, for `--rapier` builds that predate them). pybullet reads that force from the pusher's contact points (normal and both
friction forces), the same quantity rapier sums. pybullet has no kinematic bodies: its pusher
is a 1 kg box held by a fixed constraint (maxForce 1000 N, the matched-accuracy script's),
commanded deadbeat (aimed past each step's pose by what the constraint's error reduction leaves,
so it is where rapier's kinematic pusher is to within a micrometre in free motion; the largest
tracking error while pushing is reported). The constraint's own force carries the box's weight
and inertia and is not read.

Per case: stalled or not, and whether the target then moved at least `min_push_travel` (1 cm)
less validate's 1 mm along the push (its frame's origin, or the point the pusher first touched,
after settling): validate's travel promise. Engines and settings: budge-sim at validate's
defaults (dt 1/240 s, 10 substeps; must reproduce the journal) and finer, pybullet at its
defaults (dt 1/240 s, 50 iterations) and finer. Same geometry, masses, centres of mass and
principal inertia (rapier's, from the convex pieces); friction per body, pybullet's product of
a pair set to the pair's geometric mean (each body sqrt(mu)) where rapier averages the pair (the
objects' friction is N(0.5, 0.1), so the two differ by a few per cent). Before the pusher comes,
pybullet settles the state for `--presettle` seconds (its own contacts: rapier's soft ones rest
a fraction of a millimetre deeper); the target's drift in that time is reported.

    budge-sim validate --heaps 300 --seed 1 --meshes seen --perception truth --out truth-seen
    cargo build --release -p budge-sim --example engine_accuracy
    python3 scripts/stall-reference.py --run truth-seen=truth-seen --controls 20 --stalled-held 20 \
        --cases cases --json out.json > table.md

Needs `pip install pybullet==3.2.7 numpy scipy`; not part of CI.
"""

import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pybullet as p
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("matched_accuracy", os.path.join(HERE, "matched-accuracy.py"))
ma = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ma)

MAX_FORCE = 5.0  # N, PushParams::default().max_force
# A convex mesh in pybullet collides 1 mm outside its hull (a 5 cm cube's hull rests at
# 25.99 mm, a 5 cm box shape at 24.99 mm).
PYBULLET_MESH_MARGIN = 1e-3
PUSHER_ERP, PUSHER_MAX_FORCE = 0.2, 1000.0  # pybullet's fixed-constraint error reduction; its force cap
FORCE_WINDOW_S = 8 / 240  # 8 steps at 240 Hz
MIN_TRAVEL = 0.01 - 1e-3  # min_push_travel less validate's TRAVEL_TOLERANCE
REST_LINEAR, REST_ANGULAR, REST_S, SETTLE_CAP_S = 1e-2, 1e-1, 12 / 240, 6.0
PUSH_SPEED, VERTICAL_SPEED, CLEARANCE = ma.PUSH_SPEED, ma.VERTICAL_SPEED, ma.CLEARANCE
HOLD_BEFORE_RAISE_S = 0.4  # PushParams::default().hold_before_raise

RAPIER = [(1 / 240, 10), (1 / 960, 10), (1 / 960, 40)]
PYBULLET = [(1 / 240, 50), (1 / 960, 200), (1 / 1920, 200)]


def quat_conj(q):
    return [-q[0], -q[1], -q[2], q[3]]


def matrix(q):
    return np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)


def shrunk(pts, margin):
    """The hull of `pts` with every face moved `margin` inwards (pybullet inflates a convex
    mesh by its collision margin, so the shrunk hull collides as the original), or by 90 % of
    its inscribed sphere's radius when the piece is thinner; returns the points and how far."""
    hull = ConvexHull(pts)
    eq = hull.equations  # n . x + c <= 0 inside, |n| = 1
    # The inscribed sphere (Chebyshev centre): maximise r with n . x + c + r <= 0.
    lp = linprog([0, 0, 0, -1], A_ub=np.hstack([eq[:, :3], np.ones((len(eq), 1))]), b_ub=-eq[:, 3],
                 bounds=[(None, None)] * 3 + [(0, None)])
    centre, radius = lp.x[:3], lp.x[3]
    by = min(margin, 0.9 * radius)
    if by <= 0:
        return pts, 0.0
    inward = eq.copy()
    inward[:, 3] += by
    return HalfspaceIntersection(inward, centre).intersections, by


class Bodies:
    """Each case's bodies in pybullet's frame: the pieces about rapier's centre of mass along
    its principal axes (written once as OBJ hulls, outside any timing), each shrunk by
    `margin` (pieces too thin for it by less, and counted)."""

    def __init__(self, tmp, cases, margin):
        self.files = {}
        self.pieces, self.thin = 0, 0
        for case in cases:
            for body in case["objects"]:
                key = (case["heap_file"], body["id"])
                if key in self.files:
                    continue
                r = matrix(body["inertia_frame"])  # principal axes in the local frame
                names = []
                for k, piece in enumerate(body["pieces"]):
                    pts = (np.asarray(piece, dtype=float) - np.asarray(body["local_com"])) @ r
                    self.pieces += 1
                    if margin > 0:
                        pts, by = shrunk(pts, margin)
                        self.thin += by < margin
                    hull = ConvexHull(pts)
                    f = os.path.join(tmp, f"{case['heap_file']}-{body['id']}-{k}.obj")
                    with open(f, "w") as out:
                        idx = {int(v): i + 1 for i, v in enumerate(hull.vertices)}
                        for v in pts[hull.vertices]:
                            out.write("v %.9f %.9f %.9f\n" % tuple(v))
                        for tri in hull.simplices:
                            out.write("f %d %d %d\n" % tuple(idx[int(t)] for t in tri))
                    names.append(f)
                self.files[key] = names


def frame_of(body, pos, q):
    """The object's frame (translation, rotation) from pybullet's principal-axis body pose."""
    q_obj = ma.quat_mul(q, quat_conj(body["inertia_frame"]))
    t = np.asarray(pos) - ma.rotate(q_obj, body["local_com"])
    return t, q_obj


def all_at_rest(ids):
    for b in ids:
        v, w = p.getBaseVelocity(b)
        if np.linalg.norm(v) >= REST_LINEAR or np.linalg.norm(w) >= REST_ANGULAR:
            return False
    return True


def settle(ids, dt, cap_s):
    need, still = max(1, round(REST_S / dt)), 0
    for _ in range(max(1, round(cap_s / dt))):
        p.stepSimulation()
        still = still + 1 if all_at_rest(ids) else 0
        if still >= need:
            return True
    return False


def pusher_force(pusher):
    """Net contact force on the pusher during the last step, world frame, newtons."""
    f = np.zeros(3)
    for c in p.getContactPoints(bodyA=pusher):
        f += c[9] * np.asarray(c[7]) + c[10] * np.asarray(c[11]) + c[12] * np.asarray(c[13])
    return f


def contacts_at_stall(pusher, target, fingertips_z):
    """Where the pusher touches the target at a stall: the deepest penetration (m, positive
    inside) and the share of the normal force on points within 1 mm of its bottom face with
    the normal mostly vertical (rapier's stalls: the bottom face inside the target)."""
    pts = p.getContactPoints(bodyA=pusher, bodyB=target)
    total = sum(k[9] for k in pts)
    bottom = sum(k[9] for k in pts if k[5][2] - fingertips_z < 1e-3 and abs(k[7][2]) > 0.7)
    return {"depth": max((-k[8] for k in pts), default=0.0),
            "bottom_share": bottom / total if total > 0 else 0.0,
            "points": len(pts)}


def pybullet_case(case, bodies_files, dt, iterations, presettle_s, raise_at_once=False):
    """One case's push in pybullet under the stall rule."""
    p.resetSimulation()
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=dt, numSolverIterations=iterations)
    ma.make_bin(case["bin"], math.sqrt(case["bin_friction"]))
    by_id, ids = {}, []
    top = case["bin"]["wall_height"]
    for body in case["objects"]:
        names = bodies_files.files[(case["heap_file"], body["id"])]
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_MESH] * len(names), fileNames=names, meshScales=[[1, 1, 1]] * len(names)
        )
        com = np.asarray(body["translation"]) + ma.rotate(body["rotation"], body["local_com"])
        q = ma.quat_mul(body["rotation"], body["inertia_frame"])
        b = p.createMultiBody(body["mass"], shape, basePosition=com.tolist(), baseOrientation=q)
        p.changeDynamics(b, -1, lateralFriction=math.sqrt(body["friction"]), linearDamping=0.0,
                         angularDamping=0.0, localInertiaDiagonal=body["principal_inertia"],
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        by_id[body["id"]] = (body, b)
        ids.append(b)
    target_body, target = by_id[case["journal"]["target_id"]]

    t0 = time.process_time()
    settle(ids, dt, presettle_s) if presettle_s > 0 else None
    pos0, q0 = p.getBasePositionAndOrientation(target)
    offset = np.asarray(pos0) - (np.asarray(target_body["translation"]) + ma.rotate(
        target_body["rotation"], target_body["local_com"]))
    drift, dz = float(np.linalg.norm(offset[:2])), float(offset[2])
    f0, _ = frame_of(target_body, pos0, q0)
    for _, b in by_id.values():
        aabb = p.getAABB(b)
        top = max(top, aabb[1][2])

    thickness, width, height = case["pusher"]
    half = (0.5 * thickness, 0.5 * width, 0.5 * height)
    (sx, sy, z), (ex, ey, _) = case["start"], case["end"]
    length = math.hypot(ex - sx, ey - sy)
    yaw = math.atan2(ey - sy, ex - sx)
    d = np.array([math.cos(yaw), math.sin(yaw)])
    q_yaw = p.getQuaternionFromEuler((0, 0, yaw))
    zc_push = z + half[2]
    zc_high = max(top + CLEARANCE + half[2], zc_push)
    s = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
    pusher = p.createMultiBody(1.0, s, basePosition=(sx, sy, zc_high), baseOrientation=q_yaw)
    p.changeDynamics(pusher, -1, lateralFriction=math.sqrt(case["pusher_friction"]))
    c = p.createConstraint(pusher, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [sx, sy, zc_high],
                           childFrameOrientation=q_yaw)
    window = max(1, round(FORCE_WINDOW_S / dt))
    forces = []
    # Cross-checks of the force reading: the largest window mean of the contact force, and
    # of the constraint's horizontal force (free of the box's weight) while pushing.
    peak = {"contact": 0.0, "constraint": 0.0}
    horizontal = []

    def exceeded(f):
        forces.append(float(np.linalg.norm(f)))
        if len(forces) > window:
            forces.pop(0)
        peak["contact"] = max(peak["contact"], sum(forces) / len(forces))
        return sum(forces) / len(forces) > MAX_FORCE

    centre = [sx, sy, zc_high]
    touched = None  # where the pusher's front face first met the target, world frame
    stalled_at, stall_force, stall_contacts = None, None, None

    track = {"along": 0.0, "up": 0.0}  # largest tracking error while pushing, metres

    def step_to(to, pushing=False):
        nonlocal centre, touched
        # Deadbeat command: the fixed constraint closes PUSHER_ERP of its error a step, so
        # aiming past `to` by the rest puts the box at `to` (a 1 kg box at 20 cm/s otherwise
        # lags 3.3 mm, and 8 mm behind when lowering at 50 cm/s); within maxForce it moves as
        # rapier's kinematic pusher does.
        now = np.asarray(p.getBasePositionAndOrientation(pusher)[0])
        aim = now + (np.asarray(to) - now) / PUSHER_ERP
        p.changeConstraint(c, aim.tolist(), q_yaw, maxForce=PUSHER_MAX_FORCE)
        p.stepSimulation()
        if pushing:
            err = np.asarray(p.getBasePositionAndOrientation(pusher)[0]) - np.asarray(to)
            track["along"] = max(track["along"], abs(float(err[:2] @ d)))
            track["up"] = max(track["up"], abs(float(err[2])))
        if touched is None and any(k[8] <= 0 for k in p.getContactPoints(bodyA=pusher, bodyB=target)):
            # The point the front face meets at the fingertips' height, from the pose before
            # the step (rapier's contacts are found on that pose too).
            touched = np.array([centre[0] + d[0] * half[0], centre[1] + d[1] * half[0], centre[2] - half[2]])
        centre = list(to)
        return pusher_force(pusher)

    n = max(1, math.ceil((zc_high - zc_push) / (VERTICAL_SPEED * dt)))
    for k in range(1, n + 1):
        to = (sx, sy, zc_high + k / n * (zc_push - zc_high))
        if exceeded(step_to(to)):
            stalled_at = 0.0
            break
    if stalled_at is None:
        n = max(1, math.ceil(length / (PUSH_SPEED * dt)))
        for k in range(1, n + 1):
            t = k / n
            f = step_to((sx + t * (ex - sx), sy + t * (ey - sy), zc_push), pushing=True)
            horizontal.append(float(np.linalg.norm(p.getConstraintState(c)[:2])))
            if len(horizontal) > window:
                horizontal.pop(0)
            if k > window:  # past the start's acceleration of the 1 kg box
                peak["constraint"] = max(peak["constraint"], sum(horizontal) / len(horizontal))
            if exceeded(f):
                stalled_at = t * length
                stall_force = [float(f[0] * d[0] + f[1] * d[1]), float(-f[0] * d[1] + f[1] * d[0]), float(f[2])]
                stall_contacts = contacts_at_stall(pusher, target, zc_push - half[2])
                break
    if not raise_at_once:
        if stalled_at is None:
            for _ in range(round(HOLD_BEFORE_RAISE_S / dt)):
                step_to(list(centre))
        for b in ids:
            p.setCollisionFilterPair(pusher, b, -1, -1, 0)
    n = max(1, math.ceil(abs(zc_high - centre[2]) / (VERTICAL_SPEED * dt)))
    c0 = list(centre)
    for k in range(1, n + 1):
        step_to((c0[0], c0[1], c0[2] + k / n * (zc_high - c0[2])))
    p.removeConstraint(c)
    p.removeBody(pusher)
    settled = settle(ids, dt, SETTLE_CAP_S)
    cpu = time.process_time() - t0

    pos1, q1 = p.getBasePositionAndOrientation(target)
    f1, _ = frame_of(target_body, pos1, q1)
    (x0, y0), (x1, y1) = case["bin"]["min"], case["bin"]["max"]
    inside = x0 < f1[0] < x1 and y0 < f1[1] < y1 and f1[2] > -0.01
    along = float((f1 - f0)[:2] @ d) if inside else None
    touched_along = None
    if inside and touched is not None:
        # As budge-sim measures it: the met point carried from the target's pose before the
        # push to its pose after settling.
        local = matrix(q0).T @ (touched - np.asarray(pos0))
        moved = matrix(q1) @ local + np.asarray(pos1)
        touched_along = float((moved - touched)[:2] @ d)
    return {
        "cpu": cpu,
        "stalled": stalled_at is not None,
        "stall_travel": stalled_at,
        "stall_force": stall_force,
        "along": along,
        "touched_along": touched_along,
        "settled": settled,
        "presettle_drift": drift,
        "presettle_dz": dz,
        "peak_force": peak["contact"],
        "track_along": track["along"],
        "track_up": track["up"],
        "stall_contacts": stall_contacts,
        "peak_constraint_horizontal": peak["constraint"],
    }


def run_pybullet(cases, files, dt, iterations, presettle_s, raise_at_once=False):
    out = {}
    for k, case in enumerate(cases):
        out[case["name"]] = pybullet_case(case, files, dt, iterations, presettle_s, raise_at_once)
        r = out[case["name"]]
        print(f"  pybullet 1/{round(1 / dt)} {iterations}: {k + 1}/{len(cases)} {case['name']} "
              f"stalled {r['stalled']} along {r['along']} ({r['cpu']:.1f} s)", file=sys.stderr, flush=True)
        r["travel_held"] = r["along"] is not None and max(
            r["along"], r["touched_along"] if r["touched_along"] is not None else r["along"]) >= MIN_TRAVEL
    return out


def run_budge_sim(exe, folder, dt, iterations):
    r = subprocess.run([exe, "replay", folder, "--dt", repr(dt), "--iterations", str(iterations)],
                       check=True, capture_output=True, text=True)
    return {c["name"]: c for c in json.loads(r.stdout)["cases"]}


SETS = ["stalled-broken", "control", "stalled-held"]


def mostly_up(force):
    """validate's words for a stall's force: up more than back along the push."""
    return force is not None and force[2] > -force[0]


def report(a, cases, settings, results, files, load_start, load):
    """The tables, in markdown on stdout."""
    cols = [(e, dt, n) for e, grid in settings.items() for dt, n in grid]
    pb = [k for k in cols if k[0] == "pybullet"]
    # A case whose target moved in pybullet's presettle does not start from rapier's state.
    moved = {c["name"] for c in cases if pb and results[pb[0]][c["name"]]["presettle_drift"] > a.drift}
    kept = [c for c in cases if c["name"] not in moved]
    print("# Validate's truth stalls in pybullet and budge-sim\n")
    print(f"{len(cases)} pushes from identical states, pybullet {p.getAPIVersion()} (3.2.7), presettle "
          f"{a.presettle:g} s, convex pieces shrunk by {1e3 * a.margin:g} mm ({files.thin} of {files.pieces} "
          f"too thin for it, shrunk by 90 % of their inscribed radius); {os.cpu_count()} cores; load average (1 / 5 / 15 min) at the start "
          f"{load_start[0]:.1f} / {load_start[1]:.1f} / {load_start[2]:.1f}, at the end "
          f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}. {len(moved)} whose target drifted more than "
          f"{1e3 * a.drift:g} mm in pybullet's presettle (at its first setting) are left out: "
          f"{', '.join(sorted(moved)) or 'none'}.\n")
    print("Per set: pushes stalled at 5 N / pushes whose target moved >= min_push_travel less 1 mm "
          "(validate's travel promise held).\n")
    print("| set | pushes | journal | " + " | ".join(f"{e} 1/{round(1 / dt)} s, {n}" for e, dt, n in cols) + " |")
    print("|---|---|---|" + "---|" * len(cols))
    for s in SETS:
        for arm in ["truth-seen", "truth-held"]:
            names = [c["name"] for c in kept if c["journal"]["set"] == s and c["journal"]["arm"] == arm]
            if not names:
                continue
            j = [c["journal"] for c in kept if c["name"] in names]
            row = [f"{sum(results[k][m]['stalled'] for m in names)} / {sum(results[k][m]['travel_held'] for m in names)}"
                   for k in cols]
            print(f"| {s}, {arm.removeprefix('truth-')} | {len(names)} | {sum(x['stalled'] for x in j)} / "
                  f"{sum(x['travel_held'] for x in j)} | " + " | ".join(row) + " |")
    print()
    broken = [c["name"] for c in kept if c["journal"]["set"] == "stalled-broken"]
    print(f"The {len(broken)} stalled travel breaks (both arms), by what each setting did with them: "
          "stalled and broke / stalled, held / ran on, broke / ran on, held; of its stalls, force mostly up.\n")
    print("| setting | stalled, broken | stalled, held | ran, broken | ran, held | stalls mostly up |")
    print("|---|---|---|---|---|---|")
    for k in cols:
        r = [results[k][m] for m in broken]
        q = [sum(x["stalled"] == st and x["travel_held"] == h for x in r) for st, h in
             [(True, False), (True, True), (False, False), (False, True)]]
        up = sum(mostly_up(x["stall_force"]) for x in r if x["stalled"])
        print(f"| {k[0]} 1/{round(1 / k[1])} s, {k[2]} | " + " | ".join(map(str, q)) + f" | {up} |")
    print()
    for k in cols:
        r = results[k]
        if k[0] == "budge-sim":
            same = sum(x.get("as_journal", False) for x in r.values())
            print(f"- budge-sim 1/{round(1 / k[1])} s, {k[2]}: {same} of {len(cases)} pushes as the journal recorded them")
        cpu = sum(x.get("cpu", x.get("cpu_seconds", 0.0)) for x in r.values())
        line = f"- {k[0]} 1/{round(1 / k[1])} s, {k[2]}: CPU {cpu:.0f} s"
        if k[0] == "pybullet":
            along = max(x["track_along"] for m, x in r.items() if m not in moved)
            up = max(x["track_up"] for m, x in r.items() if m not in moved)
            line += f"; pusher tracking error while pushing at most {1e3 * along:.2f} mm along, {1e3 * up:.2f} mm up"
            sc = [x["stall_contacts"] for m, x in r.items() if m not in moved and x["stall_contacts"]]
            if sc:
                depth = sorted(x["depth"] for x in sc)
                bottom = sum(x["bottom_share"] > 0.5 for x in sc)
                line += (f"; at its {len(sc)} stalls along the push the deepest contact {1e3 * depth[len(depth) // 2]:.1f} mm "
                         f"(median, largest {1e3 * depth[-1]:.1f} mm), most normal force on the bottom face in {bottom}")
        print(line)
    if pb:
        r = results[pb[0]]
        drift = sorted(x["presettle_drift"] for x in r.values())
        dz = sorted(x["presettle_dz"] for x in r.values())
        print(f"- pybullet presettle (target, {len(drift)} pushes): horizontal drift median "
              f"{1e3 * drift[len(drift) // 2]:.2f} mm, largest {1e3 * drift[-1]:.2f} mm; height change median "
              f"{1e3 * dz[len(dz) // 2]:+.2f} mm, range {1e3 * dz[0]:+.2f} to {1e3 * dz[-1]:+.2f} mm")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", required=True,
                    help="ARM=DIR: a truth validate run folder, ARM truth-seen (seed 1) or truth-held (seed 2)")
    ap.add_argument("--controls", type=int, default=20, help="pushes that kept every promise unstalled, per run")
    ap.add_argument("--stalled-held", type=int, default=20, help="stalled pushes that kept every promise, per run")
    ap.add_argument("--cases", help="keep the rebuilt cases in this folder (reused when it has cases.json)")
    ap.add_argument("--presettle", type=float, default=0.5, help="pybullet settles this long first, seconds")
    ap.add_argument("--limit", type=int, default=0, help="only the first N cases of each set and arm (0: all)")
    ap.add_argument("--rapier", default=",".join(f"{round(1 / dt)}:{n}" for dt, n in RAPIER),
                    help="budge-sim settings HZ:SUBSTEPS,...")
    ap.add_argument("--pybullet", default=",".join(f"{round(1 / dt)}:{n}" for dt, n in PYBULLET),
                    help="pybullet settings HZ:ITERATIONS,...")
    ap.add_argument("--margin", type=float, default=PYBULLET_MESH_MARGIN,
                    help="shrink every convex piece by this (pybullet's mesh collision margin), metres")
    ap.add_argument("--drift", type=float, default=2e-3,
                    help="a case whose target drifts more than this in pybullet's presettle is counted apart, metres")
    ap.add_argument("--json", help="also write every case's result here")
    ap.add_argument("--raise-at-once", action="store_true",
                    help="pybullet's pusher is raised at once through its contacts (budge-sim before the release)")
    a = ap.parse_args()
    exe = ma.example_binary()
    settings = {
        "budge-sim": [(1 / float(h), int(n)) for h, n in (s.split(":") for s in a.rapier.split(",") if s)],
        "pybullet": [(1 / float(h), int(n)) for h, n in (s.split(":") for s in a.pybullet.split(",") if s)],
    }
    load_start = os.getloadavg()
    p.connect(p.DIRECT)
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = a.cases or os.path.join(tmp, "cases")
        if not os.path.exists(os.path.join(folder, "cases.json")):
            runs = [x for r in a.run for x in ("--run", r)]
            subprocess.run([exe, "journal", *runs, "--controls", str(a.controls), "--stalled-held",
                            str(a.stalled_held), "--out", folder], check=True, capture_output=True)
        cases = json.load(open(os.path.join(folder, "cases.json")))
        if a.limit:
            kept, seen = [], {}
            for c in cases:
                k = (c["journal"]["set"], c["journal"]["arm"])
                seen[k] = seen.get(k, 0) + 1
                if seen[k] <= a.limit:
                    kept.append(c)
            cases = kept
            # A folder of its own, so a kept --cases folder keeps every case.
            limited = os.path.join(tmp, "limited")
            os.makedirs(limited)
            for h in {c["heap_file"] for c in cases}:
                os.symlink(os.path.abspath(os.path.join(folder, h)), os.path.join(limited, h))
            with open(os.path.join(limited, "cases.json"), "w") as f:
                json.dump(cases, f)
            folder = limited
        files = Bodies(tmp, cases, a.margin)
        for e, grid in settings.items():
            for dt, n in grid:
                t = time.time()
                if e == "budge-sim":
                    results[(e, dt, n)] = run_budge_sim(exe, folder, dt, n)
                else:
                    results[(e, dt, n)] = run_pybullet(cases, files, dt, n, a.presettle, a.raise_at_once)
                print(f"{e} dt 1/{round(1 / dt)} it {n}: {time.time() - t:.0f} s", file=sys.stderr)

    report(a, cases, settings, results, files, load_start, os.getloadavg())
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"cases": [c["journal"] | {"name": c["name"]} for c in cases],
                       "results": {f"{e} {dt} {n}": r for (e, dt, n), r in results.items()}}, f, indent=1)


if __name__ == "__main__":
    main()
