#!/usr/bin/env python3
"""Equal time against ProcSDF's figures (docs/PERFORMANCE.md, "Equal time against ProcSDF").

For each scene: the samples procsdf takes in ProcSDF's time for 10 samples at 400x400 (the
fastest of three renders at each count), and that render's noise (RMSE against procsdf's own
converged image) and error (RMSE against the truth: the converged image of a fixed hit
threshold, plain steps and every pixel every sample). RMSE is over the linear colour values of
.pfm files. Usage: scripts/equal-time.py PROCSDF WORKDIR [CONVERGED_SAMPLES]; WORKDIR must exist.
"""
import json, math, os, re, struct, subprocess, sys

PROCSDF, WORK = sys.argv[1], sys.argv[2]
CONVERGED = int(sys.argv[3]) if len(sys.argv) > 3 else 2048
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "tests", "data", "procsdf-v1")  # ProcSDF's own project files
# scene, ProcSDF's seconds for 10 samples (fastest of 12), its noise RMSE against its own converged image
SCENES = [
    (os.path.join(ROOT, "samples/bench/equal_time/default_sphere.json"), 0.173, 0.0067),
    (os.path.join(ROOT, "samples/bench/equal_time/two_metal_balls.json"), 0.699, 0.0239),
    (os.path.join(SHARED, "saturn_with_rings.procsdf"), 0.511, 0.0138),
    (os.path.join(SHARED, "TajMahal.procsdf"), 1.24, 0.0077),
]


def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        n = w * h * (3 if kind == b"PF" else 1)
        return struct.unpack(("<" if scale < 0 else ">") + "%df" % n, f.read(4 * n))


def rmse(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))


def render(scene, out, samples, seed):
    r = subprocess.run([PROCSDF, "render", scene, "-o", out, "--samples", str(samples), "--seed", str(seed),
                        "--width", "400", "--height", "400", "--timings", "--quiet", "--allow-custom-outside"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("render failed: " + r.stderr)
    return float(re.search(r"device ([0-9.]+) ms", r.stderr).group(1)) / 1000


def scene_json(scene, name):
    """The scene as JSON (a .procsdf converted), and its truth settings beside it."""
    path = scene
    if scene.endswith(".procsdf"):
        path = os.path.join(WORK, name + ".json")
        subprocess.run([PROCSDF, "convert", scene, "-o", path], check=True, capture_output=True)
    with open(path) as f:
        s = json.load(f)
    s.setdefault("render", {}).update(footprint_threshold=False, relaxation=1, adaptive_threshold=0)
    truth = os.path.join(WORK, name + "-truth.json")
    with open(truth, "w") as f:
        json.dump(s, f)
    return path, truth


print("scene | ProcSDF s | samples | procsdf s | noise (ProcSDF) | noise | x | error vs truth | x")
for scene, procsdf_s, procsdf_noise in SCENES:
    name = os.path.splitext(os.path.basename(scene))[0]
    own, truth = scene_json(scene, name)
    own_converged = os.path.join(WORK, name + "-own.pfm")
    truth_image = os.path.join(WORK, name + "-truth.pfm")
    if not os.path.exists(own_converged):
        render(own, own_converged, CONVERGED, 7)
    if not os.path.exists(truth_image):
        render(truth, truth_image, CONVERGED, 9)
    # The most samples whose fastest of three renders fits in ProcSDF's time.
    best_n, best_t = 0, 0
    n = 1
    while True:
        t = min(render(own, os.path.join(WORK, name + "-n.pfm"), n, 1) for _ in range(3))
        if t > procsdf_s:
            break
        best_n, best_t = n, t
        n = n + 1 if n < 8 else int(n * 1.25)
    if best_n == 0:
        print(f"{name} | {procsdf_s} | one sample takes longer")
        continue
    image = os.path.join(WORK, name + "-eq.pfm")
    render(own, image, best_n, 1)
    a = read_pfm(image)
    noise = rmse(a, read_pfm(own_converged))
    error = rmse(a, read_pfm(truth_image))
    print(f"{name} | {procsdf_s:.3f} | {best_n} | {best_t:.3f} | {procsdf_noise} | {noise:.5f} | "
          f"{procsdf_noise / noise:.2f}x | {error:.5f} | {procsdf_noise / error:.2f}x (against ProcSDF's noise)")
    sys.stdout.flush()
