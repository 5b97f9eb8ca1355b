#!/usr/bin/env python3
"""The paper's simulator on budge-sim's benchmark, for a same-machine ratio.

Mirrors `cargo bench -p budge-sim --bench heap_push`: a heap of N of the bundled meshes
(sim-harness/assets/random, each OBJ group a convex piece, longest side 4-8 cm, density
800 kg/m^3, friction ~ N(0.5, 0.1)), dropped over the central half of the 0.50 x 0.40 m tote
10 cm apart in height, settled (every object below 1 cm/s and 0.1 rad/s for 12 steps, cap 6 s),
pushed once by a 2.0 x 1.6 x 4.5 cm closed-gripper box 16 cm along +x through object 0 at 1 cm
(lowered and raised at 0.5 m/s, pushed at 0.2 m/s), and settled again. pybullet 3.2.7 defaults:
dt 1/240 s, 50 solver iterations, one thread. The pusher is a dynamic box held by a fixed
constraint that is moved every step (pybullet's usual kinematic stand-in).

Prints the mean CPU time per heap (time.process_time) and the number of objects that escaped
or sank. Needs `pip install pybullet==3.2.7 numpy scipy`; not part of CI.

    python3 scripts/pybullet-heap-push.py --heaps 20 --objects 5
"""

import argparse
import math
import os
import random
import statistics
import tempfile
import time

import numpy as np
import pybullet as p
from scipy.spatial import ConvexHull

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "sim-harness", "assets")
BIN = (0.0, 0.0, 0.50, 0.40)
WALL_H, WALL_T = 0.12, 0.02
DT = 1.0 / 240.0
PUSHER = (0.016, 0.020, 0.045)  # thickness (along the push), width, height


def load_pieces(path):
    """OBJ groups as vertex arrays, bounding box centred, longest side 1 (as budge-sim does)."""
    pieces, cur, verts = [], [], []
    for line in open(path):
        if line.startswith("o ") or line.startswith("g "):
            if cur:
                pieces.append(cur)
            cur = []
        elif line.startswith("v "):
            v = [float(x) for x in line.split()[1:4]]
            verts.append(v)
            cur.append(v)
    if cur:
        pieces.append(cur)
    pieces = [np.array(pc) for pc in pieces if len(pc) >= 4]
    allv = np.vstack(pieces)
    lo, hi = allv.min(0), allv.max(0)
    c, s = 0.5 * (lo + hi), (hi - lo).max()
    return [(pc - c) / s for pc in pieces]


class Library:
    def __init__(self, tmp):
        d = os.path.join(ROOT, "random")
        self.names = sorted(f[:-4] for f in os.listdir(d) if f.endswith(".obj"))
        self.tmp = tmp
        self.cache = {}

    def unit(self, name):
        if name not in self.cache:
            files, vols, pts = [], [], []
            for k, pc in enumerate(load_pieces(os.path.join(ROOT, "random", name + ".obj"))):
                try:
                    hull = ConvexHull(pc)
                except Exception:
                    continue  # flat piece: no volume, as budge-sim skips it
                f = os.path.join(self.tmp, f"{name}_{k}.obj")
                with open(f, "w") as out:
                    for v in pc[hull.vertices]:
                        out.write("v %.9f %.9f %.9f\n" % tuple(v))
                    idx = {int(v): i + 1 for i, v in enumerate(hull.vertices)}
                    for tri in hull.simplices:
                        out.write("f %d %d %d\n" % tuple(idx[int(t)] for t in tri))
                files.append(f)
                vols.append(hull.volume)
                pts.append(pc[hull.vertices])
            self.cache[name] = (files, sum(vols), np.vstack(pts))
        return self.cache[name]


def make_bin():
    x0, y0, x1, y1 = BIN
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    hx, hy = 0.5 * (x1 - x0) + WALL_T, 0.5 * (y1 - y0) + WALL_T
    boxes = [
        ((cx, cy, -0.05), (hx, hy, 0.05)),
        ((x0 - 0.5 * WALL_T, cy, 0.5 * WALL_H), (0.5 * WALL_T, hy, 0.5 * WALL_H)),
        ((x1 + 0.5 * WALL_T, cy, 0.5 * WALL_H), (0.5 * WALL_T, hy, 0.5 * WALL_H)),
        ((cx, y0 - 0.5 * WALL_T, 0.5 * WALL_H), (hx, 0.5 * WALL_T, 0.5 * WALL_H)),
        ((cx, y1 + 0.5 * WALL_T, 0.5 * WALL_H), (hx, 0.5 * WALL_T, 0.5 * WALL_H)),
    ]
    for pos, half in boxes:
        s = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        b = p.createMultiBody(0, s, basePosition=pos)
        p.changeDynamics(b, -1, lateralFriction=0.5)


def random_rotation(rng):
    u1, u2, u3 = rng.random(), rng.random() * 2 * math.pi, rng.random() * 2 * math.pi
    a, b = math.sqrt(1 - u1), math.sqrt(u1)
    return [a * math.sin(u2), a * math.cos(u2), b * math.sin(u3), b * math.cos(u3)]


