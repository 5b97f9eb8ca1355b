#!/usr/bin/env python3
"""Writes the committed fuzz seed corpora under fuzz/seeds/<target>/ (deterministic).

plan_bytes: scenes of firmware/corpus/scenes.bin re-encoded in the target's raw layout, plus a
few quantised in-bin scenes. ply, pcd, tiff: small PhoXi-like organised scans with invalid
pixels in every encoding the readers take. scene_json: the shipped example and variants.
usage: scripts/fuzz-seeds.py
"""
import json
import os
import random
import struct

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
SEEDS = os.path.join(ROOT, "fuzz", "seeds")


def write(target, name, data):
    d = os.path.join(SEEDS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def corpus_scenes():
    with open(os.path.join(ROOT, "firmware", "corpus", "scenes.bin"), "rb") as f:
        b = f.read()
    assert b[:8] == b"BUDGECRP" and struct.unpack_from("<H", b, 8)[0] == 1
    count = struct.unpack_from("<I", b, 12)[0]
    off = 16
    for _ in range(count):
        kind, seed = struct.unpack_from("<IQ", b, off)
        off += 12
        floats = struct.unpack_from("<8f", b, off)
        raw = b[off:off + 32]
        off += 32
        n = struct.unpack_from("<I", b, off)[0]
        off += 4
        clusters = []
        for _ in range(n):
            m = struct.unpack_from("<I", b, off)[0]
            off += 4
            clusters.append(b[off:off + 12 * m])
            off += 12 * m
        yield kind, seed, raw, clusters


def plan_seeds():
    for i, (kind, seed, raw, clusters) in enumerate(corpus_scenes()):
        if i % 8:
            continue
        # flags: raw bin and pusher, raw points, u16 point counts.
        out = bytes([1 | 2 | 4]) + struct.pack("<Q", seed) + raw
        for c in clusters:
            out += struct.pack("<H", len(c) // 12) + c
        write("plan_bytes", f"corpus-{i:03}", out)
    rng = random.Random(5)
    for i in range(6):
        # Quantised: bin from 16-bit fractions, default pusher, clusters of u8 counts.
        out = bytes([0]) + struct.pack("<Q", i)
        out += struct.pack("<4H", 32768, 32768, 20000 + 3000 * i, 18000 + 2000 * i)
        out += struct.pack("<H", 30000) + bytes([1])
        for _ in range(3 + i):
            cx, cy = rng.randrange(8000, 57000), rng.randrange(8000, 57000)
            pts = [(cx + rng.randrange(-3000, 3000), cy + rng.randrange(-3000, 3000),
                    rng.randrange(3000, 9000)) for _ in range(12)]
            out += bytes([len(pts)]) + b"".join(struct.pack("<3H", *p) for p in pts)
        write("plan_bytes", f"quantised-{i}", out)


def raster(w=6, h=4):
    """A small organised scan (mm): a box on a floor 800 mm away, two invalid pixels."""
    pts = []
    for r in range(h):
        for c in range(w):
            z = 800.0 - (60.0 if 1 <= c <= 3 and 1 <= r <= 2 else 0.0)
            x, y = (c - w / 2) * 2.0 * z / 1000.0, (r - h / 2) * 2.0 * z / 1000.0
            pts.append((0.0, 0.0, 0.0) if (r, c) in ((0, 0), (2, 4)) else (x, y, z))
    return w, h, pts


def ply_seeds():
    w, h, pts = raster()
    props = ["x", "y", "z", "nx", "ny", "nz", "Confidence32"]
    for enc in ("ascii", "binary_little_endian"):
        head = [f"ply", f"format {enc} 1.0",
                f"comment Photoneo PLY PointCloud ( Width = {w}; Height = {h})",
                f"element vertex {len(pts)}"]
        head += [f"property float {p}" for p in props]
        head += ["element camera_matrix 1"] + [f"property double cm{i}" for i in range(9)]
        head += ["element phoxi_frame_params 1", "property uint32 frame_width",
                 "property uint32 frame_height", "end_header"]
        body = b""
        text = ""
        for p in pts:
            vals = list(p) + [0.0, 0.0, -1.0, 10.0]
            if enc == "ascii":
                text += " ".join(f"{v:g}" for v in vals) + "\n"
            else:
                body += struct.pack("<7f", *vals)
        k = [1000.0, 0.0, w / 2, 0.0, 1000.0, h / 2, 0.0, 0.0, 1.0]
        if enc == "ascii":
            text += " ".join(f"{v:g}" for v in k) + "\n" + f"{w} {h}\n"
            data = ("\n".join(head) + "\n" + text).encode()
        else:
            body += struct.pack("<9d", *k) + struct.pack("<2I", w, h)
            data = ("\n".join(head) + "\n").encode() + body
        write("ply", f"phoxi-{enc}.ply", data)
    valid = [p for p in pts if p != (0.0, 0.0, 0.0)]
    plain = ["ply", "format ascii 1.0", f"element vertex {len(valid)}",
             "property float x", "property float y", "property float z", "end_header"]
    write("ply", "plain-ascii.ply",
          "\n".join(plain) + "\n" + "".join(f"{x:g} {y:g} {z:g}\n" for x, y, z in valid))


def lzf_literal(data):
    """LZF with literal runs only (control byte n < 32: n + 1 literal bytes): valid LZF."""
    out = b""
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out += bytes([len(chunk) - 1]) + chunk
    return out


def pcd_seeds():
    w, h, pts = raster()
    pts = [(float("nan"),) * 3 if p == (0.0, 0.0, 0.0) else p for p in pts]
    for enc in ("ascii", "binary", "binary_compressed"):
        head = ["# .PCD v0.7 - Point Cloud Data file format", "VERSION 0.7", "FIELDS x y z",
                "SIZE 4 4 4", "TYPE F F F", "COUNT 1 1 1", f"WIDTH {w}", f"HEIGHT {h}",
                "VIEWPOINT 0 0 0 1 0 0 0", f"POINTS {len(pts)}", f"DATA {enc}"]
        head = ("\n".join(head) + "\n").encode()
        if enc == "ascii":
            body = "".join(" ".join("nan" if v != v else f"{v / 1000:g}" for v in p) + "\n"
                           for p in pts).encode()
        elif enc == "binary":
            body = b"".join(struct.pack("<3f", *(v / 1000 for v in p)) for p in pts)
        else:
            soa = b"".join(struct.pack(f"<{len(pts)}f", *(p[k] / 1000 for p in pts))
                           for k in range(3))
            comp = lzf_literal(soa)
            body = struct.pack("<II", len(comp), len(soa)) + comp
        write("pcd", f"organised-{enc}.pcd", head + body)


def tiff_seed(w, h, values):
    """Baseline little-endian TIFF, one strip of 32-bit IEEE floats."""
    data = struct.pack(f"<{w * h}f", *values)
    tags = [(256, 4, w), (257, 4, h), (258, 3, 32), (259, 3, 1), (262, 3, 1),
            (273, 4, 0), (277, 3, 1), (278, 4, h), (279, 4, len(data)), (339, 3, 3)]
    ifd_off = 8
    data_off = ifd_off + 2 + 12 * len(tags) + 4
    ifd = struct.pack("<H", len(tags))
    for tag, typ, val in tags:
        if tag == 273:
            val = data_off
        if typ == 3:
            ifd += struct.pack("<HHIHH", tag, typ, 1, val, 0)
        else:
            ifd += struct.pack("<HHII", tag, typ, 1, val)
    ifd += struct.pack("<I", 0)
    return b"II*\x00" + struct.pack("<I", ifd_off) + ifd + data


def tiff_seeds():
    w, h, pts = raster(8, 6)
    write("tiff", "depth-mm.tif", tiff_seed(w, h, [p[2] for p in pts]))
    write("tiff", "confidence.tif", tiff_seed(w, h, [(i % 5) * 10.0 for i in range(w * h)]))


def scene_seeds():
    with open(os.path.join(ROOT, "examples", "tote.json")) as f:
        tote = json.load(f)
    write("scene_json", "tote.json", json.dumps(tote))
    small = {"version": 1, "bin": {"min": [0.0, 0.0], "max": [0.3, 0.2], "wall_height": 0.1},
             "clusters": [{"points": [[0.05, 0.05, 0.02], [0.08, 0.05, 0.02], [0.06, 0.09, 0.03]]},
                          {"points": [[0.2, 0.1, 0.02], [0.24, 0.1, 0.02], [0.22, 0.15, 0.04]]}]}
    write("scene_json", "two-clusters.json", json.dumps(small))
    small["pusher"] = {"width": 0.02, "thickness": 0.016, "height": 0.045}
    small["clusters"].append({"points": [[0.29, 0.19, 0.01], [0.3, 0.2, 0.01]]})
    write("scene_json", "corner-pusher.json", json.dumps(small))


if __name__ == "__main__":
    plan_seeds()
    ply_seeds()
    pcd_seeds()
    tiff_seeds()
    scene_seeds()
    for t in sorted(os.listdir(SEEDS)):
        print(t, len(os.listdir(os.path.join(SEEDS, t))))
