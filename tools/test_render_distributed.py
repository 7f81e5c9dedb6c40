#!/usr/bin/env python3
"""End-to-end test of tools/render_distributed.py on a real (local) Ray runtime: the built-in
Cornell box at 16x16, 12 spp in 3 parts rendered by Ray worker processes, merged with
`unweave merge`, compared with the single render `unweave render --spp 12`.

Pass criterion (documented in src/io/merge.rs): every merged value within 1e-6 of the pixel's
largest channel of the single render (measured: ~3e-7), depth bitwise equal, header spp 12, and
each part rendered in a Ray worker (a process other than the driver). Takes ~15 s, mostly
Ray's start-up.

Run:  .venv/bin/python tools/test_render_distributed.py   (needs target/release/unweave, or
      UNWEAVE=/path/to/unweave; works under pytest too)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np
import OpenEXR

ROOT = Path(__file__).resolve().parent.parent
UNWEAVE = os.environ.get("UNWEAVE", str(ROOT / "target" / "release" / "unweave"))
RENDER_ARGS = ["--res", "16x16", "--seed", "5", "--mode", "spectral", "--aov", "depth,albedo"]


def read(path: Path) -> tuple[dict, dict]:
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return dict(f.header()), {k: np.array(v.pixels, dtype=np.float64)
                                  for k, v in f.channels().items()}


def max_relative_difference(a: dict, b: dict, names: list[str]) -> float:
    scale = np.maximum(np.max([np.abs(b[n]) for n in names], axis=0), 1e-20)
    return float(max(np.max(np.abs(a[n] - b[n]) / scale) for n in names))


class RenderDistributedTest(unittest.TestCase):
    def test_ray_split_equals_single_render(self) -> None:
        self.assertTrue(os.access(UNWEAVE, os.X_OK),
                        f"{UNWEAVE}: build it with `cargo build --release`")
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            single = tmp / "single.exr"
            subprocess.run([UNWEAVE, "render", *RENDER_ARGS, "--quiet", "--spp", "12",
                            "-o", str(single)], check=True)
            merged, manifest = tmp / "merged.exr", tmp / "manifest.json"
            proc = subprocess.run(
                [sys.executable, str(ROOT / "tools" / "render_distributed.py"), "--local",
                 "--parts", "3", "--spp", "12", "--unweave", UNWEAVE, "-o", str(merged),
                 "--parts-dir", str(tmp / "parts"), "--manifest", str(manifest),
                 "--", *RENDER_ARGS],
                capture_output=True, text=True, timeout=300)
            self.assertEqual(proc.returncode, 0, proc.stderr)

            record = json.loads(manifest.read_text())
            self.assertEqual([p["range"] for p in record["parts"]], [[0, 4], [4, 8], [8, 12]])
            self.assertTrue(all(p["pid"] != record["driver_pid"] for p in record["parts"]),
                            "parts must run in Ray workers")

            (hm, cm), (hs, cs) = read(merged), read(single)
            self.assertEqual(hm["unweave:spp"], 12)
            self.assertEqual(hm["unweave:sampleStart"], 0)
            self.assertEqual(hm["unweave:settingsHash"], hs["unweave:settingsHash"])
            main = max_relative_difference(cm, cs, ["R", "G", "B"])
            albedo = max_relative_difference(cm, cs, ["albedo.R", "albedo.G", "albedo.B"])
            print(f"max relative difference merged vs single: main {main:.3e}, "
                  f"albedo {albedo:.3e}", file=sys.stderr)
            self.assertLessEqual(main, 1e-6)
            self.assertLessEqual(albedo, 1e-6)
            np.testing.assert_array_equal(cm["depth.Z"], cs["depth.Z"])
            # One part alone is a different estimate: the comparison can fail.
            _, c0 = read(tmp / "parts" / "part_0.exr")
            self.assertGreater(max_relative_difference(c0, cs, ["R", "G", "B"]), 1e-3)

    def test_refuses_reserved_render_arguments(self) -> None:
        proc = subprocess.run(
            [sys.executable, str(ROOT / "tools" / "render_distributed.py"), "--local",
             "--parts", "2", "--spp", "4", "-o", "x.exr", "--", "--spp", "8"],
            capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("`--spp` after `--`: this tool sets it", proc.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
