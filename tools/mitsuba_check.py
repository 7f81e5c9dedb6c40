#!/usr/bin/env python3
"""Radiometric cross-check of unweave against Mitsuba 3 (docs/crosscheck.md).

For each scene: `unweave export-mitsuba` writes it for Mitsuba; both renderers render it at the same
resolution, spp, max depth and rr depth with S independent seeds; the XYZ images are compared per
block of a KxK grid and over the whole image. For every block and channel (X, Y, Z):

    d = mean_unweave - mean_mitsuba          (means over the S seeds of the block mean)
    s = sqrt(se_u^2 + se_m^2 + (floor * |mean_mitsuba|)^2)
    z = d / s

se_r is the standard error of the block mean estimated from the S seeds (sample variance / S); the
relative floor (default 0.5 %, --floor) absorbs deterministic differences that are not noise (Mitsuba
normalises its Y by 1/106.7503 while integrating a 106.857-nm ybar table, a 0.1 % offset that the export
compensates only for explicit spectra; 1-nm tabulation of the uplifted spectra; float32 geometry).
Each test is two-sided with Welch-Satterthwaite degrees of freedom (Student t, because se comes from
only S seeds), at a Sidak-corrected level alpha_1 = 1 - (1 - alpha)^(1/n) for the n = 3 K^2 + 3 tests
of a scene, as Mitsuba's own test_renders.py corrects its per-pixel tests. A scene fails if any test
rejects. Exit status: 0 all passed, 1 a comparison failed, 2 usage or setup error.

  tools/mitsuba_check.py scenes/cornell-box.gltf --spectra explicit,rgb
  tools/mitsuba_check.py --ci --report target/crosscheck      # CI: every cross-check scene + perturbation tests
"""
import argparse
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sky_map  # noqa: E402 - the environment-map case's sky (tools/sky_map.py)

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
LLVM_DEFAULT = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"

# (scene, spectra modes, extra arguments of both `render` and `export-mitsuba`, what it checks[,
# extra arguments of unweave's `render` only: the Mitsuba renders are shared with the case without them]).
# Paths relative to the repository root.
CI_SCENES = [
    ("scenes/cornell-box.gltf", ["explicit", "rgb"], [], "Mitsuba's cornell_box(): RGB albedos, RGB area light, diffuse interreflection"),
    ("tests/scenes/conductor.gltf", ["explicit"], [], "rough GGX gold conductor (eta/k spectra), measured D65 emission"),
    ("tests/scenes/dielectric.gltf", ["explicit", "rgb"], [], "rough (roughness 0.3) and smooth IOR-1.5 dielectric spheres"),
    ("tests/scenes/volume.gltf", ["explicit"], [],
     "the dielectric spheres with KHR_materials_volume absorption (Mitsuba `volpath`, homogeneous interior media)"),
    ("tests/scenes/punctual.gltf", ["explicit"], [], "point light with illuminant A SPD, directional light, ColorChecker reflectances"),
    ("tests/scenes/orthographic.gltf", ["explicit"], [],
     "the punctual scene through a tilted orthographic camera, xmag/ymag 1.5 on the square film (Mitsuba `orthographic`)"),
    ("tests/scenes/punctual.gltf", ["explicit"], ["--environment", "20", "--environment-spectrum", "daylight:5000"],
     "the same lit also by a uniform 20 cd/m2 CIE daylight 5000 K environment (Mitsuba `constant`)"),
    ("tests/scenes/conductor.gltf", ["explicit"], ["--environment-map", "{sky}", "--environment-rotation", "30"],
     "the gold sphere also lit by a smooth sky-and-sun map (512x256, rotated 30 deg; Mitsuba `envmap`)"),
    ("tests/scenes/many-lights.gltf", ["explicit"], [],
     "18 emissive squares, 10 point, 6 spot and a directional light in an open Lambertian room; light hierarchy",
     ["--light-selection", "bvh"]),
    ("tests/scenes/many-lights.gltf", ["explicit"], [],
     "the same with power-proportional light selection", ["--light-selection", "power"]),
    ("scenes/laser-screen.gltf", ["explicit"], [],
     "the laser-projection screen under an RGB laser projector (3 nm lines) and D65 spots: KHR spot falloff as a projected texture"),
    ("scenes/metamers.gltf", ["explicit"], [], "the metameric pair under D65 and A spots"),
    ("scenes/banana.gltf", ["explicit"], [], "the banana reflectance and grey cards under D65, A and F11 0.8/0.9 deg spots"),
    ("scenes/colorchecker.gltf", ["explicit"], [],
     "the 24 ColorChecker reflectances lit by a 2500 cd D65 spot light whose inner cone covers the chart"),
    ("tests/scenes/colorchecker-area.gltf", ["explicit"], [],
     "the 24 ColorChecker patches lit by a D65 and an F11 area light (measured emission spectra on area lights)"),
    ("scenes/cornell-box-measured.gltf", ["explicit"], [],
     "the measured Cornell box (Cornell data page): measured reflectances and light spectrum, 0.9 Mcd/m2 light"),
    ("tests/scenes/textured.gltf", ["explicit", "rgb"], [],
     "sRGB PNG base-colour textures: bilinear repeat, nearest clamp, bilinear mirror, KHR_texture_transform (Mitsuba `bitmap`)"),
]

