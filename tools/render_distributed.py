#!/usr/bin/env python3
"""Render one frame across a Ray cluster: split the samples into parts, render each part as a
Ray task (`unweave render ... --sample-range a..b`), then merge them with `unweave merge`.

The sampler draws every random number from (seed, pixel, sample index, dimension), so the parts
are exactly the sample sets of a single render, and the merged image equals
`unweave render ... --spp SPP` to f32 rounding (see src/io/merge.rs; measured ≤ 3e-7 of a pixel's
largest channel). The scheduler is Ray (https://docs.ray.io); docs/distributed.md gives the same
split as a Slurm job array and a Kubernetes Indexed Job.

    # on a running cluster (`ray start --head` / KubeRay), from a node that can reach it:
    tools/render_distributed.py --parts 16 --spp 1024 -o frame.exr -- scenes/banana.gltf --seed 7
    # a local Ray runtime on this machine (2 CPUs):
    tools/render_distributed.py --local --parts 4 --spp 64 -o frame.exr -- --res 256x256

Everything after `--` is passed to `unweave render` unchanged (scene, --seed, --res, --mode, …);
--spp, --sample-range, --output, --checkpoint and --resume are this tool's business and refused
there. Each task returns its EXR's bytes through Ray's object store, so workers need no shared
file system for the output; they do need the `unweave` binary (--unweave) and the scene at the
same paths as the driver (a shared file system or the same container image), and they run in the
driver's working directory when it exists on the worker.

Exit status: 0 on success; 1 with a message naming the part and unweave's error otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import ray

RESERVED = ("--spp", "--sample-range", "-o", "--output", "--checkpoint", "--resume")


def split_samples(spp: int, parts: int) -> list[tuple[int, int]]:
    """Part k renders floor(k·spp/parts)..floor((k+1)·spp/parts): contiguous, disjoint, covering
    0..spp (the same formula as the Slurm and Kubernetes recipes in docs/distributed.md)."""
    if spp < 1 or parts < 1:
        raise ValueError("spp and parts must be at least 1")
    parts = min(parts, spp)
    return [(k * spp // parts, (k + 1) * spp // parts) for k in range(parts)]


@ray.remote
def render_part(unweave: str, render_args: list[str], start: int, end: int, threads: int,
                cwd: str) -> dict:
    """One Ray task: render samples start..end to a temporary EXR and return its bytes."""
    tmp = tempfile.mkdtemp(prefix="unweave-part-")
    out = os.path.join(tmp, f"part_{start}_{end}.exr")
    cmd = [unweave, "render", *render_args, "--quiet", "--threads", str(threads),
           "--sample-range", f"{start}..{end}", "-o", out]
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, cwd=cwd if os.path.isdir(cwd) else None,
                              capture_output=True, text=True)
        result = {
            "range": [start, end],
            "command": cmd,
            "returncode": proc.returncode,
            "stderr": proc.stderr.strip(),
            "seconds": time.monotonic() - t0,
            "pid": os.getpid(),
            "node": ray.get_runtime_context().get_node_id(),
            "exr": None,
        }
        if proc.returncode == 0:
            with open(out, "rb") as f:
                result["exr"] = f.read()
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    if "--" in argv:
        i = argv.index("--")
        own, render_args = argv[:i], argv[i + 1:]
    else:
        own, render_args = argv, []
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Arguments after `--` go to `unweave render`.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--local", action="store_true",
                       help="start a local Ray runtime (ray.init(num_cpus=--local-cpus))")
    where.add_argument("--address", default=None,
                       help="Ray cluster address (default: RAY_ADDRESS or 'auto')")
    p.add_argument("--local-cpus", type=int, default=2, help="CPUs of the local runtime (2)")
    p.add_argument("--parts", type=int, required=True, help="number of tasks")
    p.add_argument("--spp", type=int, required=True, help="samples per pixel of the frame")
    p.add_argument("--cpus-per-task", type=int, default=1,
                   help="Ray CPUs per task, also unweave's --threads (1)")
    p.add_argument("-o", "--output", type=Path, required=True, help="merged EXR")
    p.add_argument("--unweave", default=None,
                   help="the unweave binary on every node (default: `unweave` on PATH, "
                        "else target/release/unweave)")
    p.add_argument("--parts-dir", type=Path, default=None,
                   help="keep the part EXRs here (default: a temporary directory, removed)")
    p.add_argument("--manifest", type=Path, default=None,
                   help="write a JSON record of the tasks (range, node, pid, seconds)")
    args = p.parse_args(own)
    for a in render_args:
        if a.split("=")[0] in RESERVED:
            p.error(f"`{a}` after `--`: this tool sets it (use --spp here; parts set the range)")
    if args.parts < 1 or args.spp < 1 or args.cpus_per_task < 1:
        p.error("--parts, --spp and --cpus-per-task must be at least 1")
    return args, render_args


def find_unweave(given: str | None) -> str:
    if given:
        path = shutil.which(given) or given
    else:
        path = shutil.which("unweave") or str(
            Path(__file__).resolve().parent.parent / "target" / "release" / "unweave")
    if not os.access(path, os.X_OK):
        sys.exit(f"error: --unweave {path}: not an executable (build with `cargo build --release`)")
    return os.path.abspath(path)


def main(argv: list[str]) -> int:
    args, render_args = parse_args(argv)
    unweave = find_unweave(args.unweave)
    ranges = split_samples(args.spp, args.parts)
    if args.local:
        ray.init(num_cpus=args.local_cpus, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=args.address or os.environ.get("RAY_ADDRESS", "auto"),
                 log_to_driver=False)
    try:
        task = render_part.options(num_cpus=args.cpus_per_task)
        refs = [task.remote(unweave, render_args, a, b, args.cpus_per_task, os.getcwd())
                for a, b in ranges]
        results = ray.get(refs)
    finally:
        ray.shutdown()

    for r in results:
        if r["returncode"] != 0:
            a, b = r["range"]
            print(f"error: part {a}..{b} failed (exit {r['returncode']}): {r['stderr']}",
                  file=sys.stderr)
            return 1

    parts_dir = args.parts_dir or Path(tempfile.mkdtemp(prefix="unweave-parts-"))
    parts_dir.mkdir(parents=True, exist_ok=True)
    try:
        part_paths = []
        for k, r in enumerate(results):
            path = parts_dir / f"part_{k}.exr"
            path.write_bytes(r["exr"])
            part_paths.append(str(path))
        proc = subprocess.run([unweave, "merge", *part_paths, "-o", str(args.output)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"error: unweave merge failed: {proc.stderr.strip()}", file=sys.stderr)
            return 1
        print(proc.stderr.strip(), file=sys.stderr)
    finally:
        if args.parts_dir is None:
            shutil.rmtree(parts_dir, ignore_errors=True)

    if args.manifest:
        record = [{k: v for k, v in r.items() if k != "exr"} for r in results]
        args.manifest.write_text(json.dumps({"driver_pid": os.getpid(), "parts": record},
                                            indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
