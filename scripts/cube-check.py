#!/usr/bin/env python3
"""The README's cube check: budge-sim against pybullet 3.2.7 on the two 5 cm cube pushes
(10 cm past contact, centred and 1.5 cm off centre), each engine at its default settings
(budge-sim dt 1/240 s, 10 substeps; pybullet dt 1/240 s, 50 iterations), side by side.

The cases, the two engines' runs and the pose comparison are those of
`scripts/matched-accuracy.py` (same states, friction 0.5 everywhere, pybullet given rapier's
masses and centres of mass, a fixed simulated second after the pusher leaves), without its grid.
Exits 1 when a cube ends more than 5 mm or 2 degrees of yaw from pybullet's.

    python3 scripts/cube-check.py

Needs `pip install pybullet==3.2.7 numpy scipy` and a release build of the example
(`cargo build --release -p budge-sim --example engine_accuracy`, done here when absent).
"""

import importlib.util
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("matched_accuracy", os.path.join(HERE, "matched-accuracy.py"))
ma = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ma)

POS_MM, YAW_DEG = 5.0, 2.0


def main():
    exe = ma.example_binary()
    ma.p.connect(ma.p.DIRECT)
    with tempfile.TemporaryDirectory() as tmp:
        folder = os.path.join(tmp, "cases")
        subprocess.run([exe, "cases", "--heaps", "0", "--out", folder], check=True, capture_output=True)
        cases = [c for c in json.load(open(os.path.join(folder, "cases.json"))) if ma.GROUPS["cube"](c["name"])]
        files = ma.PieceFiles(tmp, cases)
        rapier = ma.run_budge_sim(exe, folder, *ma.DEFAULTS["budge-sim"])
        bullet = ma.run_pybullet(cases, files, *ma.DEFAULTS["pybullet"])
    print("| push | x budge-sim - pybullet (mm) | y (mm) | yaw budge-sim / pybullet (°) |")
    print("| --- | --- | --- | --- |")
    ok = True
    for r, b in zip(rapier, bullet):
        if not ma.GROUPS["cube"](r["name"]):
            continue
        d = 1000 * (r["poses"][0][0] - b["poses"][0][0])
        yr, yb = ma.yaw_deg(r["poses"][0][1]), ma.yaw_deg(b["poses"][0][1])
        print(f"| {r['name']} | {d[0]:+.2f} | {d[1]:+.2f} | {yr:+.2f} / {yb:+.2f} |")
        ok &= float((d[0] ** 2 + d[1] ** 2) ** 0.5) <= POS_MM and abs(yr - yb) <= YAW_DEG
    print(f"within {POS_MM:g} mm and {YAW_DEG:g} degrees: {'yes' if ok else 'NO'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
