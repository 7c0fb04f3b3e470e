#!/usr/bin/env python3
"""Writes grid_thousand.json and grid_ten.json: one image drawn by 1,000 objects and by 10.

grid_thousand is a 10x10x10 grid of separate spheres. grid_ten stacks ten SphereGrid objects
(samples/custom/sphere_grid.glsl, 100 spheres at the cost of one each) at the same heights with
the same materials, so the two scenes are the same field and render the same image: the bench's
cost per sample of one against the other is the cost of the object count alone."""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
SPACING, RADIUS = 0.5, 0.18
HEIGHTS = [0.2 + 0.45 * j for j in range(10)]


def header():
    return {
        "procsdf": 1,
        "camera": {"position": [6, 4, 8], "target": [0, 2.2, 0], "fov_y": 45},
        "world": {"sky_top": [0.5, 0.7, 1.0], "sky_bottom": [1, 1, 1]},
        "render": {"max_bounces": 4, "seed": 1},
        "materials": {
            "m0": {"type": "diffuse", "color": [0.8, 0.3, 0.2]},
            "m1": {"type": "diffuse", "color": [0.2, 0.5, 0.8]},
            "m2": {"type": "diffuse", "color": [0.3, 0.7, 0.3]},
            "m3": {"type": "diffuse", "color": [0.8, 0.8, 0.3]},
        },
    }


def write(name, scene):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(scene, f, separators=(", ", ": "))
        f.write("\n")


def thousand():
    s = header()
    nodes = {"ball": {"type": "sphere", "radius": RADIUS}}
    objects = []
    i = 0
    for x in range(10):
        for z in range(10):
            for j, y in enumerate(HEIGHTS):
                n = "b%d" % i
                nodes[n] = {"type": "translate", "input": "ball",
                            "offset": [round((x - 4.5) * SPACING, 6), round(y, 6), round((z - 4.5) * SPACING, 6)]}
                nodes[n + "_obj"] = {"type": "object", "input": n, "material": "m%d" % (j % 4)}
                objects.append(n + "_obj")
                i += 1
    s["nodes"] = nodes
    s["objects"] = objects
    return s


def ten():
    s = header()
    s["custom"] = ["../custom/sphere_grid.glsl"]
    nodes = {"layer": {"type": "SphereGrid", "spacing": SPACING, "radius": RADIUS}}
    objects = []
    for j, y in enumerate(HEIGHTS):
        n = "l%d" % j
        nodes[n] = {"type": "translate", "input": "layer", "offset": [0.0, round(y, 6), 0.0]}
        nodes[n + "_obj"] = {"type": "object", "input": n, "material": "m%d" % (j % 4)}
        objects.append(n + "_obj")
    s["nodes"] = nodes
    s["objects"] = objects
    return s


write("grid_thousand.json", thousand())
write("grid_ten.json", ten())
