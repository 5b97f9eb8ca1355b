#!/usr/bin/env python3
"""Checks budge-grasp's Ferrari-Canny epsilon against qhull (through scipy), the hull Dex-Net's
`PointGraspMetrics3D.ferrari_canny_L1` uses.

Reads the JSON lines of `cargo run --release -p budge-grasp --example epsilon_wrenches` on
standard input. For each wrench set, epsilon is recomputed as Dex-Net does: 0 when qhull cannot
build the hull (a set spanning fewer than 6 dimensions) or when the origin is not inside it,
else the smallest distance from the origin to a facet. Exits 1 when any value differs by
more than 1e-9 + 1e-6 * epsilon.

    cargo run --release -p budge-grasp --example epsilon_wrenches \
      | python3 sim-harness/scripts/ferrari-canny-crosscheck.py

Needs numpy and scipy (a virtual environment with `pip install numpy scipy` will do).
"""
import json
import sys

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def qhull_epsilon(wrenches):
    points = np.asarray(wrenches, dtype=float)
    try:
        hull = ConvexHull(points)
    except QhullError:
        return 0.0
    # Each facet row is (n, b) with n.x + b <= 0 inside and n of unit length, so the origin's
    # distance to that facet's plane is -b (negative when the origin is outside).
    return max(0.0, float(np.min(-hull.equations[:, -1])))


def main():
    worst, count, bad, positive = 0.0, 0, 0, 0
    for line in sys.stdin:
        if not line.strip():
            continue
        row = json.loads(line)
        ours, theirs = row["epsilon"], qhull_epsilon(row["wrenches"])
        diff = abs(ours - theirs)
        worst = max(worst, diff)
        count += 1
        positive += theirs > 0.0
        if diff > 1e-9 + 1e-6 * theirs:
            bad += 1
            print(f"object {row['object']} mu {row['friction']}: ours {ours}, qhull {theirs}",
                  file=sys.stderr)
    print(f"{count} wrench sets ({positive} with epsilon > 0): largest |ours - qhull| = "
          f"{worst:.3e}, {bad} beyond tolerance")
    if count == 0 or bad:
        sys.exit(1)


if __name__ == "__main__":
    main()