def at_rest(bodies):
    for b in bodies:
        v, w = p.getBaseVelocity(b)
        if np.linalg.norm(v) >= 1e-2 or np.linalg.norm(w) >= 1e-1:
            return False
    return True


def settle(bodies, cap=240 * 6, rest_steps=12):
    quiet = 0
    for k in range(cap):
        p.stepSimulation()
        quiet = quiet + 1 if at_rest(bodies) else 0
        if quiet >= rest_steps:
            return k + 1, True
    return cap, False


def heap_and_push(lib, n, seed):
    rng = random.Random(seed)
    p.resetSimulation()
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=DT)  # numSolverIterations stays at its default, 50
    make_bin()
    mu = min(max(rng.gauss(0.5, 0.1), 0.2), 0.9)
    x0, y0, x1, y1 = BIN
    bodies, hulls = [], []
    for i in range(n):
        name = rng.choice(lib.names)
        size = rng.uniform(0.04, 0.08)
        files, unit_vol, unit_pts = lib.unit(name)
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_MESH] * len(files),
            fileNames=files,
            meshScales=[[size] * 3] * len(files),
        )
        pos = (
            0.5 * (x0 + x1) + rng.uniform(-0.125, 0.125),
            0.5 * (y0 + y1) + rng.uniform(-0.1, 0.1),
            0.10 + 0.10 * i,
        )
        b = p.createMultiBody(800.0 * unit_vol * size**3, shape, basePosition=pos,
                              baseOrientation=random_rotation(rng))
        p.changeDynamics(b, -1, lateralFriction=mu)
        bodies.append(b)
        hulls.append(unit_pts * size)
    heap_steps, ok1 = settle(bodies)

    # Push 16 cm along +x through object 0 at 1 cm, the pusher lowered from above the walls.
    (ox, oy, _), _ = p.getBasePositionAndOrientation(bodies[0])
    half = (0.5 * PUSHER[0], 0.5 * PUSHER[1], 0.5 * PUSHER[2])
    z_push, z_high = 0.01 + half[2], WALL_H + 0.01 + half[2]
    s = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
    pusher = p.createMultiBody(1.0, s, basePosition=(ox - 0.08, oy, z_high))
    p.changeDynamics(pusher, -1, lateralFriction=0.5)
    c = p.createConstraint(pusher, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                           [ox - 0.08, oy, z_high])

    def move(a, b, speed):
        steps = max(1, math.ceil(math.dist(a, b) / (speed * DT)))
        for k in range(1, steps + 1):
            t = k / steps
            p.changeConstraint(c, [a[i] + t * (b[i] - a[i]) for i in range(3)], maxForce=1000)
            p.stepSimulation()
        return steps

    m = move((ox - 0.08, oy, z_high), (ox - 0.08, oy, z_push), 0.5)
    m += move((ox - 0.08, oy, z_push), (ox + 0.08, oy, z_push), 0.2)
    m += move((ox + 0.08, oy, z_push), (ox + 0.08, oy, z_high), 0.5)
    p.removeConstraint(c)
    p.removeBody(pusher)
    push_steps, ok2 = settle(bodies)

    lost = 0
    for b, pts in zip(bodies, hulls):
        # Lowest hull vertex in the world (pybullet's AABBs carry margins of centimetres).
        (x, y, z), q = p.getBasePositionAndOrientation(b)
        r = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        low = z + (pts @ r.T)[:, 2].min()
        if not (x0 < x < x1 and y0 < y < y1 and low < WALL_H) or low < -0.003:
            lost += 1
    return lost, (not ok1) + (not ok2), heap_steps, m + push_steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heaps", type=int, default=20)
    ap.add_argument("--objects", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1000)
    a = ap.parse_args()
    p.connect(p.DIRECT)
    with tempfile.TemporaryDirectory() as tmp:
        lib = Library(tmp)
        for name in lib.names:  # hulls once, outside the timing (budge-sim caches them too)
            lib.unit(name)
        cpu, lost, unsettled, steps = [], 0, 0, []
        for h in range(a.heaps):
            t = time.process_time()
            l, u, hs, ps = heap_and_push(lib, a.objects, a.seed + h)
            cpu.append(time.process_time() - t)
            lost, unsettled = lost + l, unsettled + u
            steps.append((hs, ps))
    print(
        f"pybullet {p.getAPIVersion()} heap_push/{a.objects}: dt 1/240 s, 50 solver iterations; "
        f"over {a.heaps} heaps: {lost} objects escaped or sank, {unsettled} settles hit the cap; "
        f"mean CPU {statistics.mean(cpu):.3f} s, median {statistics.median(cpu):.3f} s per heap; "
        f"mean steps settle {statistics.mean(s[0] for s in steps):.0f}, "
        f"push + settle {statistics.mean(s[1] for s in steps):.0f}"
    )


if __name__ == "__main__":
    main()