# The check must be able to fail: (scene, material, factor, what) rendered by unweave with the material's
# reflectance (baseColorFactor) or emission (emissive strength) scaled by factor, compared with Mitsuba's
# render of the unperturbed scene[, unweave-only render arguments].
CI_PERTURBATIONS = [
    ("scenes/cornell-box.gltf", "red", 0.95, "reflectance", []),
    # A textured floor 5 % too dark: the bitmap export must not hide an error in the texture's factor.
    ("tests/scenes/textured.gltf", "floor-checker", 0.95, "reflectance", []),
    # A lamp facing the floor from 0.35 m, its back to the camera: only the pool of light it sends shows
    # the 10 % error (a lamp of the same scene that no block owns, `lamp-hidden`, gives at most 2.4 %
    # per block at this noise and is not caught: the check sees ~5 % per block, docs/crosscheck.md).
    ("tests/scenes/many-lights.gltf", "lamp-floor-wash", 0.9, "emission", ["--light-selection", "bvh"]),
]



# -- statistics --------------------------------------------------------------------------------

def _betacf(a, b, x):
    """Continued fraction of the regularised incomplete beta (modified Lentz; Numerical Recipes 6.4)."""
    tiny, eps = 1e-300, 3e-14
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        de = d * c
        h *= de
        if abs(de - 1.0) < eps:
            break
    return h


def betainc(a, b, x):
    """Regularised incomplete beta I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1.0 - x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1.0 - x) / b


def t_two_sided_p(t, df):
    """P(|T| >= |t|) for Student's t with df degrees of freedom."""
    if not math.isfinite(t):
        return 0.0
    return betainc(0.5 * df, 0.5, df / (df + t * t))


def t_critical(alpha_two_sided, df):
    """|t| with P(|T| >= |t|) = alpha, by bisection."""
    lo, hi = 0.0, 1e6
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_two_sided_p(mid, df) > alpha_two_sided:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def block_means(img, k):
    """(k, k, 3) means of a (H, W, 3) image over a k x k grid (edge blocks take the remainder)."""
    h, w, _ = img.shape
    ys = np.linspace(0, h, k + 1).round().astype(int)
    xs = np.linspace(0, w, k + 1).round().astype(int)
    out = np.zeros((k, k, 3))
    for i in range(k):
        for j in range(k):
            out[i, j] = img[ys[i]:ys[i + 1], xs[j]:xs[j + 1]].reshape(-1, 3).mean(0)
    return out


