#!/usr/bin/env python3
"""The Kubernetes examples of docs/DISTRIBUTED.md, as far as a machine without a cluster can check
them: each ```yaml block of the "Kubernetes" section parses as YAML (python3-yaml) into an Indexed
Job whose structure a cluster would take, and its container's command, run as written for every
completion index it would get (the paths, the image size and the samples made small), does what
the doc says: the tiles' parts merge, by the doc's own merge command, into the full render byte
for byte; the frames' pods write their frames.

usage: check_k8s_manifests.py PROCSDF DOC SCENE WORKDIR
Exits 1 with a message naming what is wrong.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys

import yaml


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def section(text, title):
    start = text.find("## " + title)
    if start < 0:
        fail("no section '%s' in the doc" % title)
    end = text.find("\n## ", start + 3)
    return text[start:] if end < 0 else text[start:end]


def blocks(text, language):
    return re.findall(r"```" + language + r"\n(.*?)```", text, re.S)


def check_structure(job):
    """The fields a cluster needs of an Indexed Job; returns (command line, completions)."""
    if job.get("apiVersion") != "batch/v1" or job.get("kind") != "Job":
        fail("a manifest is not a batch/v1 Job: %r" % {k: job.get(k) for k in ("apiVersion", "kind")})
    name = job.get("metadata", {}).get("name", "")
    if not re.fullmatch(r"[a-z0-9]([-a-z0-9]*[a-z0-9])?", name or ""):
        fail("the Job's name %r is not a DNS label" % name)
    spec = job.get("spec", {})
    if spec.get("completionMode") != "Indexed":
        fail("%s: completionMode is %r; the pods need JOB_COMPLETION_INDEX (Indexed)" % (name, spec.get("completionMode")))
    completions, parallelism = spec.get("completions"), spec.get("parallelism", 1)
    if not isinstance(completions, int) or completions < 1 or not isinstance(parallelism, int) or parallelism < 1:
        fail("%s: completions %r and parallelism %r must be positive integers" % (name, completions, parallelism))
    pod = spec.get("template", {}).get("spec", {})
    if pod.get("restartPolicy") not in ("Never", "OnFailure"):
        fail("%s: a Job's pods restart Never or OnFailure, not %r" % (name, pod.get("restartPolicy")))
    containers = pod.get("containers") or []
    if len(containers) != 1:
        fail("%s: expected one container, got %d" % (name, len(containers)))
    c = containers[0]
    if not c.get("image") or not c.get("name"):
        fail("%s: the container needs a name and an image" % name)
    volumes = {v.get("name") for v in pod.get("volumes") or []}
    for m in c.get("volumeMounts") or []:
        if m.get("name") not in volumes:
            fail("%s: the mount %r names no volume of the pod (%s)" % (name, m.get("name"), sorted(volumes)))
    if c.get("command") != ["sh", "-c"] or len(c.get("args") or []) != 1:
        fail("%s: expected command [sh, -c] and one argument, the command line" % name)
    return name, c["args"][0], completions


def small(command, scene, out):
    """The command line as a test can run it: the doc's paths, size and samples made small."""
    command = command.replace("/scenes/shot.json", scene).replace("/out/", out + "/")
    command = re.sub(r"--width \d+", "--width 32", command)
    command = re.sub(r"--height \d+", "--height 24", command)
    command = re.sub(r"--samples \d+", "--samples 2", command)
    return command


def run(procsdf, command, index=None):
    env = dict(os.environ)
    if index is not None:
        env["JOB_COMPLETION_INDEX"] = str(index)
    if not command.startswith("procsdf "):
        fail("a command does not start with procsdf: " + command)
    line = shlex.quote(procsdf) + command[len("procsdf"):]
    done = subprocess.run(["sh", "-c", line], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        fail("'%s' (index %s) exited %d: %s" % (command, index, done.returncode, done.stderr))


def main():
    if len(sys.argv) != 5:
        print(__doc__)
        sys.exit(2)
    procsdf, doc, scene, work = sys.argv[1:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    text = section(open(doc, encoding="utf-8").read(), "Kubernetes")
    manifests = blocks(text, "yaml")
    merges = [line.strip() for b in blocks(text, "sh") for line in b.splitlines() if line.strip().startswith("procsdf merge")]
    if len(manifests) < 2:
        fail("expected a tiles Job and a frames Job in the Kubernetes section, found %d manifests" % len(manifests))
    if len(merges) != 1:
        fail("expected one merge command in the Kubernetes section, found %d" % len(merges))
    splits = set()
    for manifest in manifests:
        for job in yaml.safe_load_all(manifest):
            name, command, completions = check_structure(job)
            out = os.path.join(work, name)
            os.makedirs(out)
            tile = re.search(r"--tile \$\{JOB_COMPLETION_INDEX\}/(\d+)", command)
            frames = re.search(r"--frames (\d+):(\d+) --frame \$\{JOB_COMPLETION_INDEX\}", command)
            if tile:
                if int(tile.group(1)) != completions:
                    fail("%s: --tile I/%s but completions %d" % (name, tile.group(1), completions))
                for i in range(completions):
                    run(procsdf, small(command, scene, out), i)
                full = os.path.join(out, "full.png")
                single = re.sub(r"--tile \S+ ", "", small(command, scene, out))
                single = re.sub(r"-o \S+", "-o " + full, single)
                run(procsdf, single)
                merge = small(merges[0], scene, out)
                run(procsdf, merge)
                merged = re.search(r"-o (\S+)", merge).group(1)
                if open(merged, "rb").read() != open(full, "rb").read():
                    fail("%s: the merged parts differ from the full render (%s, %s)" % (name, merged, full))
                splits.add("tiles")
                print("%s: %d tiles merged by '%s' equal the full render" % (name, completions, merges[0]))
            elif frames:
                first, last = int(frames.group(1)), int(frames.group(2))
                if last - first + 1 != completions:
                    fail("%s: --frames %d:%d is %d frames but completions %d" % (name, first, last, last - first + 1, completions))
                for i in sorted({0, completions // 2, completions - 1}):
                    run(procsdf, small(command, scene, out), i)
                    path = os.path.join(out, "frame-%04d.png" % (first + i))
                    if not os.path.exists(path):
                        fail("%s: index %d wrote no %s" % (name, i, path))
                splits.add("frames")
                print("%s: the pods of indices 0, %d and %d wrote their frames" % (name, completions // 2, completions - 1))
            else:
                fail("%s: its command is neither a --tile nor a --frames split: %s" % (name, command))
    if splits != {"tiles", "frames"}:
        fail("the Kubernetes examples should cover tiles and frames; they cover %s" % sorted(splits))
    print("PASS")


main()
