#!/usr/bin/env python3
"""Side-by-side performance benchmark of unweave and Mitsuba 3 (issue 7, docs/performance.md).

For every benchmark scene, in one run: unweave spectral, unweave RGB, Mitsuba `llvm_ad_spectral` (when
an LLVM library loads) and Mitsuba `scalar_spectral` render the same exported scene at the same
resolution, spp, max depth and Russian-roulette depth. After a warm-up, the renderers are interleaved
(A B C D A B C D ...) for --runs timed runs each, so slow drifts of a shared machine's load hit all of
them alike. Reported per renderer: median render seconds (unweave: `render_seconds` of `--stats`, which
excludes scene load and BVH build; Mitsuba: `mi.render` + `numpy.array(img)` after `mi.load_file`, in a
long-lived worker, tools/bench_mitsuba_worker.py), paths/s (= width * height * spp / seconds), load +
build seconds, peak resident memory (unweave: `ru_maxrss` of the child; Mitsuba: the worker's VmHWM,
which includes Python and the Dr.Jit/LLVM runtime), the ratio unweave/Mitsuba and spectral/RGB, and the
same with 1 thread (--runs-1t runs) for the 2-thread/1-thread scaling.

--quality B1,B2,... adds the equal-time study on the Cornell box (or --quality-scene): each renderer's spp is chosen from a
calibration render so that its render time fits the budget of B seconds, --quality-seeds independent
renders are made at that spp, and each one's RMSE against the reference (--reference FILE:SPP, repeated;
unweave EXR or Mitsuba XYZ .npy, averaged with weights spp) is reported, both as measured and normalised
to the exact budget (RMSE * sqrt(t / B), as RMSE falls as 1/sqrt(spp)).

  tools/bench.py --json bench/result.json                       # both scenes, 5 runs, 1-thread runs
  tools/bench.py --scenes cornell --quality 2,5,10 --reference ref-unweave.exr:8192 --reference ref-mitsuba.npy:8192
  tools/bench.py --scenes many-lights --quality-scene many-lights --quality 2,5 --reference ref-many-lights.exr:8192
"""
import argparse
import datetime
import json
import math
import os
import platform
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mitsuba_check import read_unweave_xyz  # noqa: E402  (sRGB-linear EXR -> CIE XYZ)

LLVM_DEFAULT = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_mitsuba_worker.py")

# name -> (glTF, resolution, spp, max depth, rr depth, make all materials Lambertian and light it)
SCENES = {
    "cornell": (os.path.join(ROOT, "scenes", "cornell-box.gltf"), "256x256", 64, 8, 5, False),
    "spheres": (os.path.join(ROOT, "..", "shared", "data", "gltf", "MetalRoughSpheresNoTextures",
                             "MetalRoughSpheresNoTextures.glb"), "256x256", 16, 8, 5, True),
    # The Mitsuba cross-check's room of 36 lights (docs/crosscheck.md): quality per second where the
    # choice of light matters.
    "many-lights": (os.path.join(ROOT, "tests", "scenes", "many-lights.gltf"), "128x128", 64, 8, 5, False),
}


# -- scene preparation ---------------------------------------------------------------------------