def compare(u_imgs, m_imgs, k, alpha, floor):
    """Block and whole-image tests (see the module docs). Returns a dict of arrays and verdicts."""
    u = np.stack([block_means(x, k) for x in u_imgs])  # (S, k, k, 3)
    m = np.stack([block_means(x, k) for x in m_imgs])
    ug = np.stack([x.reshape(-1, 3).mean(0) for x in u_imgs])  # (S, 3)
    mg = np.stack([x.reshape(-1, 3).mean(0) for x in m_imgs])
    n_tests = u[0].size + 3
    alpha1 = 1.0 - (1.0 - alpha) ** (1.0 / n_tests)

    def test(a, b):
        s = a.shape[0]
        ma, mb = a.mean(0), b.mean(0)
        va, vb = a.var(0, ddof=1) / s, b.var(0, ddof=1) / s
        var = va + vb + (floor * np.abs(mb)) ** 2
        d = ma - mb
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(var > 0, d / np.sqrt(var), 0.0)
            df = np.where(va ** 2 + vb ** 2 > 0, (va + vb) ** 2 / ((va ** 2 + vb ** 2) / (s - 1)), 1e6)
            rel = np.where(np.abs(mb) > 0, d / np.abs(mb), 0.0)
        df = np.maximum(df, s - 1)
        p = np.vectorize(t_two_sided_p)(z, df)
        return {"unweave": ma, "mitsuba": mb, "diff": d, "rel": rel, "z": z, "df": df, "p": p}

    blocks, whole = test(u, m), test(ug, mg)
    failed = int((blocks["p"] < alpha1).sum() + (whole["p"] < alpha1).sum())
    return {"blocks": blocks, "whole": whole, "alpha1": alpha1, "n_tests": n_tests, "failed_tests": failed,
            "pass": failed == 0}


# -- images ------------------------------------------------------------------------------------

def srgb_to_xyz():
    """Linear sRGB (ITU-R BT.709 primaries, D65) to XYZ, derived from the chromaticities."""
    prim = np.array([[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]])
    wx, wy = 0.3127, 0.3290
    p = np.array([[x / y, 1.0, (1 - x - y) / y] for x, y in prim]).T
    w = np.array([wx / wy, 1.0, (1 - wx - wy) / wy])
    return p * np.linalg.solve(p, w)


def read_unweave_xyz(path):
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        if "RGB" in ch:
            rgb = np.asarray(ch["RGB"].pixels, dtype=np.float64)
        else:
            rgb = np.stack([np.asarray(ch[c].pixels, dtype=np.float64) for c in "RGB"], -1)
    return rgb @ srgb_to_xyz().T


