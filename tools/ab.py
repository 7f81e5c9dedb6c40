#!/usr/bin/env python3
"""A/B of unweave builds on one scene: alternating one-thread renders, and whether the images agree.

  tools/ab.py BUILD_A BUILD_B [BUILD ...] [--scene SCENE.gltf] [--res 256x256] [--spp 8] [--rounds 15]

Each round renders the scene once with every build, in turn (A B A B ...), with `--threads 1`, and
takes `render_seconds` from `unweave render --stats` (glTF load, BVH build and light preparation are
not in it). It prints each build's sorted render times, minimum, lower quartile and median, and each
build's time relative to the first's at those three statistics. On a shared or virtualised host,
whose speed can change by tens of per cent within minutes, the minimum over 15 or more rounds is the
figure to compare (docs/performance.md, "Machine"). Last, it compares every build's final image with
the first build's, pixel by pixel: a change meant to be a pure speed-up must give the same image bit
for bit (same seed, same spp).

Build copies, not target/release/unweave itself, so that a rebuild cannot change a build mid-run:

  cargo build --release && cp target/release/unweave /tmp/unweave-new
  tools/ab.py /tmp/unweave-old /tmp/unweave-new --scene scenes/cornell-box.gltf --rounds 20
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def render(build, args, out_exr, stats_json):
    cmd = [build, "render", args.scene, "--res", args.res, "--spp", str(args.spp), "--threads", "1",
           "--stats", stats_json, "-o", out_exr]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        sys.exit(f"error: {' '.join(cmd)} failed: {last}")
    with open(stats_json) as f:
        return json.load(f)["render_seconds"]


def pixels(path):
    import OpenEXR
    with OpenEXR.File(path) as f:
        return {name: np.asarray(ch.pixels) for name, ch in f.channels().items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("builds", nargs="+", help="unweave executables; the first is the baseline")
    ap.add_argument("--scene", default="scenes/cornell-box.gltf", help="glTF scene (default: the Cornell box)")
    ap.add_argument("--res", default="256x256", help="WxH in pixels (default 256x256)")
    ap.add_argument("--spp", type=int, default=8, help="samples per pixel (default 8)")
    ap.add_argument("--rounds", type=int, default=15, help="renders per build (default 15)")
    args = ap.parse_args()
    if len(args.builds) < 2:
        ap.error("give at least two builds")
    labels = [os.path.basename(b) for b in args.builds]
    if len(set(labels)) != len(labels):
        labels = [f"{i}:{b}" for i, b in enumerate(args.builds)]
    times = {label: [] for label in labels}
    with tempfile.TemporaryDirectory(prefix="unweave-ab-") as tmp:
        images = [os.path.join(tmp, f"build{i}.exr") for i in range(len(args.builds))]
        stats = os.path.join(tmp, "stats.json")
        for r in range(args.rounds):
            for build, label, image in zip(args.builds, labels, images):
                times[label].append(render(build, args, image, stats))
            print(f"round {r + 1}/{args.rounds}: " + "  ".join(f"{t[-1]:.3f}" for t in times.values()),
                  file=sys.stderr)
        reference = pixels(images[0])
        same = []
        for image in images[1:]:
            other = pixels(image)
            same.append(other.keys() == reference.keys()
                        and all(np.array_equal(other[k], reference[k]) for k in reference))

    def summary(t):
        t = np.sort(np.asarray(t))
        return t[0], np.quantile(t, 0.25), np.median(t)

    base = summary(times[labels[0]])
    print(f"{args.scene}, {args.res}, {args.spp} spp, 1 thread, {args.rounds} alternating rounds; render seconds")
    for i, label in enumerate(labels):
        s = summary(times[label])
        rel = "" if i == 0 else "  vs first: " + " / ".join(f"{a / b:.3f}" for a, b in zip(s, base))
        ident = "" if i == 0 else ("  image identical" if same[i - 1] else "  IMAGE DIFFERS")
        print(f"{label}: min {s[0]:.3f}  q1 {s[1]:.3f}  median {s[2]:.3f}{rel}{ident}")
        print("    " + " ".join(f"{t:.3f}" for t in sorted(times[label])))


if __name__ == "__main__":
    main()