def read_glb(path):
    """(json document, binary chunk or None) of a .glb (glTF 2.0 §4.4) or .gltf file."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"glTF":
        return json.loads(data), None
    _, _, length = struct.unpack("<III", data[:12])
    off, doc, binary = 12, None, None
    while off < length:
        clen, ctype = struct.unpack("<II", data[off:off + 8])
        chunk = data[off + 8:off + 8 + clen]
        if ctype == 0x4E4F534A:
            doc = json.loads(chunk)
        elif ctype == 0x004E4942:
            binary = chunk
        off += 8 + clen
    return doc, binary


def write_glb(path, doc, binary):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if binary is not None:
        binary = binary + b"\0" * (-len(binary) % 4)
        chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks)


def lambertian_copy(src, tmp):
    """A copy of `src` in which every material is an UNWEAVE_spectral Lambertian with the material's
    base colour factor (textures dropped), primitives without a material get a grey one, and, if the
    scene has no light, a directional light (5 lux, from above-left of the camera) is added, so that the
    scene is lit and both renderers evaluate the same BRDF. Returns (path, list of changes)."""
    doc, binary = read_glb(src)
    changes = []
    mats = []
    for i, m in enumerate(doc.get("materials", [])):
        c = m.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1, 1, 1, 1])
        mats.append({"name": m.get("name", f"material {i}"),
                     "pbrMetallicRoughness": {"baseColorFactor": c, "metallicFactor": 0.0, "roughnessFactor": 1.0},
                     "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}})
    changes.append(f"{len(mats)} materials made Lambertian with their baseColorFactor (textures dropped)")
    grey, n_unset = None, 0
    for mesh in doc.get("meshes", []):
        for p in mesh["primitives"]:
            if "material" not in p:
                if grey is None:
                    grey = len(mats)
                    mats.append({"name": "bench grey", "pbrMetallicRoughness": {
                        "baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0.0, "roughnessFactor": 1.0},
                        "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}})
                p["material"] = grey
                n_unset += 1
    if n_unset:
        changes.append(f"{n_unset} primitives without a material given a grey (0.5) Lambertian")
    doc["materials"] = mats
    used = set(doc.get("extensionsUsed", [])) | {"UNWEAVE_spectral"}
    has_light = bool(doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights"))
    if not has_light:
        doc.setdefault("extensions", {})["KHR_lights_punctual"] = {
            "lights": [{"type": "directional", "intensity": 5.0, "color": [1.0, 1.0, 1.0]}]}
        # glTF directional lights shine along the node's -Z; rotate -Z by 35 deg about X (down)
        # and 25 deg about Y (to the right): q = q_y * q_x.
        ax, ay = math.radians(-35) / 2, math.radians(-25) / 2
        qx = (math.sin(ax), 0.0, 0.0, math.cos(ax))
        qy = (0.0, math.sin(ay), 0.0, math.cos(ay))
        q = (qy[3] * qx[0], qy[1] * qx[3], -qy[1] * qx[0], qy[3] * qx[3])
        doc["nodes"].append({"name": "bench sun", "rotation": list(q),
                             "extensions": {"KHR_lights_punctual": {"light": 0}}})
        doc["scenes"][doc.get("scene", 0)]["nodes"].append(len(doc["nodes"]) - 1)
        used.add("KHR_lights_punctual")
        changes.append("no light in the scene: added a 5 lux directional light (KHR_lights_punctual)")
    doc["extensionsUsed"] = sorted(used)
    base = os.path.dirname(os.path.abspath(src))
    for b in doc.get("buffers", []):
        if "uri" in b and not b["uri"].startswith("data:"):
            b["uri"] = os.path.join(base, b["uri"])
    out = os.path.join(tmp, "lambertian-" + os.path.splitext(os.path.basename(src))[0] + ".glb")
    write_glb(out, doc, binary)
    return out, changes


def export(exe, scene, outdir, spectra, spp, res, max_depth, rr_depth):
    r = subprocess.run([exe, "export-mitsuba", scene, "-o", outdir, "--spp", str(spp), "--res", res,
                        "--max-depth", str(max_depth), "--rr-depth", str(rr_depth), "--spectra", spectra],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"export-mitsuba {scene} failed:\n{r.stderr}")
    with open(os.path.join(outdir, "export.json")) as f:
        return json.load(f)


# -- renderers -----------------------------------------------------------------------------------

class Unweave:
    """One `unweave render` process per run; times from its --stats JSON, memory from wait4."""

    def __init__(self, exe, scene, mode, res, max_depth, rr_depth, threads, tmp, sampler=None):
        self.exe, self.scene, self.mode, self.res = exe, scene, mode, res
        self.max_depth, self.rr_depth, self.threads, self.tmp = max_depth, rr_depth, threads, tmp
        self.sampler = sampler
        self.name = f"unweave {mode}" + (f" ({sampler})" if sampler else "")

    def run(self, seed, spp, out_exr=None):
        stats = os.path.join(self.tmp, "stats.json")
        exr = out_exr or os.path.join(self.tmp, "unweave.exr")
        cmd = [self.exe, "render", "-o", exr, "--mode", self.mode, "--spp", str(spp), "--res", self.res,
               "--max-depth", str(self.max_depth), "--rr-depth", str(self.rr_depth), "--seed", str(seed),
               "--threads", str(self.threads), "--stats", stats, "-q"]
        if self.sampler:
            cmd += ["--sampler", self.sampler]
        if self.scene:
            cmd.insert(2, self.scene)
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        err = p.stderr.read()
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}):\n{err.decode(errors='replace')}")
        with open(stats) as f:
            s = json.load(f)
        return {"render_seconds": s["render_seconds"], "load_build_seconds": s["load_seconds"] + s["build_seconds"] + s.get("lights_seconds", 0.0),
                "wall_seconds": wall, "cpu_seconds": ru.ru_utime + ru.ru_stime, "peak_rss_kb": ru.ru_maxrss,
                "triangles": s.get("triangles")}

    def close(self):
        return {}


class Mitsuba:
    """A long-lived tools/bench_mitsuba_worker.py process for one (scene, variant, threads)."""

    def __init__(self, python, xml, variant, threads, spp, sampler=None):
        self.name, self.variant = f"mitsuba {variant}" + (f" ({sampler})" if sampler else ""), variant
        env = dict(os.environ)
        if variant.startswith("llvm"):
            env.setdefault("DRJIT_LIBLLVM_PATH", LLVM_DEFAULT)
        self.p = subprocess.Popen([python, WORKER, "--variant", variant, "--threads", str(threads), "--xml", xml,
                                   "--spp", str(spp)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, env=env)
        self.ready = self._reply()
        self.load_seconds = self.ready["load_seconds"]

    def _reply(self):
        while True:  # skip Mitsuba's own log lines (it logs to stdout)
            line = self.p.stdout.readline()
            if not line:
                raise RuntimeError(f"Mitsuba worker ({self.variant}) died:\n{self.p.stderr.read()}")
            at = line.find("BENCH-REPLY ")  # anywhere: Mitsuba's colour reset may precede it
            if at >= 0:
                return json.loads(line[at + len("BENCH-REPLY "):])

    def run(self, seed, spp, out_npy=None):
        self.p.stdin.write(f"render {seed} {spp}{' ' + out_npy if out_npy else ''}\n")
        self.p.stdin.flush()
        r = self._reply()
        return {"render_seconds": r["render_seconds"], "load_build_seconds": self.load_seconds,
                "cpu_seconds": r.get("cpu_seconds"), "actual_spp": r.get("actual_spp", spp)}

    def close(self):
        self.p.stdin.write("quit\n")
        self.p.stdin.flush()
        r = self._reply()
        self.p.wait()
        return r


def llvm_available(python):
    env = dict(os.environ)
    env.setdefault("DRJIT_LIBLLVM_PATH", LLVM_DEFAULT)
    r = subprocess.run([python, "-c", "import mitsuba as mi; mi.set_variant('llvm_ad_spectral'); mi.Float(1) + 1"],
                       capture_output=True, env=env)
    return r.returncode == 0


# -- measurement ---------------------------------------------------------------------------------

def wait_for_load(limit, max_wait):
    """Polls the 1-minute load average until it is below `limit` or `max_wait` seconds have passed."""
    t0 = time.time()
    while os.getloadavg()[0] >= limit and time.time() - t0 < max_wait:
        print(f"   load {os.getloadavg()[0]:.2f} >= {limit}: waiting", flush=True)
        time.sleep(30)
    return os.getloadavg()


def summarise(name, runs, paths, extra):
    secs = [r["render_seconds"] for r in runs]
    med = statistics.median(secs)
    out = {"renderer": name, "runs": len(secs), "render_seconds": secs, "median_render_seconds": med,
           "min_render_seconds": min(secs), "max_render_seconds": max(secs),
           "paths_per_second": paths / med,
           "load_build_seconds": statistics.median(r["load_build_seconds"] for r in runs)}
    cpu = [r["cpu_seconds"] for r in runs if r.get("cpu_seconds") is not None]
    if cpu:  # CPU seconds per run (unweave: whole process, load and BVH build included)
        out["median_cpu_seconds"] = statistics.median(cpu)
    rss = [r["peak_rss_kb"] for r in runs if r.get("peak_rss_kb")] + ([extra["peak_rss_kb"]] if "peak_rss_kb" in extra else [])
    out["peak_rss_mb"] = max(rss) / 1024 if rss else None
    return out


def measure(renderers, spp, runs, warmup, label):
    """Interleaved runs: warm-up rounds (unweave only; Mitsuba's worker warmed up at start), then `runs`
    rounds in which every renderer renders once, in order. Returns {name: [run dicts]}."""
    results = {r.name: [] for r in renderers}
    for w in range(warmup):
        for r in renderers:
            if isinstance(r, Unweave):
                r.run(900 + w, spp)
    for i in range(runs):
        for r in renderers:
            res = r.run(i, spp)
            results[r.name].append(res)
            print(f"   {label} run {i + 1}/{runs} {r.name:26s} {res['render_seconds']:8.3f} s", flush=True)
    return results


def bench_scene(args, key, tmp, llvm):
    gltf, res, spp, max_depth, rr_depth, lambert = SCENES[key]
    if args.spp.get(key):
        spp = args.spp[key]
    w, h = (int(x) for x in res.split("x"))
    paths = w * h * spp
    changes = []
    scene = gltf
    if lambert:
        scene, changes = lambertian_copy(gltf, tmp)
    outdir = os.path.join(tmp, key)
    info = export(args.unweave, scene, outdir, args.spectra, spp, res, max_depth, rr_depth)
    xml = os.path.join(outdir, "scene.xml")
    variants = [v for v in args.variants if llvm or not v.startswith("llvm")]
    out = {"scene": key, "gltf": os.path.relpath(gltf, ROOT), "res": res, "spp": spp, "max_depth": max_depth,
           "rr_depth": rr_depth, "paths": paths, "export_spectra": args.spectra, "comparable": info["comparable"],
           "export_warnings": info["warnings"], "changes": changes, "threads": {}}
    print(f"\n== {key}: {os.path.relpath(scene, ROOT) if scene.startswith(ROOT) else scene}, {res}, {spp} spp, "
          f"max depth {max_depth}, rr depth {rr_depth}; export {'comparable' if info['comparable'] else 'NOT comparable'}")
    for c in changes:
        print(f"   bench change: {c}")
    for threads, runs in ((2, args.runs), (1, args.runs_1t)):
        if runs <= 0:
            continue
        out["load_before"] = out.get("load_before") or wait_for_load(args.max_load, args.max_wait)
        load0 = os.getloadavg()
        rend = [Unweave(args.unweave, scene, m, res, max_depth, rr_depth, threads, tmp) for m in ("spectral", "rgb")]
        rend += [Unweave(args.unweave, scene, "spectral", res, max_depth, rr_depth, threads, tmp, s)
                 for s in args.unweave_samplers if threads == 2]
        for v in variants:
            rend.append(Mitsuba(args.python, xml, v, threads, spp))
        results = measure(rend, spp, runs, args.warmup, f"{threads}t")
        closing = {r.name: r.close() for r in rend}
        load1 = os.getloadavg()
        summ = {name: summarise(name, rs, paths, closing[name]) for name, rs in results.items()}
        for r in rend:
            if isinstance(r, Unweave):
                out["triangles"] = results[r.name][0].get("triangles")
        out["threads"][str(threads)] = {"load_average_start": load0, "load_average_end": load1, "renderers": summ}
    return out


def ratios(scene):
    """unweave/Mitsuba paths/s, spectral/RGB time, 2t/1t scaling."""
    t = scene["threads"]
    r = {}
    for th, d in t.items():
        s = d["renderers"]
        for uname, u in s.items():
            if not uname.startswith("unweave spectral"):
                continue
            for name, v in s.items():
                if name.startswith("mitsuba"):
                    r[f"{th}t {uname} / {name} (paths/s)"] = u["paths_per_second"] / v["paths_per_second"]
        r[f"{th}t unweave spectral / unweave rgb (render seconds)"] = (
            s["unweave spectral"]["median_render_seconds"] / s["unweave rgb"]["median_render_seconds"])
        # paired: the median over rounds of the ratio within one round (runs i of both renderers were
        # made back to back, so a change of the machine's load between rounds cancels)
        for uname, u in s.items():
            if not uname.startswith("unweave spectral"):
                continue
            for name, v in s.items():
                if name.startswith("mitsuba"):
                    r[f"{th}t paired {uname} / {name} (paths/s)"] = statistics.median(
                        b / a for a, b in zip(u["render_seconds"], v["render_seconds"]))
        r[f"{th}t paired unweave spectral / unweave rgb (render seconds)"] = statistics.median(
            a / b for a, b in zip(s["unweave spectral"]["render_seconds"], s["unweave rgb"]["render_seconds"]))
    if "1" in t and "2" in t:
        for name in t["2"]["renderers"]:
            if name in t["1"]["renderers"]:
                r[f"scaling 2t/1t {name}"] = (t["2"]["renderers"][name]["paths_per_second"]
                                              / t["1"]["renderers"][name]["paths_per_second"])
    return r


def print_scene(scene):
    print(f"\n{scene['scene']} ({scene['res']}, {scene['spp']} spp, depth {scene['max_depth']}, rr {scene['rr_depth']}, "
          f"{scene.get('triangles')} triangles)")
    print(f"  {'threads':>7} {'renderer':26s} {'median s':>9} {'min s':>8} {'max s':>8} {'Mpaths/s':>9} "
          f"{'load+build s':>12} {'peak RSS MB':>11}")
    for th, d in scene["threads"].items():
        for name, s in d["renderers"].items():
            rss = f"{s['peak_rss_mb']:.0f}" if s["peak_rss_mb"] else "-"
            print(f"  {th:>7} {name:26s} {s['median_render_seconds']:9.3f} {s['min_render_seconds']:8.3f} "
                  f"{s['max_render_seconds']:8.3f} {s['paths_per_second'] / 1e6:9.3f} {s['load_build_seconds']:12.3f} "
                  f"{rss:>11}")
        print(f"  {th:>7} load average {d['load_average_start'][0]:.2f} -> {d['load_average_end'][0]:.2f}")
    for k, v in scene["ratios"].items():
        print(f"  {k}: {v:.3f}")


# -- equal-time quality --------------------------------------------------------------------------

def load_reference(specs):
    acc, total = None, 0
    parts = []
    for spec in specs:
        path, spp = spec.rsplit(":", 1)
        spp = int(spp)
        img = np.load(path) if path.endswith(".npy") else read_unweave_xyz(path)
        acc = img * spp if acc is None else acc + img * spp
        total += spp
        parts.append({"file": path, "spp": spp, "mean_Y": float(img[..., 1].mean())})
    return acc / total, total, parts


def rmse(img, ref):
    return float(np.sqrt(np.mean((img - ref) ** 2)))


def quality(args, tmp, llvm):
    gltf, res, _, max_depth, rr_depth, _ = SCENES[args.quality_scene]
    ref, ref_spp, parts = load_reference(args.reference)
    outdir = os.path.join(tmp, "quality")
    export(args.unweave, gltf, outdir, "explicit", 16, res, max_depth, rr_depth)
    xml = os.path.join(outdir, "scene.xml")
    rend = [Unweave(args.unweave, gltf, "spectral", res, max_depth, rr_depth, 2, tmp)]
    rend += [Unweave(args.unweave, gltf, "spectral", res, max_depth, rr_depth, 2, tmp, s) for s in args.unweave_samplers]
    for v in args.variants:
        if llvm or not v.startswith("llvm"):
            rend.append(Mitsuba(args.python, xml, v, 2, 16))
    for smp in args.mitsuba_samplers:  # Mitsuba's stratified samplers, in its fastest variant
        with open(xml) as f:
            text = f.read()
        sxml = os.path.join(outdir, f"scene-{smp}.xml")
        with open(sxml, "w") as f:
            f.write(text.replace('<sampler type="independent">', f'<sampler type="{smp}">'))
        rend.append(Mitsuba(args.python, sxml, "llvm_ad_spectral" if llvm else "scalar_spectral", 2, 16, smp))
    w, h = (int(x) for x in res.split("x"))
    print(f"\n== equal-time quality, {args.quality_scene} {res}, depth {max_depth}, rr {rr_depth}; reference {ref_spp} spp "
          f"({', '.join(p['file'] + ':' + str(p['spp']) for p in parts)})")
    load0 = wait_for_load(args.max_load, args.max_wait)
    # calibration: seconds per spp at 64 spp, median of 3 (after one warm-up)
    sec_per_spp = {}
    for r in rend:
        r.run(800, args.calib_spp)
        sec_per_spp[r.name] = statistics.median(r.run(810 + i, args.calib_spp)["render_seconds"]
                                                for i in range(3)) / args.calib_spp
        print(f"   calibration {r.name:26s} {sec_per_spp[r.name] * 1e3:.2f} ms/spp "
              f"({w * h / sec_per_spp[r.name] / 1e6:.3f} Mpaths/s)", flush=True)
    budgets = []
    for budget in args.quality:
        row = {"budget_seconds": budget, "renderers": {}}
        spps = {r.name: max(1, int(budget / sec_per_spp[r.name])) for r in rend}
        for r in rend:  # warm-up at the new spp (Mitsuba's JIT may specialise on it)
            if isinstance(r, Mitsuba):
                r.run(700, spps[r.name])
        runs = {r.name: [] for r in rend}
        for s in range(args.quality_seeds):
            for r in rend:
                f = os.path.join(tmp, f"q.{'exr' if isinstance(r, Unweave) else 'npy'}")
                res_r = r.run(2000 + s, spps[r.name], f)
                t = res_r["render_seconds"]
                img = read_unweave_xyz(f) if isinstance(r, Unweave) else np.load(f)
                e = rmse(img, ref)
                runs[r.name].append({"seconds": t, "rmse": e, "rmse_Y": rmse(img[..., 1], ref[..., 1]),
                                     "spp": res_r.get("actual_spp", spps[r.name])})
        for r in rend:
            rs = runs[r.name]
            t = statistics.mean(x["seconds"] for x in rs)
            e = statistics.mean(x["rmse"] for x in rs)
            row["renderers"][r.name] = {"spp": rs[0]["spp"], "mean_seconds": t, "mean_rmse_xyz": e,
                                        "mean_rmse_Y": statistics.mean(x["rmse_Y"] for x in rs),
                                        "rmse_xyz_at_budget": e * math.sqrt(t / budget), "runs": rs}
        for uname, u in row["renderers"].items():
            if not uname.startswith("unweave"):
                continue
            for name, v in row["renderers"].items():
                if name.startswith("mitsuba"):
                    row[f"rmse ratio {uname} / {name} (at budget)"] = u["rmse_xyz_at_budget"] / v["rmse_xyz_at_budget"]
        budgets.append(row)
        for name, v in row["renderers"].items():
            print(f"   {budget:5.1f} s {name:26s} {v['spp']:5d} spp {v['mean_seconds']:7.3f} s  RMSE XYZ "
                  f"{v['mean_rmse_xyz']:.5f} (at budget {v['rmse_xyz_at_budget']:.5f}) cd/m2", flush=True)
        for k, v in row.items():
            if k.startswith("rmse ratio"):
                print(f"   {budget:5.1f} s {k}: {v:.3f}")
    for r in rend:
        r.close()
    # The reference's own noise adds to every MSE: estimate it from a Mitsuba (independent sampler,
    # as the reference's renders) largest-budget run, MSE_ref ~ MSE_m * spp_m / spp_ref.
    last = next(v for k, v in budgets[-1]["renderers"].items() if k.startswith("mitsuba") and "(" not in k)
    floor = last["mean_rmse_xyz"] * math.sqrt(last["spp"] / ref_spp)
    return {"reference": parts, "reference_spp": ref_spp, "reference_mean_Y": float(ref[..., 1].mean()),
            "reference_rmse_floor_estimate": floor, "calibration_seconds_per_spp": sec_per_spp,
            "load_average_start": load0, "load_average_end": os.getloadavg(), "budgets": budgets}


# -- main ----------------------------------------------------------------------------------------

def machine():
    cpu, flags = "", set()
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name") and not cpu:
                cpu = line.split(":", 1)[1].strip()
            elif line.startswith("flags") and not flags:
                flags = set(line.split(":", 1)[1].split())
    with open("/proc/meminfo") as f:
        mem_kb = int(f.readline().split()[1])
    # The widest vector unit decides how many paths Mitsuba's LLVM kernels run per instruction (16 with
    # AVX-512, 8 with AVX2), so ratios against that variant are only comparable between machines of one width.
    simd = "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE" if "sse2" in flags else ""
    return {"cpu": cpu, "simd": simd, "cores": os.cpu_count(), "memory_gb": round(mem_kb / 2**20, 1),
            "kernel": platform.release(), "python": platform.python_version()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="cornell,spheres", help=f"comma-separated, of: {', '.join(SCENES)}")
    ap.add_argument("--unweave", default=os.path.join(ROOT, "target", "release", "unweave"),
                    help="binary to measure (copy it somewhere private so a rebuild cannot change it mid-run)")
    ap.add_argument("--rev", help="git revision the binary was built from (recorded in the JSON)")
    ap.add_argument("--python", default=os.path.join(ROOT, ".venv", "bin", "python"), help="Python with mitsuba")
    ap.add_argument("--variants", default="llvm_ad_spectral,scalar_spectral")
    ap.add_argument("--spectra", default="rgb", help="export-mitsuba --spectra for the timing runs (rgb: "
                    "Mitsuba's own uplifting, its cheapest path; explicit: irregular spectra)")
    ap.add_argument("--unweave-samplers", default="", help="also time unweave spectral with these --sampler "
                    "values (e.g. independent, Mitsuba's sampler), in the timing runs and the quality study")
    ap.add_argument("--mitsuba-samplers", default="", help="quality study: also Mitsuba (LLVM variant) with these "
                    "samplers instead of `independent`, e.g. multijitter,ldsampler (they round the spp)")
    ap.add_argument("--runs", type=int, default=5, help="timed runs per renderer with 2 threads")
    ap.add_argument("--runs-1t", type=int, default=3, help="timed runs per renderer with 1 thread (0: skip)")
    ap.add_argument("--warmup", type=int, default=1, help="untimed unweave rounds before the timed ones")
    ap.add_argument("--spp", action="append", default=[], metavar="SCENE=N", help="override a scene's spp")
    ap.add_argument("--quality", default="", help="budgets in seconds for the equal-time study, e.g. 2,5,10")
    ap.add_argument("--quality-seeds", type=int, default=3)
    ap.add_argument("--quality-scene", default="cornell", choices=sorted(SCENES),
                    help="scene of the equal-time study (its reference must be of the same scene)")
    ap.add_argument("--calib-spp", type=int, default=64)
    ap.add_argument("--reference", action="append", default=[], metavar="FILE:SPP")
    ap.add_argument("--max-load", type=float, default=1.5, help="wait until the 1-min load average is below this")
    ap.add_argument("--max-wait", type=float, default=300, help="longest wait for a low load, seconds")
    ap.add_argument("--json", help="write every run and summary here")
    args = ap.parse_args()
    args.variants = [v for v in args.variants.split(",") if v]
    args.unweave_samplers = [v for v in args.unweave_samplers.split(",") if v]
    args.mitsuba_samplers = [v for v in args.mitsuba_samplers.split(",") if v]
    args.spp = {k: int(v) for k, v in (s.split("=") for s in args.spp)}
    args.quality = [float(x) for x in args.quality.split(",") if x]
    if not os.path.exists(args.unweave):
        print(f"error: --unweave {args.unweave} not found; run `cargo build --release` first", file=sys.stderr)
        return 2
    if args.quality and not args.reference:
        print("error: --quality needs at least one --reference FILE:SPP", file=sys.stderr)
        return 2
    for s in args.scenes.split(","):
        if s and s not in SCENES:
            print(f"error: --scenes: unknown scene {s!r} (expected one of {', '.join(SCENES)})", file=sys.stderr)
            return 2
    llvm = any(v.startswith("llvm") for v in args.variants) and llvm_available(args.python)
    if not llvm:
        print("note: llvm_ad_spectral unavailable (no LLVM library); Mitsuba runs scalar_spectral only")
    report = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
              "machine": machine(), "unweave": args.unweave, "unweave_rev": args.rev, "llvm": llvm,
              "args": {k: v for k, v in vars(args).items() if k not in ("python",)}, "scenes": []}
    tmp = tempfile.mkdtemp(prefix="unweave-bench-")
    try:
        for key in [s for s in args.scenes.split(",") if s]:
            sc = bench_scene(args, key, tmp, llvm)
            sc["ratios"] = ratios(sc)
            report["scenes"].append(sc)
            print_scene(sc)
        if args.quality:
            report["quality"] = dict(scene=args.quality_scene, **quality(args, tmp, llvm))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