def write_png(path, rgb8):
    h, w, _ = rgb8.shape
    raw = b"".join(b"\x00" + rgb8[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def false_colour(rel, limit, cell):
    """Diverging map of relative differences in [-limit, limit]: blue (unweave darker), white, red."""
    t = np.clip(rel / limit, -1, 1)
    r = np.where(t < 0, 1 + t, 1.0)
    g = 1 - np.abs(t)
    b = np.where(t > 0, 1 - t, 1.0)
    img = (np.stack([r, g, b], -1) * 255).round().astype(np.uint8)
    return np.repeat(np.repeat(img, cell, 0), cell, 1)


# -- renderers ---------------------------------------------------------------------------------

class Mitsuba:
    def __init__(self, variant):
        if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM_DEFAULT):
            os.environ["DRJIT_LIBLLVM_PATH"] = LLVM_DEFAULT
        import mitsuba as mi
        self.mi = mi
        if variant == "auto":
            variant = "scalar_spectral"
            if os.path.exists(os.environ.get("DRJIT_LIBLLVM_PATH", LLVM_DEFAULT)):
                os.environ.setdefault("DRJIT_LIBLLVM_PATH", LLVM_DEFAULT)
                try:
                    mi.set_variant("llvm_ad_spectral")
                    variant = "llvm_ad_spectral"
                except Exception:  # noqa: BLE001 - any failure means: fall back to scalar
                    pass
        mi.set_variant(variant)
        self.variant = variant
        self.version = mi.__version__

    def render(self, xml, spp, seeds, seed_base):
        scene = self.mi.load_file(xml, spp=spp)
        return [np.asarray(self.mi.render(scene, seed=seed_base + s), dtype=np.float64) for s in seeds]


def unweave_render(exe, scene, spp, res, max_depth, rr_depth, seeds, seed_base, tmp, threads, extra=()):
    out = []
    for s in seeds:
        exr = os.path.join(tmp, f"unweave-{s}.exr")
        cmd = [exe, "render", scene, "-o", exr, "--mode", "spectral", "--spp", str(spp), "--res", res,
               "--max-depth", str(max_depth), "--rr-depth", str(rr_depth), "--seed", str(seed_base + s), "-q",
               *extra]
        if threads:
            cmd += ["--threads", str(threads)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        out.append(read_unweave_xyz(exr))
    return out


def export(exe, scene, outdir, spectra, spp, res, max_depth, rr_depth, extra=()):
    r = subprocess.run([exe, "export-mitsuba", scene, "-o", outdir, "--spp", str(spp), "--res", res,
                        "--max-depth", str(max_depth), "--rr-depth", str(rr_depth), "--spectra", spectra, *extra],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"export-mitsuba {scene} failed:\n{r.stderr}")
    with open(os.path.join(outdir, "export.json")) as f:
        return json.load(f)


def perturbed_copy(scene, material, factor, tmp, what="reflectance"):
    """A copy of `scene` whose material `material` has its baseColorFactor (`what` = "reflectance"; an
    RGB material's, since an UNWEAVE_spectral reflectance curve replaces it) or its emission (`what` =
    "emission": KHR_materials_emissive_strength's emissiveStrength, or emissiveFactor without it) scaled
    by `factor`."""
    with open(scene) as f:
        doc = json.load(f)
    hit = False
    for m in doc.get("materials", []):
        if m.get("name") != material:
            continue
        if what == "reflectance":
            if "reflectance" in m.get("extensions", {}).get("UNWEAVE_spectral", {}):
                raise RuntimeError(f"{scene}: material {material!r} has a reflectance spectrum; "
                                   "scaling baseColorFactor would not change it")
            pbr = m.setdefault("pbrMetallicRoughness", {})
            c = pbr.get("baseColorFactor", [1, 1, 1, 1])
            pbr["baseColorFactor"] = [min(1.0, v * factor) for v in c[:3]] + c[3:]
        elif what == "emission":
            strength = m.get("extensions", {}).get("KHR_materials_emissive_strength")
            if strength is not None:
                strength["emissiveStrength"] = strength.get("emissiveStrength", 1.0) * factor
            elif "emissiveFactor" in m:
                m["emissiveFactor"] = [min(1.0, v * factor) for v in m["emissiveFactor"]]
            else:
                raise RuntimeError(f"{scene}: material {material!r} is not emissive")
        else:
            raise RuntimeError(f"unknown perturbation {what!r} (expected reflectance or emission)")
        hit = True
    if not hit:
        raise RuntimeError(f"{scene}: no material named {material!r} to perturb")
    base = os.path.dirname(os.path.abspath(scene))
    for b in doc.get("buffers", []):
        if "uri" in b and not b["uri"].startswith("data:"):
            b["uri"] = os.path.join(base, b["uri"])
    path = os.path.join(tmp, "perturbed-" + os.path.basename(scene))
    with open(path, "w") as f:
        json.dump(doc, f)
    return path


# -- report ------------------------------------------------------------------------------------

def summarise(name, spectra, res, export_info, result, k):
    b, w = result["blocks"], result["whole"]
    y = 1  # Y channel
    absz = np.abs(b["z"])
    worst = np.unravel_index(np.argmax(absz), absz.shape)
    lit = np.abs(b["mitsuba"][..., y]) > 1e-3 * np.abs(w["mitsuba"][y])
    rel_y = np.abs(b["rel"][..., y])[lit]
    return {
        "scene": name, "spectra": spectra, "res": res, "blocks": f"{k}x{k}",
        "comparable": export_info["comparable"], "warnings": export_info["warnings"],
        "mean_Y_unweave_cd_m2": float(w["unweave"][y]), "mean_Y_mitsuba": float(w["mitsuba"][y]),
        "mean_Y_rel_diff": float(w["rel"][y]), "mean_Y_z": float(w["z"][y]),
        "max_abs_z": float(absz.max()), "max_abs_z_block": [int(worst[0]), int(worst[1]), "XYZ"[worst[2]]],
        "max_abs_rel_block_Y": float(rel_y.max()) if rel_y.size else 0.0,
        "median_abs_rel_block_Y": float(np.median(rel_y)) if rel_y.size else 0.0,
        "critical_p": result["alpha1"], "tests": result["n_tests"], "failed_tests": result["failed_tests"],
        "pass": result["pass"],
    }


def print_table(summary, result, top):
    b = result["blocks"]
    print(f"\n== {summary['scene']} (--spectra {summary['spectra']}, {summary['res']}, {summary['blocks']} blocks)")
    for wmsg in summary["warnings"]:
        print(f"   warning: {wmsg}")
    print(f"   {'block':>9} {'ch':>2} {'unweave':>11} {'mitsuba':>11} {'diff':>11} {'rel':>8} {'z':>7}")
    absz = np.abs(b["z"]).reshape(-1)
    order = np.argsort(-absz)[:top]
    k = b["z"].shape[0]
    for idx in order:
        i, j, c = np.unravel_index(idx, b["z"].shape)
        print(f"   ({i:2d},{j:2d})  {'XYZ'[c]:>2} {b['unweave'][i, j, c]:11.5f} {b['mitsuba'][i, j, c]:11.5f} "
              f"{b['diff'][i, j, c]:+11.5f} {100 * b['rel'][i, j, c]:+7.2f}% {b['z'][i, j, c]:+7.2f}")
    w = result["whole"]
    for c in range(3):
        print(f"   {'image':>9} {'XYZ'[c]:>2} {w['unweave'][c]:11.5f} {w['mitsuba'][c]:11.5f} {w['diff'][c]:+11.5f} "
              f"{100 * w['rel'][c]:+7.2f}% {w['z'][c]:+7.2f}")
    verdict = "PASS" if summary["pass"] else f"FAIL ({summary['failed_tests']} of {summary['tests']} tests rejected)"
    print(f"   mean Y: unweave {summary['mean_Y_unweave_cd_m2']:.5f} cd/m2, Mitsuba {summary['mean_Y_mitsuba']:.5f} "
          f"({100 * summary['mean_Y_rel_diff']:+.3f} %); max |z| {summary['max_abs_z']:.2f}; max |rel| of lit "
          f"{k}x{k} Y blocks {100 * summary['max_abs_rel_block_Y']:.2f} %; Sidak p* = {summary['critical_p']:.2e} -> {verdict}")


def run_case(args, mitsuba, scene, spectra, tmp, label=None, unweave_scene=None, cache=None, extra=(),
             render_extra=()):
    res = args.res
    seeds = list(range(args.seeds))
    key = (scene, spectra, tuple(extra))
    outdir = os.path.join(tmp, f"{os.path.splitext(os.path.basename(scene))[0]}-{spectra}-{len(extra)}")
    info = export(args.unweave, scene, outdir, spectra, args.spp, res, args.max_depth, args.rr_depth, extra)
    t0 = time.time()
    if cache is not None and key in cache:
        m_imgs = cache[key]
    else:
        m_imgs = mitsuba.render(os.path.join(outdir, "scene.xml"), args.spp, seeds, 1000)
        if cache is not None:
            cache[key] = m_imgs
    t1 = time.time()
    u_imgs = unweave_render(args.unweave, unweave_scene or scene, args.spp, res, args.max_depth, args.rr_depth,
                            seeds, 0, tmp, args.threads, [*extra, *render_extra])
    t2 = time.time()
    result = compare(u_imgs, m_imgs, args.blocks, args.alpha, args.floor)
    name = label or " ".join([os.path.relpath(scene, ROOT),
                              *(os.path.basename(a) if os.path.isabs(a) else a for a in [*extra, *render_extra])])
    s = summarise(name, spectra, res, info, result, args.blocks)
    s["seconds_mitsuba"], s["seconds_unweave"] = round(t1 - t0, 2), round(t2 - t1, 2)
    print_table(s, result, args.top)
    if args.report:
        os.makedirs(args.report, exist_ok=True)
        stem = f"{os.path.splitext(os.path.basename(scene))[0]}-{spectra}" + ("-environment" if extra else "") \
            + "".join("-" + a.lstrip("-") for a in render_extra)
        if label:
            stem = label.replace(" ", "_").replace("/", "_")
        write_png(os.path.join(args.report, stem + "-relY.png"),
                  false_colour(result["blocks"]["rel"][..., 1], 0.05, 16))
        s["blocks_Y"] = {kk: result["blocks"][kk][..., 1].round(6).tolist() for kk in ("unweave", "mitsuba", "z")}
    return s


def load_shared(args):
    """Exports every model of GLTF_DIR/models.json and loads it in Mitsuba (no rendering)."""
    mitsuba = Mitsuba(args.variant)
    with open(os.path.join(args.load_shared, "models.json")) as f:
        models = json.load(f)
    tmp = tempfile.mkdtemp(prefix="unweave-mitsuba-load-")
    ok = True
    try:
        for m in models:
            src = os.path.join(args.load_shared, os.path.relpath(m["dir"], "gltf"), m["main"])
            out = os.path.join(tmp, m["name"])
            try:
                info = export(args.unweave, src, out, "explicit", 4, "64x64", args.max_depth, args.rr_depth)
                scene = mitsuba.mi.load_file(os.path.join(out, "scene.xml"))
                shapes = len(scene.shapes())
                print(f"{m['name']:32s} loaded: {shapes:3d} shapes, {len(scene.emitters())} emitters, "
                      f"{'comparable' if info['comparable'] else 'not comparable'} ({len(info['warnings'])} warnings)")
            except Exception as e:  # noqa: BLE001 - report every failing model
                ok = False
                print(f"{m['name']:32s} FAILED: {e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("OVERALL:", "PASS" if ok else "FAIL")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", help="glTF scenes (default with --ci: the cross-check scenes)")
    ap.add_argument("--spectra", default="explicit", help="explicit, rgb or explicit,rgb (ignored with --ci)")
    ap.add_argument("--variant", default="auto", help="scalar_spectral, llvm_ad_spectral, or auto (llvm if it loads)")
    ap.add_argument("--unweave", default=os.path.join(ROOT, "target", "release", "unweave"))
    ap.add_argument("--res", default="128x128")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel per seed")
    ap.add_argument("--seeds", type=int, default=8, help="independent renders per renderer")
    ap.add_argument("--max-depth", type=int, default=8)
    ap.add_argument("--rr-depth", type=int, default=5)
    ap.add_argument("--blocks", type=int, default=8, help="K for the K x K block grid")
    ap.add_argument("--alpha", type=float, default=0.01, help="family-wise significance level per scene")
    ap.add_argument("--floor", type=float, default=0.005, help="relative floor for deterministic differences")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--top", type=int, default=6, help="worst blocks printed per scene")
    ap.add_argument("--report", help="directory for the JSON summary and false-colour PNGs")
    ap.add_argument("--perturb", metavar="MATERIAL=FACTOR",
                    help="render unweave with MATERIAL's baseColorFactor scaled by FACTOR; the check must FAIL")
    ap.add_argument("--perturb-emission", metavar="MATERIAL=FACTOR",
                    help="render unweave with MATERIAL's emission scaled by FACTOR; the check must FAIL")
    ap.add_argument("--render-args", default="",
                    help="extra arguments of unweave's `render` only (e.g. \"--light-selection power\"), not --ci")
    ap.add_argument("--ci", action="store_true", help="every cross-check scene plus the perturbation tests (CI_PERTURBATIONS)")
    ap.add_argument("--load-shared", metavar="GLTF_DIR",
                    help="only export every scene listed in GLTF_DIR/models.json and check that Mitsuba loads it")
    args = ap.parse_args()
    if args.seeds < 2:
        ap.error("--seeds must be at least 2 (the noise is estimated from the seeds)")
    if not os.path.exists(args.unweave):
        print(f"error: {args.unweave} not found; run `cargo build --release` first", file=sys.stderr)
        return 2
    if args.load_shared:
        return load_shared(args)
    cases = []
    if args.ci:
        for scene, modes, extra, _, *render_extra in CI_SCENES:
            for mode in modes:
                cases.append((os.path.join(ROOT, scene), mode, extra, render_extra[0] if render_extra else []))
    for scene in args.scenes:
        for mode in args.spectra.split(","):
            cases.append((scene, mode, [], args.render_args.split()))
    if not cases:
        ap.error("no scenes given (or use --ci)")
    mitsuba = Mitsuba(args.variant)
    print(f"Mitsuba {mitsuba.version} {mitsuba.variant}; {args.res}, {args.seeds} seeds x {args.spp} spp, max depth "
          f"{args.max_depth}, rr depth {args.rr_depth}, alpha {args.alpha} (Sidak), floor {100 * args.floor:.2f} %")
    tmp = tempfile.mkdtemp(prefix="unweave-mitsuba-check-")
    if any("{sky}" in a for _, _, extra, _ in cases for a in extra):
        sky = os.path.join(tmp, "sky.exr")
        sky_map.write(sky)
        cases = [(scene, mode, [a.replace("{sky}", sky) for a in extra], rx) for scene, mode, extra, rx in cases]
    summaries, ok, cache = [], True, {}
    try:
        for scene, mode, extra, render_extra in cases:
            s = run_case(args, mitsuba, scene, mode, tmp, cache=cache, extra=extra, render_extra=render_extra)
            summaries.append(s)
            if s["comparable"] and not s["pass"]:
                ok = False
            if not s["comparable"]:
                print("   (export not comparable: reported, not counted)")
        perturbations = []
        if args.ci:
            perturbations += [(os.path.join(ROOT, scene), material, factor, what, rx)
                              for scene, material, factor, what, rx in CI_PERTURBATIONS]
        for what, spec in (("reflectance", args.perturb), ("emission", args.perturb_emission)):
            if spec:
                name, factor = spec.rsplit("=", 1)
                for scene, _, _, rx in cases[:1]:
                    perturbations.append((scene, name, float(factor), what, rx))
        for scene, material, factor, what, rx in perturbations:
            pscene = perturbed_copy(scene, material, factor, tmp, what)
            label = f"perturbed {os.path.basename(scene)} {material} {what} x{factor}"
            s = run_case(args, mitsuba, scene, "explicit", tmp, label=label, unweave_scene=pscene, cache=cache,
                         render_extra=rx)
            s["perturbation"] = {"material": material, "factor": factor, "quantity": what, "caught": not s["pass"]}
            summaries.append(s)
            if s["pass"]:
                print(f"   perturbation NOT caught: the check cannot see a {100 * (1 - factor):.0f} % error")
                ok = False
            else:
                print(f"   perturbation caught, as it must be")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if args.report:
        with open(os.path.join(args.report, "summary.json"), "w") as f:
            json.dump({"mitsuba": mitsuba.version, "variant": mitsuba.variant, "res": args.res, "spp": args.spp,
                       "seeds": args.seeds, "max_depth": args.max_depth, "rr_depth": args.rr_depth,
                       "alpha": args.alpha, "floor": args.floor, "blocks": args.blocks, "cases": summaries,
                       "pass": ok}, f, indent=1)
    print("\nOVERALL:", "PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
