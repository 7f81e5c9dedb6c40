#!/usr/bin/env python3
"""Mitsuba 3 side of tools/bench.py: one process per (scene, variant, thread count).

The process loads the scene once (timed: `mi.load_file`, which includes Embree's BVH build), does one
untimed warm-up render (the LLVM variants compile their kernels there), then answers commands on stdin,
one per line, with one JSON line on stdout (prefixed with `BENCH-REPLY `, as Mitsuba logs to stdout too):

    render SEED SPP [OUT.npy]   -> {"render_seconds": s, "cpu_seconds": s, "spp": n}   (optionally saves the XYZ film)
    quit                        -> {"peak_rss_kb": VmHWM of this process}

The timed region is `mi.render(scene, seed=SEED, spp=SPP)` followed by `numpy.array(img)`, which forces
the evaluation of the lazily built LLVM kernels, so the time covers the whole render and nothing else.
Keeping the process alive keeps Mitsuba's warm state (JIT kernels, loaded scene) between the
interleaved runs, as a user rendering several frames would have it.

  tools/bench_mitsuba_worker.py --variant llvm_ad_spectral --threads 2 --xml DIR/scene.xml --spp 64
"""
import argparse
import json
import os
import sys
import time

LLVM_DEFAULT = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
# Mitsuba's logger writes warnings (e.g. "Sample count rounded up") to stdout too: replies carry a prefix.
REPLY = "BENCH-REPLY "


def peak_rss_kb():
    """VmHWM (peak resident set) of this process from /proc/self/status, in kB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return -1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", required=True)
    ap.add_argument("--threads", type=int, default=0, help="0 = Dr.Jit's default (all cores)")
    ap.add_argument("--xml", required=True)
    ap.add_argument("--spp", type=int, required=True, help="spp of the warm-up render")
    args = ap.parse_args()
    if args.variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ:
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM_DEFAULT
    import numpy as np
    import drjit as dr
    import mitsuba as mi

    mi.set_variant(args.variant)
    if args.threads:
        dr.set_thread_count(args.threads)
    t0 = time.perf_counter()
    scene = mi.load_file(args.xml)
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    np.array(mi.render(scene, seed=1_000_000, spp=args.spp))
    warm_s = time.perf_counter() - t0
    print(REPLY + json.dumps({"ready": True, "load_seconds": load_s, "warmup_seconds": warm_s, "mitsuba": mi.__version__,
                      "variant": args.variant, "threads": dr.thread_count()}), flush=True)
    for line in sys.stdin:
        cmd = line.split()
        if not cmd:
            continue
        if cmd[0] == "quit":
            print(REPLY + json.dumps({"peak_rss_kb": peak_rss_kb()}), flush=True)
            return 0
        if cmd[0] != "render":
            print(REPLY + json.dumps({"error": f"unknown command {cmd[0]!r}"}), flush=True)
            continue
        seed, spp = int(cmd[1]), int(cmd[2])
        t0, c0 = time.perf_counter(), time.process_time()
        img = np.array(mi.render(scene, seed=seed, spp=spp))
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        if len(cmd) > 3:
            np.save(cmd[3], img[..., :3].astype(np.float64))
        actual = scene.sensors()[0].sampler().sample_count()  # stratified samplers round spp
        print(REPLY + json.dumps({"render_seconds": dt, "cpu_seconds": cpu, "spp": spp, "actual_spp": actual}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
