#!/usr/bin/env python3
"""Noise and time of two settings of one render option on one scene (docs/performance.md, issue 7).

By default it compares `--light-selection power` with `bvh`; `--vary OPTION=A,B` compares other
values of another option (e.g. `--vary light-sampling=area,solid-angle`). Renders a reference with
the last value at REF_SPP, then each value at SPP with three seeds, and prints the mean RMSE of XYZ
against the reference (cd/m²) and the mean render seconds of each. The reference is unbiased for
every value; its own noise is in all RMSEs alike.

    .venv/bin/python tools/light_selection_study.py UNWEAVE SCENE WxH SPP REF_SPP \
        [--vary OPTION=A,B] [render options…]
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
    option, values = "light-selection", ["power", "bvh"]
    if len(extra) >= 2 and extra[0] == "--vary":
        option, _, listed = extra[1].partition("=")
        values = listed.split(",")
        extra = extra[2:]
    with tempfile.TemporaryDirectory() as tmp:
        exr, stats = os.path.join(tmp, "r.exr"), os.path.join(tmp, "stats.json")

        def run(value, n, seed):
            subprocess.run(
                [binary, "render", scene, "--res", res, "--spp", str(n), "--seed", str(seed),
                 f"--{option}", value, "-o", exr, "-q", "--stats", stats] + extra,
                check=True, stderr=subprocess.DEVNULL)
            with open(stats) as f:
                return json.load(f)["render_seconds"]

        run(values[-1], ref_spp, 999)
        ref = read_unweave_xyz(exr)
        name = os.path.basename(scene)
        for value in values:
            r = []
            for seed in range(3):
                t = run(value, spp, seed)
                r.append((rmse(read_unweave_xyz(exr), ref), t))
            r = np.array(r)
            print(f"{name} --{option} {value}: RMSE {r[:, 0].mean():.5g} cd/m2, render {r[:, 1].mean():.3f} s "
                  f"(reference mean Y {ref[..., 1].mean():.5g} cd/m2)")


if __name__ == "__main__":
    main()
