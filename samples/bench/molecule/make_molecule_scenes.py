#!/usr/bin/env python3
"""Writes the molecule scenes: N spheres smooth-unioned into one object, N = 10, 100, 1,000 and
10,000, all with the same look: the spheres' centres fill the same ball, and their radii and the
blend shrink as N grows (the volume the spheres cover stays alike), so the blob fills the same
part of the image and a ray takes about as many steps at every N. The bench's cost per sample of
one against another is the cost of the primitive count inside one shape.

molecule_N.json writes the union as one n-ary smooth_union; with --chains, also
chain/molecule_chain_N.json (not kept in the repository) as a left-deep chain of N - 1 binary
smooth unions, as the shape's authors wrote theirs (the same function: a left-deep chain of
smooth unions is exactly the n-ary left fold).

    python3 samples/bench/molecule/make_molecule_scenes.py [--chains]
"""
import json
import math
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
COUNTS = [10, 100, 1000, 10000]
BALL = 1.0  # the centres' ball, about (0, 1.2, 0)
FILL = 0.9  # the spheres' volume over the ball's, before their overlap


def header():
    return {
        "procsdf": 1,
        "camera": {"position": [0, 1.6, 4.2], "target": [0, 1.2, 0], "fov_y": 40},
        "world": {"sky_top": [0.5, 0.7, 1.0], "sky_bottom": [1, 1, 1]},
        "render": {"max_bounces": 4, "seed": 1},
        "materials": {
            "blob": {"type": "diffuse", "color": [0.75, 0.45, 0.3]},
            "floor": {"type": "diffuse", "color": [0.6, 0.6, 0.6]},
        },
    }


def spheres(n):
    rng = random.Random(1000 + n)
    radius = BALL * (FILL / n) ** (1.0 / 3.0)
    out = []
    while len(out) < n:
        p = [rng.uniform(-1, 1) for _ in range(3)]
        if sum(c * c for c in p) > 1:
            continue
        r = radius * rng.uniform(0.8, 1.2)
        out.append(([round(BALL * p[0], 6), round(1.2 + BALL * p[1], 6), round(BALL * p[2], 6)], round(r, 6)))
    return out, round(0.5 * radius, 6)


def scene(n, chain):
    s = header()
    balls, k = spheres(n)
    nodes = {}
    names = []
    for i, (c, r) in enumerate(balls):
        nodes["s%d" % i] = {"type": "sphere", "radius": r}
        nodes["a%d" % i] = {"type": "translate", "input": "s%d" % i, "offset": c}
        names.append("a%d" % i)
    if chain:
        prev = names[0]
        for i in range(1, n):
            nodes["u%d" % i] = {"type": "smooth_union", "inputs": [prev, names[i]], "k": k}
            prev = "u%d" % i
        top = prev
    else:
        nodes["blob"] = {"type": "smooth_union", "inputs": names, "k": k}
        top = "blob"
    nodes["molecule"] = {"type": "object", "input": top, "material": "blob"}
    nodes["ground"] = {"type": "plane", "normal": [0, 1, 0], "offset": 0}
    nodes["floor"] = {"type": "object", "input": "ground", "material": "floor"}
    s["nodes"] = nodes
    s["objects"] = ["molecule", "floor"]
    return s


def write(path, s):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(s, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    for n in COUNTS:
        write(os.path.join(HERE, "molecule_%d.json" % n), scene(n, False))
        if "--chains" in sys.argv:
            write(os.path.join(HERE, "chain", "molecule_chain_%d.json" % n), scene(n, True))
