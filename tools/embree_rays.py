#!/usr/bin/env python3
"""Rays per second of Mitsuba 3's ray tracing (Embree underneath) on the rays that
`examples/ray_throughput.rs --dump FILE` traced, so that unweave's traversal and Embree's are
measured on the same scene and the same rays (docs/performance.md).

    cargo run --release --example ray_throughput -- SCENE.gltf 400000 --dump /tmp/rays.bin
    unweave export-mitsuba SCENE.gltf -o /tmp/scene-mi
    .venv/bin/python tools/embree_rays.py /tmp/scene-mi/scene.xml /tmp/rays.bin [--variant V] [--threads N]

The export keeps glTF world space, so the dumped rays (world units) are Mitsuba's rays too.
Closest hits are timed with `scene.ray_intersect_preliminary` (no shading-frame work, as
unweave's `closest_hit`) and shadow rays with `scene.ray_test` over each segment's t_max; each
timing forces the lazy LLVM kernels with `numpy.array`, is taken after one untimed warm-up (the
kernel compiles), and the best of `--runs` is reported. The number of hits is printed beside
unweave's for comparison.
"""
import argparse
import os
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene_xml")
    ap.add_argument("rays", help="the FILE of ray_throughput --dump (FILE.shadow beside it)")
    ap.add_argument("--variant", default="llvm_ad_rgb",
                    help="Mitsuba variant (default llvm_ad_rgb; tracing does not depend on the colour mode)")
    ap.add_argument("--threads", type=int, default=1, help="Dr.Jit threads (default 1, as ray_throughput)")
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    if args.variant.startswith("llvm"):
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import drjit as dr
    import mitsuba as mi
    mi.set_variant(args.variant)
    dr.set_thread_count(args.threads)
    scene = mi.load_file(args.scene_xml)

    def load(path, width):
        a = np.fromfile(path, dtype="<f4").reshape(-1, width)
        o = mi.Point3f(*(np.ascontiguousarray(a[:, i]) for i in range(3)))
        d = mi.Vector3f(*(np.ascontiguousarray(a[:, i]) for i in range(3, 6)))
        ray = mi.Ray3f(o, d)
        if width == 7:
            ray.maxt = mi.Float(np.ascontiguousarray(a[:, 6]))
        dr.eval(ray)
        return ray, len(a)

    for name, path, width in [("closest hits", args.rays, 6), ("shadow rays", args.rays + ".shadow", 7)]:
        ray, n = load(path, width)
        best, answer = float("inf"), None
        for run in range(args.runs + 1):
            t = time.perf_counter()
            r = scene.ray_test(ray) if width == 7 else scene.ray_intersect_preliminary(ray).t
            answer = np.array(r)
            if run > 0:
                best = min(best, time.perf_counter() - t)
        count = int(answer.sum()) if width == 7 else int(np.isfinite(answer).sum())
        what = "blocked" if width == 7 else "hit"
        print(f"{args.variant}, {args.threads} thread(s), {name}: {n / best / 1e6:.2f} M rays/s "
              f"(best of {args.runs}), {count} of {n} {what}")


if __name__ == "__main__":
    main()
