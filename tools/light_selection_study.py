#!/usr/bin/env python3
"""Noise of `--light-selection power` against `bvh` on one scene (docs/performance.md, issue 7).

Renders a reference with the light hierarchy at REF_SPP, then each selection at SPP with three seeds,
and prints the mean RMSE of XYZ against the reference (cd/m²) and the mean render seconds of each.
The reference is unbiased for both selections; its own noise is in both RMSEs alike.

    .venv/bin/python tools/light_selection_study.py UNWEAVE SCENE WxH SPP REF_SPP [render options…]
"""

import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench import read_unweave_xyz, rmse  # noqa: E402


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    binary, scene, res, spp, ref_spp = sys.argv[1:6]
    extra = sys.argv[6:]
    with tempfile.TemporaryDirectory() as tmp:
        exr, stats = os.path.join(tmp, "r.exr"), os.path.join(tmp, "stats.json")

        def run(selection, n, seed):
            subprocess.run(
                [binary, "render", scene, "--res", res, "--spp", str(n), "--seed", str(seed),
                 "--light-selection", selection, "-o", exr, "-q", "--stats", stats] + extra,
                check=True, stderr=subprocess.DEVNULL)
            with open(stats) as f:
                return json.load(f)["render_seconds"]

        run("bvh", ref_spp, 999)
        ref = read_unweave_xyz(exr)
        name = os.path.basename(scene)
        for selection in ["power", "bvh"]:
            r = []
            for seed in range(3):
                t = run(selection, spp, seed)
                r.append((rmse(read_unweave_xyz(exr), ref), t))
            r = np.array(r)
            print(f"{name} {selection}: RMSE {r[:, 0].mean():.5g} cd/m2, render {r[:, 1].mean():.3f} s "
                  f"(reference mean Y {ref[..., 1].mean():.5g} cd/m2)")


if __name__ == "__main__":
    main()
