#!/usr/bin/env python3
"""Cross-check `unweave color` against colour-science over many seeded random inputs.

    .venv/bin/python tools/colour_check.py target/release/unweave [--seed 1] [--jobs 2]

Runs the unweave binary (`--json`) and colour-science (the version pinned in
tools/requirements.txt) on the same inputs and prints, per quantity, the number of cases, the
largest absolute and relative difference and the tolerance, then `OVERALL: PASS` or
`OVERALL: FAIL` (exit status 1). docs/colorimetry.md, "Cross-check against colour-science",
lists the measured differences.

Like-for-like conventions (unweave's, reproduced on the colour-science side):

* Spectra. unweave reads a CSV as f32, interpolates linearly between the samples and holds the
  end values outside them, and integrates with a plain Riemann sum at every integer nm of the
  observer's table (360-830 nm; 390-830 nm for the CIE 2015 observers). The reference
  evaluates the same f32 samples with `np.interp` (linear, ends held) at those wavelengths and
  calls `colour.sd_to_XYZ(..., method="Integration")` on that 1 nm grid, where colour-science's
  integration is the same sum (k = 100 / sum(S ybar)). Built-in tables (CIE illuminants, the
  ColorChecker) come from colour-science's own datasets at their native spacing, interpolated
  the same way. colour-science's default ASTM E308 method (Sprague interpolation, E308 weights)
  is also reported for information: it is a different, equally legitimate convention.
* D series. unweave's `daylight:<K>`, D55 and D75 use M1, M2 unrounded;
  colour-science rounds them to 3 decimals by default (CIE 015:2004's recommendation, which
  reproduces the tabulated D55/D75). The like-for-like reference passes
  `M1_M2_rounding=False`; the tabulated values are reported for information.
* Blackbody. unweave uses the CODATA 2018 exact c2 = hc/k = 1.438777e-2 m K; colour-science
  c2 = 1.4388e-2 (ITS-90, CIE 015). Planck's law depends on c2 / (lambda T) only, so a
  colour-science temperature T_c corresponds to unweave's T_c * c2_codata / c2_colour; CCTs
  from colour-science are scaled by that ratio (and blackbody spectra are computed with
  colour.colorimetry.planck_law(..., c2=c2_codata)).
* CCT. unweave computes the minimum distance to the Planckian locus in CIE 1960 uv (the locus
  integrated with the chosen observer at 1 nm), i.e. colour-science's "Planck 1900" method
  with the same CMFs (run here with tight Nelder-Mead tolerances). Ohno 2013 is also compared.
* Luminous efficacy. colour-science integrates with np.trapezoid over the spectrum's own
  wavelengths; the reference puts the 1 nm samples 360-830 nm on a grid padded with a zero at
  359 and 831 nm, for which the trapezoid rule equals unweave's Riemann sum exactly.
* RGB spaces. unweave derives every RGB<->XYZ matrix from the primaries and the white (SMPTE
  RP 177); colour-science ships the published (rounded) matrices for sRGB and Adobe RGB. The
  reference uses colour-science's colourspaces with `use_derived_matrix_*` set; the stock
  matrices are reported for information.
* `convert`: RGB values are linear, white = 1; XYZ/xyY are relative, Y = 1 for the D65 white
  (0.3127, 0.3290); Lab/Luv use that white. ICtCp and Jzazbz take absolute XYZ in cd/m2 in both
  programs; unweave's relative Y = 1 is --white-cd-m2 cd/m2, so the reference is
  `colour.XYZ_to_ICtCp(XYZ * white_cd_m2, illuminant=D65, chromatic_adaptation_transform=None)`
  and `colour.XYZ_to_Jzazbz(XYZ * white_cd_m2)` (and the inverses divided by white_cd_m2).
* Dominant wavelength and excitation purity. The reference is where the ray from the white
  through the stimulus leaves the convex hull of colour-science's locus (scipy.spatial
  .ConvexHull; the hull's edge between its violet and red ends is the line of purples), with the
  wavelength interpolated along the hull edge; where a hull edge bridges a concave stretch of
  the tabulated locus, the farthest intersection with the 1 nm polyline of that stretch (what
  unweave uses), the hull edge's purity reported for information. colour-science's own
  `dominant_wavelength` / `excitation_purity` are reported for information only: they snap the
  wavelength to the nearest 1 nm sample, close the diagram between the table's first and last
  samples (a chord inside the diagram for the CIE 1964 and 2015 observers, whose loci turn
  back), and pick the "first" intersection with np.sort along the coordinate axis (x and y
  sorted separately), which can give a point off the ray.
* delta-e: ΔE94 with graphic-arts weights and the first colour as reference, in both.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings

warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402

import colour  # noqa: E402
from colour.colorimetry import (  # noqa: E402
    SDS_BASIS_FUNCTIONS_CIE_ILLUMINANT_D_SERIES,
    SDS_LEFS_PHOTOPIC,
)

# -- constants and name maps --------------------------------------------------------------------

C2_CODATA_M_K = 6.62607015e-34 * 299792458.0 / 1.380649e-23
C2_COLOUR_M_K = colour.colorimetry.blackbody.CONSTANT_C2
K_M_LM_PER_W = 683.0
D65_XY = np.array([0.3127, 0.3290])

OBSERVERS = {
    "cie1931-2": "CIE 1931 2 Degree Standard Observer",
    "cie1964-10": "CIE 1964 10 Degree Standard Observer",
    "cie2015-2": "CIE 2015 2 Degree Standard Observer",
    "cie2015-10": "CIE 2015 10 Degree Standard Observer",
}

# unweave built-in illuminant -> colour-science SDS_ILLUMINANTS key.
ILLUMINANTS = {
    "D65": "D65",
    "D50": "D50",
    "A": "A",
    "E": "E",
    "F2": "FL2",
    "F7": "FL7",
    "F11": "FL11",
    "FL3.1": "FL3.1",
    "FL3.8": "FL3.8",
    "LED-B1": "LED-B1",
    "LED-B4": "LED-B4",
    "LED-V1": "LED-V1",
}
# Computed from the S0 S1 S2 basis in unweave (CCT in K).
DAYLIGHT_BUILTINS = {"D55": 5503.0, "D75": 7504.0}

RGB_SPACES = {
    "srgb": "sRGB",
    "display-p3": "Display P3",
    "dci-p3": "DCI-P3",
    "rec2020": "ITU-R BT.2020",
    "acescg": "ACEScg",
    "aces2065-1": "ACES2065-1",
    "adobe-rgb": "Adobe RGB (1998)",
}
NON_RGB = ["xyz", "xyy", "lab", "luv", "ictcp", "jzazbz"]
CATS = {"bradford": "Bradford", "cat02": "CAT02", "von-kries": "Von Kries"}

PATCHES = [
    "dark_skin", "light_skin", "blue_sky", "foliage", "blue_flower", "bluish_green", "orange",
    "purplish_blue", "moderate_red", "purple", "yellow_green", "orange_yellow", "blue", "green",
    "red", "yellow", "magenta", "cyan", "white_9_5", "neutral_8", "neutral_6_5", "neutral_5",
    "neutral_3_5", "black_2",
]


def derived_space(name: str):
    """colour-science's colourspace with its matrices derived from primaries + white."""
    cs = colour.RGB_COLOURSPACES[RGB_SPACES[name]].copy()
    cs.use_derived_matrix_RGB_to_XYZ = True
    cs.use_derived_matrix_XYZ_to_RGB = True
    return cs


# -- comparison bookkeeping ---------------------------------------------------------------------


class Check:
    """One compared quantity: |got - want| <= atol + rtol |want| for every component."""

    def __init__(self, name: str, atol: float, rtol: float, info: bool = False):
        self.name, self.atol, self.rtol, self.info = name, atol, rtol, info
        self.n = 0
        self.max_abs = 0.0
        self.max_rel = 0.0
        self.fail = 0
        self.worst = ""

    def add(self, got, want, label: str):
        got = np.atleast_1d(np.asarray(got, dtype=float))
        want = np.atleast_1d(np.asarray(want, dtype=float))
        self.n += 1
        if got.shape != want.shape or not np.all(np.isfinite(got)):
            self.fail += 1
            self.worst = f"{label}: got {got.tolist()} want {want.tolist()}"
            self.max_abs = math.inf
            return
        diff = np.abs(got - want)
        rel = diff / np.maximum(np.abs(want), 1e-300)
        excess = diff - (self.atol + self.rtol * np.abs(want))
        if np.max(diff) >= self.max_abs and self.max_abs != math.inf:
            self.worst = f"{label}: got {got.tolist()} want {want.tolist()}"
        self.max_abs = max(self.max_abs, float(np.max(diff)))
        self.max_rel = max(self.max_rel, float(np.max(np.where(diff > 0, rel, 0.0))))
        if np.any(excess > 0):
            self.fail += 1
            self.worst = f"{label}: got {got.tolist()} want {want.tolist()}"

    @property
    def ok(self) -> bool:
        return self.fail == 0 and self.n > 0


class Report:
    def __init__(self):
        self.checks: dict[str, Check] = {}

    def check(self, name: str, atol: float, rtol: float, info: bool = False) -> Check:
        if name not in self.checks:
            self.checks[name] = Check(name, atol, rtol, info)
        return self.checks[name]

    def print(self, verbose: bool) -> bool:
        width = max(len(c.name) for c in self.checks.values())
        print(f"{'quantity':<{width}}  {'n':>4}  {'over':>4}  {'max |Δ|':>9}  {'max rel':>9}  "
              f"{'tolerance':<19}  result")
        ok = True
        for c in self.checks.values():
            tol = f"{c.atol:.0e} + {c.rtol:.0e}·|x|"
            status = "PASS" if c.ok else "FAIL"
            if c.info:
                status = "info" if c.ok else "info (exceeds)"
            else:
                ok &= c.ok
            print(f"{c.name:<{width}}  {c.n:>4}  {c.fail:>4}  {c.max_abs:9.2e}  {c.max_rel:9.2e}  "
                  f"{tol:<19}  {status}")
            if (not c.ok and not c.info) or (verbose and c.worst):
                print(f"    worst: {c.worst}")
        return ok


# -- running unweave ----------------------------------------------------------------------------


class Unweave:
    def __init__(self, binary: str, jobs: int):
        self.binary = binary
        self.pool = concurrent.futures.ThreadPoolExecutor(max_workers=jobs)
        self.calls = 0

    def _run(self, args: list[str]) -> dict:
        p = subprocess.run([self.binary, "color", args[0], "--json", *args[1:]], capture_output=True,
                           text=True, check=False)
        if p.returncode != 0:
            raise RuntimeError(f"unweave color {' '.join(args)} failed: {p.stderr.strip()}")
        return json.loads(p.stdout)

    def run_all(self, arg_lists: list[list[str]]) -> list[dict]:
        self.calls += len(arg_lists)
        return list(self.pool.map(self._run, arg_lists))


def num(v: float) -> str:
    return repr(float(v))


# -- spectra ------------------------------------------------------------------------------------


def f32(values) -> np.ndarray:
    """Values as unweave stores them (f32), back in f64."""
    return np.asarray(values, dtype=np.float32).astype(np.float64)


def random_grid(rng: np.random.Generator, i: int) -> np.ndarray:
    kind = i % 5
    if kind == 0:
        return np.arange(380.0, 780.0 + 1e-9, 5.0)
    if kind == 1:
        return np.arange(400.0, 700.0 + 1e-9, 10.0)
    if kind == 2:
        return np.arange(360.0, 830.0 + 1e-9, 1.0)
    # Uneven grids, with non-integer wavelengths.
    lo, hi = (380.0, 780.0) if kind == 3 else (400.0, 700.0)
    steps = rng.uniform(0.7, 17.0, size=200)
    wl = lo + np.concatenate([[0.0], np.cumsum(steps)])
    wl = np.round(wl[wl < hi], 2)
    return f32(np.append(wl, hi))  # unweave reads wavelengths as f32 too


def random_spectrum(rng: np.random.Generator, wl: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """A smooth positive spectrum: a floor plus 1-4 Gaussians, scaled into [lo, hi]."""
    v = np.full_like(wl, rng.uniform(0.0, 0.3))
    for _ in range(rng.integers(1, 5)):
        v += rng.uniform(0.1, 1.0) * np.exp(
            -0.5 * ((wl - rng.uniform(380.0, 780.0)) / rng.uniform(8.0, 120.0)) ** 2)
    v = lo + (hi - lo) * v / v.max()
    return f32(v)


def write_csv(path: str, wl: np.ndarray, values: np.ndarray):
    with open(path, "w", encoding="utf-8") as f:
        f.write("# random test spectrum, tools/colour_check.py\nwavelength_nm,value\n")
        for w, v in zip(wl, values):
            f.write(f"{float(w)!r},{float(v)!r}\n")


def cmfs_of(observer: str):
    return colour.MSDS_CMFS[OBSERVERS[observer]]


def on_grid(wl_nm: np.ndarray, wl: np.ndarray, values: np.ndarray) -> np.ndarray:
    """unweave's evaluation of a table: linear interpolation, end values held."""
    return np.interp(wl_nm, wl, values)


def daylight_table(cct_k: float, rounding: bool) -> tuple[np.ndarray, np.ndarray]:
    xy = colour.temperature.CCT_to_xy_CIE_D(cct_k)
    sd = colour.sd_CIE_illuminant_D_series(xy, M1_M2_rounding=rounding)
    return sd.wavelengths, f32(sd.values)


def illuminant_table(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(wavelengths, values) of an unweave built-in illuminant, from colour-science data."""
    if name in DAYLIGHT_BUILTINS:
        return daylight_table(DAYLIGHT_BUILTINS[name], rounding=False)
    sd = colour.SDS_ILLUMINANTS[ILLUMINANTS[name]]
    return sd.wavelengths, f32(sd.values)


def colorchecker_table(patch: str) -> tuple[np.ndarray, np.ndarray]:
    cc = colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"]
    key = {p: k for k, p in zip(cc.keys(), PATCHES)}[patch]
    sd = cc[key]
    return sd.wavelengths, f32(sd.values)


def sd_on(cmfs, values_nm) -> colour.SpectralDistribution:
    return colour.SpectralDistribution(values_nm, cmfs.wavelengths)


def planck_shape(temperature_k: float, wl_nm: np.ndarray) -> np.ndarray:
    """unweave's `blackbody:<K>`: Planck (CODATA c2) over its value at the Wien peak."""
    t = float(np.float32(temperature_k))
    peak_nm = C2_CODATA_M_K / (4.965114231744276 * t) * 1e9
    peak_nm = min(max(peak_nm, 360.0), 830.0)
    law = lambda l_nm: colour.colorimetry.planck_law(np.asarray(l_nm) * 1e-9, t, c2=C2_CODATA_M_K)  # noqa
    scale = float(np.float32(1.0 / (float(law(peak_nm)) * 1e-9)))
    return f32(law(wl_nm) * 1e-9) * scale


# -- the checks ---------------------------------------------------------------------------------


def check_reflectances(uw: Unweave, rep: Report, rng: np.random.Generator, tmp: str, n: int):
    cases = []  # (args, R on wavelengths (wl, values), illuminant name, observer, adapt)
    illum_names = list(ILLUMINANTS) + list(DAYLIGHT_BUILTINS)
    obs_names = list(OBSERVERS)
    adapts = [None, "bradford", "cat02", "von-kries"]
    k = 0
    for i in range(n):
        wl = random_grid(rng, i)
        values = random_spectrum(rng, wl, rng.uniform(0.0, 0.2), rng.uniform(0.3, 0.95))
        path = os.path.join(tmp, f"reflectance_{i}.csv")
        write_csv(path, wl, values)
        for _ in range(3):
            illum = illum_names[k % len(illum_names)]
            obs = obs_names[(k // 2) % len(obs_names)]
            adapt = adapts[k % len(adapts)]
            k += 1
            cases.append((path, (wl, values), illum, obs, adapt))
    for j, patch in enumerate(PATCHES):
        for r in range(2):
            illum = illum_names[(2 * j + r) % len(illum_names)]
            obs = obs_names[(j + r) % len(obs_names)]
            adapt = adapts[(j + r) % len(adapts)]
            cases.append((f"colorchecker:{patch}", colorchecker_table(patch), illum, obs, adapt))

    args = []
    for ref, _, illum, obs, adapt in cases:
        a = ["spectrum", ref, "--illuminant", illum, "--observer", obs]
        if adapt:
            a += ["--adapt", adapt]
        args.append(a)
    results = uw.run_all(args)

    srgb = derived_space("srgb")
    srgb_stock = colour.RGB_COLOURSPACES["sRGB"]
    for (ref, (wl, values), illum, obs, adapt), out in zip(cases, results):
        label = f"{ref} under {illum}, {obs}, adapt={adapt}"
        cmfs = cmfs_of(obs)
        lam = cmfs.wavelengths
        r = on_grid(lam, wl, np.maximum(values, 0.0))
        iwl, ivals = illuminant_table(illum)
        s = on_grid(lam, iwl, ivals)
        sd_r, sd_s = sd_on(cmfs, r), sd_on(cmfs, s)
        xyz = colour.sd_to_XYZ(sd_r, cmfs, sd_s, method="Integration")
        white = colour.sd_to_XYZ(sd_on(cmfs, np.ones_like(lam)), cmfs, sd_s, method="Integration")
        white_xy = colour.XYZ_to_xy(white)
        rep.check("reflectance XYZ (Y=100)", 1e-9, 1e-6).add(out["XYZ"], xyz, label)
        xyy = colour.XYZ_to_xyY(xyz)
        rep.check("reflectance xyY", 1e-8, 1e-6).add(out["xyY"], xyy, label)
        uv = colour.xy_to_Luv_uv(xyy[:2])
        rep.check("reflectance u'v'", 1e-8, 1e-6).add(out["uv_prime"], uv, label)
        lab = colour.XYZ_to_Lab(xyz / 100.0, white_xy)
        rep.check("reflectance CIELAB", 1e-6, 1e-6).add(out["Lab"], lab, label)
        cat = CATS[adapt] if adapt else None
        lin = colour.XYZ_to_RGB(xyz / 100.0, srgb, illuminant=white_xy,
                                chromatic_adaptation_transform=cat)
        rep.check("reflectance sRGB linear", 1e-8, 1e-6).add(out["srgb_linear"], lin, label)
        enc = colour.cctf_encoding(np.clip(lin, 0.0, 1.0), "sRGB")
        rep.check("reflectance sRGB encoded", 1e-7, 1e-6).add(out["srgb_encoded"], enc, label)
        stock = colour.XYZ_to_RGB(xyz / 100.0, srgb_stock, illuminant=white_xy,
                                  chromatic_adaptation_transform=cat)
        rep.check("  info: sRGB linear vs stock IEC matrix", 1e-3, 0.0, info=True).add(
            out["srgb_linear"], stock, label)
        check_dominant(rep, out, obs, xyy[:2], white_xy, label)
        # Information: colour-science's default ASTM E308 method on the raw table.
        uniform = len(set(np.round(np.diff(wl), 3))) == 1
        if obs == "cie1931-2" and illum in ILLUMINANTS and uniform:
            sd_raw = colour.SpectralDistribution(values, wl)
            astm = colour.sd_to_XYZ(sd_raw, cmfs, colour.SDS_ILLUMINANTS[ILLUMINANTS[illum]])
            rep.check("  info: XYZ vs colour ASTM E308 default", 0.5, 0.0, info=True).add(
                out["XYZ"], astm, label)


_HULLS: dict = {}


def locus_hull(obs: str):
    """The observer's spectral locus in xy (1 nm samples with x+y+z > 0) and the edges of its
    convex hull (scipy.spatial.ConvexHull): the boundary of the chromaticity diagram."""
    if obs not in _HULLS:
        from scipy.spatial import ConvexHull  # noqa: PLC0415

        cmfs = cmfs_of(obs)
        keep = cmfs.values.sum(axis=1) > 0
        lam, xy = cmfs.wavelengths[keep], colour.XYZ_to_xy(cmfs.values[keep])
        verts = ConvexHull(xy).vertices
        edges = [(verts[i], verts[(i + 1) % len(verts)]) for i in range(len(verts))]
        _HULLS[obs] = (lam, xy, edges)
    return _HULLS[obs]


def ray_segment(origin, direction, p0, p1):
    """(t, u) of the intersection of origin + t·direction with p0 + u·(p1 − p0), or None."""
    e = p1 - p0
    den = direction[0] * e[1] - direction[1] * e[0]
    if abs(den) < 1e-300:
        return None
    w = p0 - origin
    t = (w[0] * e[1] - w[1] * e[0]) / den
    u = (w[0] * direction[1] - w[1] * direction[0]) / den
    return (t, u) if t > 0 and -1e-12 <= u <= 1 + 1e-12 else None


def hull_hit(obs: str, origin: np.ndarray, direction: np.ndarray):
    """Where the ray origin + t·direction leaves the diagram, the convex hull of the locus:
    (xy, wavelength or None on the line of purples, hull_xy, bridged). Where the hull edge
    bridges a concave stretch of the tabulated locus (bridged = True), the point and the
    wavelength are the farthest intersection with the 1 nm polyline of that stretch, and hull_xy
    is the point on the hull edge."""
    lam, xy, edges = locus_hull(obs)
    verts = sorted({int(k) for edge in edges for k in edge}, key=lambda k: lam[k])
    ends = {verts[0], verts[-1]}  # the line of purples joins the hull's violet and red ends
    best = None
    for i, j in edges:
        hit = ray_segment(origin, direction, xy[i], xy[j])
        if hit is not None and (best is None or hit[0] > best[0]):
            best = (hit[0], hit[1], int(i), int(j))
    _, u, i, j = best
    hull_xy = xy[i] + u * (xy[j] - xy[i])
    if {i, j} == ends and abs(i - j) > 1:
        return hull_xy, None, hull_xy, False
    if abs(i - j) == 1:
        return hull_xy, lam[i] + u * (lam[j] - lam[i]), hull_xy, False
    lo, hi = min(i, j), max(i, j)
    far = None
    for k in range(lo, hi):
        hit = ray_segment(origin, direction, xy[k], xy[k + 1])
        if hit is not None and (far is None or hit[0] > far[0] * (1 + 1e-9)):
            far = (hit[0], hit[1], k)
    _, u, k = far
    return xy[k] + u * (xy[k + 1] - xy[k]), lam[k] + u * (lam[k + 1] - lam[k]), hull_xy, True


def check_dominant(rep: Report, out: dict, obs: str, xy: np.ndarray, white_xy: np.ndarray,
                   label: str):
    """Dominant wavelength and excitation purity against the ray's exit from the convex hull of
    colour-science's locus, and against colour-science's own functions (information)."""
    d = xy - white_xy
    boundary, wl, hull_xy, bridged = hull_hit(obs, white_xy, d)
    pe = float(np.linalg.norm(d) / np.linalg.norm(boundary - white_xy))
    if wl is None:
        wl = -hull_hit(obs, white_xy, -d)[1]
    got = out["dominant_wavelength_nm"]
    where = "polyline in a concave stretch" if bridged else "convex hull"
    rep.check(f"dominant wavelength nm (vs {where})", 1e-3, 0.0).add(got, wl, label)
    rep.check(f"excitation purity (vs {where})", 1e-9, 1e-6).add(
        out["excitation_purity"], pe, label)
    if bridged:
        pe_hull = float(np.linalg.norm(d) / np.linalg.norm(hull_xy - white_xy))
        rep.check("  info: excitation purity, polyline vs hull edge", 1e-3, 0.0,
                  info=True).add(out["excitation_purity"], pe_hull, label)
    wl_c, xy_wl, _ = colour.dominant_wavelength(xy, white_xy, cmfs_of(obs))
    # colour-science takes np.sort(intersections, axis=1)[:, 0]: x and y sorted separately, so
    # with several intersections its point can be off the ray; those cases are counted apart.
    on_ray = abs((xy_wl - white_xy)[0] * d[1] - (xy_wl - white_xy)[1] * d[0]) < 1e-9
    if on_ray:
        rep.check("  info: dominant nm vs colour (snaps to 1 nm)", 1.0, 0.0, info=True).add(
            got, float(wl_c), label)
        rep.check("  info: excitation purity vs colour", 1e-9, 1e-6, info=True).add(
            out["excitation_purity"], colour.excitation_purity(xy, white_xy, cmfs_of(obs)),
            label)
    else:
        rep.check("  info: colour's boundary point off the ray (skipped)", 0.0, 0.0,
                  info=True).add(0.0, 0.0, label)


def check_emission(uw: Unweave, rep: Report, rng: np.random.Generator, tmp: str, n: int):
    cases = []  # (reference, (wl, values) or None, observer, temperature or None)
    obs_names = list(OBSERVERS)
    for i in range(n):
        wl = random_grid(rng, i + 1)
        values = random_spectrum(rng, wl, rng.uniform(0.0, 0.002), rng.uniform(0.005, 0.05))
        path = os.path.join(tmp, f"emission_{i}.csv")
        write_csv(path, wl, values)
        cases.append((path, (wl, values), obs_names[i % len(obs_names)]))
    for t in [1200, 1850, 2700, 3200, 4100, 5000, 6500, 9300, 15000, 40000]:
        cases.append((f"blackbody:{t}", None, "cie1931-2"))
    for t in [4000, 5003, 6504, 8000, 12000, 25000]:
        cases.append((f"daylight:{t}", None, "cie1931-2"))
    for name in list(ILLUMINANTS) + list(DAYLIGHT_BUILTINS):
        cases.append((name, None, "cie1931-2"))
    cases.append(("D65", None, "cie1964-10"))
    cases.append(("blackbody:3000", None, "cie1964-10"))

    results = uw.run_all([["spectrum", ref, "--emissive", "--observer", obs]
                          for ref, _, obs in cases])
    lef = SDS_LEFS_PHOTOPIC["CIE 1924 Photopic Standard Observer"]
    for (ref, table, obs), out in zip(cases, results):
        label = f"{ref}, {obs}"
        cmfs = cmfs_of(obs)
        lam = np.arange(360.0, 831.0)
        if table is not None:
            spd = on_grid(lam, *table)
        elif ref.startswith("blackbody:"):
            spd = planck_shape(float(ref.split(":")[1]), lam)
        elif ref.startswith("daylight:"):
            spd = on_grid(lam, *daylight_table(float(ref.split(":")[1]), rounding=False))
        else:
            spd = on_grid(lam, *illuminant_table(ref))
        spd_obs = spd[(lam >= cmfs.wavelengths[0]) & (lam <= cmfs.wavelengths[-1])]
        xyz = colour.sd_to_XYZ(sd_on(cmfs, spd_obs), cmfs, k=K_M_LM_PER_W, method="Integration")
        rep.check("emission XYZ (cd/m2, K_m=683)", 1e-9, 1e-6).add(out["XYZ"], xyz, label)
        rep.check("emission xyY", 1e-8, 1e-6).add(out["xyY"], colour.XYZ_to_xyY(xyz), label)
        # Trapezoid over 359..831 with zero ends = Riemann sum over 360..830.
        padded = colour.SpectralDistribution(np.concatenate([[0.0], spd, [0.0]]),
                                             np.arange(359.0, 832.0))
        lum = colour.luminous_flux(padded, lef, K_m=K_M_LM_PER_W)
        # Luminance is V(lambda)-weighted whatever observer gives XYZ.
        rep.check("emission luminance cd/m2 (V(λ), any observer)", 1e-9, 1e-6).add(
            out["luminance_cd_m2"], lum, label)
        eff = colour.luminous_efficacy(padded, lef)
        rep.check("luminous efficacy lm/W", 1e-9, 1e-6).add(
            out["luminous_efficacy_lm_w"], eff, label)
        uv = colour.UCS_to_uv(colour.XYZ_to_UCS(xyz))
        planck = colour.temperature.uv_to_CCT_Planck1900(
            uv, cmfs, optimisation_kwargs={"options": {"fatol": 1e-16, "xatol": 1e-7}})
        cct_ref = float(planck) * C2_CODATA_M_K / C2_COLOUR_M_K
        cct = out["cct_k"]
        if cct is None or not 1000.0 < cct_ref < 100000.0:
            rep.check("CCT defined in both", 0.0, 0.0).add(
                0.0 if (cct is None) == (not 1000.0 < cct_ref < 100000.0) else 1.0, 0.0, label)
            continue
        rep.check("CCT K vs colour Planck 1900 (c2-scaled)", 1e-6, 2e-7).add(cct, cct_ref, label)
        ohno = colour.temperature.uv_to_CCT_Ohno2013(uv, cmfs)[0] * C2_CODATA_M_K / C2_COLOUR_M_K
        rep.check("CCT K vs colour Ohno 2013 (c2-scaled)", 1.0, 0.0).add(cct, ohno, label)


def check_daylight_rounding(uw: Unweave, rep: Report):
    """Information: unweave's D55/D75 (M1, M2 unrounded) against CIE's tabulated ones."""
    cmfs = cmfs_of("cie1931-2")
    lam = cmfs.wavelengths
    outs = uw.run_all([["spectrum", n, "--emissive"] for n in DAYLIGHT_BUILTINS])
    for name, out in zip(DAYLIGHT_BUILTINS, outs):
        sd = colour.SDS_ILLUMINANTS[name]
        xy = colour.XYZ_to_xy(colour.sd_to_XYZ(sd_on(cmfs, on_grid(lam, sd.wavelengths,
                                                                  sd.values)), cmfs,
                                               method="Integration"))
        rep.check("  info: D55/D75 xy vs CIE tabulated (M1,M2 rounded)", 1e-4, 0.0,
                  info=True).add(out["xyY"][:2], xy, name)


def rgb_to_xyz_ref(name: str, v, adapt):
    cs = derived_space(name)
    xyz = cs.matrix_RGB_to_XYZ @ np.asarray(v)
    if adapt and not np.array_equal(cs.whitepoint, D65_XY):
        m = colour.adaptation.matrix_chromatic_adaptation_VonKries(
            colour.xy_to_XYZ(cs.whitepoint), colour.xy_to_XYZ(D65_XY), CATS[adapt])
        xyz = m @ xyz
    return xyz


def xyz_to_rgb_ref(name: str, xyz, adapt):
    cs = derived_space(name)
    if adapt and not np.array_equal(cs.whitepoint, D65_XY):
        m = colour.adaptation.matrix_chromatic_adaptation_VonKries(
            colour.xy_to_XYZ(D65_XY), colour.xy_to_XYZ(cs.whitepoint), CATS[adapt])
        xyz = m @ np.asarray(xyz)
    return cs.matrix_XYZ_to_RGB @ np.asarray(xyz)


def to_xyz_ref(space: str, v, white_cd_m2: float, adapt):
    if space in RGB_SPACES:
        return rgb_to_xyz_ref(space, v, adapt)
    v = np.asarray(v, dtype=float)
    return {
        "xyz": lambda: v,
        "xyy": lambda: colour.xyY_to_XYZ(v),
        "lab": lambda: colour.Lab_to_XYZ(v, D65_XY),
        "luv": lambda: colour.Luv_to_XYZ(v, D65_XY),
        "ictcp": lambda: colour.ICtCp_to_XYZ(v, D65_XY, None) / white_cd_m2,
        "jzazbz": lambda: colour.Jzazbz_to_XYZ(v) / white_cd_m2,
    }[space]()


def from_xyz_ref(space: str, xyz, white_cd_m2: float, adapt):
    if space in RGB_SPACES:
        return xyz_to_rgb_ref(space, xyz, adapt)
    xyz = np.asarray(xyz, dtype=float)
    return {
        "xyz": lambda: xyz,
        "xyy": lambda: colour.XYZ_to_xyY(xyz),
        "lab": lambda: colour.XYZ_to_Lab(xyz, D65_XY),
        "luv": lambda: colour.XYZ_to_Luv(xyz, D65_XY),
        "ictcp": lambda: colour.XYZ_to_ICtCp(xyz * white_cd_m2, D65_XY, None),
        "jzazbz": lambda: colour.XYZ_to_Jzazbz(xyz * white_cd_m2),
    }[space]()


def check_convert(uw: Unweave, rep: Report, rng: np.random.Generator):
    spaces = list(RGB_SPACES) + NON_RGB
    cases = []  # (from, to, values, white, adapt)
    srgb = derived_space("srgb")
    for a in spaces:
        for b in spaces:
            if a == b:
                continue
            for adapt in [None, None, ["bradford", "cat02", "von-kries"][len(cases) % 3]]:
                if adapt and not any(s in ("acescg", "aces2065-1", "dci-p3") for s in (a, b)):
                    continue
                white = float(rng.choice([100.0, 203.0, 1000.0]))
                # Positive linear sRGB, some of it HDR (up to 4× the diffuse white).
                rgb = rng.uniform(0.005, 1.0, 3) * rng.choice([1.0, 1.0, 4.0])
                xyz = srgb.matrix_RGB_to_XYZ @ rgb
                src = from_xyz_ref(a, xyz, white, adapt)
                cases.append((a, b, np.asarray(src, dtype=float), white, adapt))
    args = []
    for a, b, v, white, adapt in cases:
        x = ["convert", "--from", a, "--to", b, "--white-cd-m2", num(white)]
        if adapt:
            x += ["--adapt", adapt]
        args.append(x + ["--"] + [num(c) for c in v])
    outs = uw.run_all(args)
    back_args = []
    for (a, b, v, white, adapt), out in zip(cases, outs):
        ref = from_xyz_ref(b, to_xyz_ref(a, v, white, adapt), white, adapt)
        kind = "RGB" if b in RGB_SPACES else b
        rep.check(f"convert -> {kind}", 1e-10, 1e-9).add(out["value"], ref,
                                                         f"{a}->{b} {v.tolist()} w={white}"
                                                         f" adapt={adapt}")
        x = ["convert", "--from", b, "--to", a, "--white-cd-m2", num(white)]
        if adapt:
            x += ["--adapt", adapt]
        back_args.append(x + ["--"] + [num(c) for c in out["value"]])
    backs = uw.run_all(back_args)
    for (a, b, v, white, adapt), back in zip(cases, backs):
        rep.check("convert round trip A->B->A", 1e-10, 1e-9).add(back["value"], v, f"{a}->{b}->{a}")
    # Information: colour-science's stock (published) matrices.
    for name in ("srgb", "adobe-rgb"):
        rgb = rng.uniform(0.0, 1.0, 3)
        out = uw.run_all([["convert", "--from", name, "--to", "xyz", "--"] +
                          [num(c) for c in rgb]])[0]
        stock = colour.RGB_COLOURSPACES[RGB_SPACES[name]].matrix_RGB_to_XYZ @ rgb
        rep.check("  info: RGB->XYZ vs stock published matrix", 1e-3, 0.0, info=True).add(
            out["value"], stock, name)


def check_delta_e(uw: Unweave, rep: Report, rng: np.random.Generator, n: int):
    pairs = []
    for i in range(n):
        l1, l2 = rng.uniform(0.0, 100.0, 2)
        if i % 3 == 0:
            a1, b1, a2, b2 = rng.uniform(-100.0, 100.0, 4)
        else:
            # Near the hue discontinuities: hues about 180° apart, or straddling 0°/360°.
            c1, c2 = rng.uniform(0.5, 60.0, 2)
            h1 = rng.uniform(0.0, 360.0) if i % 3 == 1 else rng.uniform(-3.0, 3.0)
            h2 = h1 + (180.0 + rng.uniform(-2.0, 2.0) if i % 3 == 1 else rng.uniform(-3.0, 3.0))
            a1, b1 = c1 * math.cos(math.radians(h1)), c1 * math.sin(math.radians(h1))
            a2, b2 = c2 * math.cos(math.radians(h2)), c2 * math.sin(math.radians(h2))
        pairs.append((np.array([l1, a1, b1]), np.array([l2, a2, b2])))
    # Sharma et al. 2005's exact 180° case and an achromatic colour.
    pairs.append((np.array([50.0, 2.5, 0.0]), np.array([50.0, -2.5, 0.0])))
    pairs.append((np.array([60.0, 0.0, 0.0]), np.array([40.0, 10.0, -20.0])))
    formulas = {"76": "CIE 1976", "94": "CIE 1994", "2000": "CIE 2000"}
    cases = [(f, p) for f in formulas for p in pairs]
    outs = uw.run_all([["delta-e", "--formula", f, "--"] + [num(x) for x in np.concatenate(p)]
                       for f, p in cases])
    for (f, (p1, p2)), out in zip(cases, outs):
        ref = colour.delta_E(p1, p2, method=formulas[f])
        rep.check(f"delta-e {formulas[f]}", 1e-10, 1e-9).add(out["delta_e"], ref,
                                                              f"{p1.tolist()} {p2.tolist()}")


def check_tables(rep: Report, repo: str):
    """unweave's embedded tables against colour-science's datasets (the data both use)."""
    def read(path):
        rows = [ln.split(",") for ln in open(os.path.join(repo, path), encoding="utf-8")
                if ln.strip() and not ln.startswith("#")]
        return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])

    for path, keys in [("data/illuminants/cie_d65.csv", ["D65"]),
                       ("data/illuminants/cie_d50.csv", ["D50"]),
                       ("data/illuminants/cie_a.csv", ["A"]),
                       ("data/illuminants/cie_fl1-fl12.csv", None),
                       ("data/illuminants/cie_fl3.1-fl3.15.csv", None),
                       ("data/illuminants/cie_led_series.csv", None)]:
        head, t = read(path)
        for j, col in enumerate(head[1:]):
            key = keys[j] if keys else col.strip().replace("F", "FL", 1) if col.startswith(
                "F") and not col.startswith("FL") else col.strip()
            sd = colour.SDS_ILLUMINANTS[key]
            want = np.interp(t[:, 0], sd.wavelengths, sd.values)
            rep.check("data: illuminant tables", 1e-9, 5e-6).add(t[:, 1 + j], want, key)
    head, t = read("data/reflectances/colorchecker_n_ohta.csv")
    cc = colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"]
    for j, key in enumerate(cc.keys()):
        sd = cc[key]
        want = np.interp(t[:, 0], sd.wavelengths, sd.values)
        rep.check("data: ColorChecker N Ohta", 1e-9, 1e-6).add(t[:, 1 + j], want, key)
    head, t = read("data/illuminants/cie_d_series_basis_s0_s1_s2.csv")
    for j, key in enumerate(["S0", "S1", "S2"]):
        sd = SDS_BASIS_FUNCTIONS_CIE_ILLUMINANT_D_SERIES[key]
        want = np.interp(t[:, 0], sd.wavelengths, sd.values)
        rep.check("data: D-series basis S0 S1 S2", 1e-9, 1e-6).add(t[:, 1 + j], want, key)
    for obs, path in [("cie1931-2", "data/cmfs/cie1931_2deg_xyz.csv"),
                      ("cie1964-10", "data/cmfs/cie1964_10deg_xyz.csv"),
                      ("cie2015-2", "data/cmfs/cie2015_2deg_xyz.csv"),
                      ("cie2015-10", "data/cmfs/cie2015_10deg_xyz.csv")]:
        _, t = read(path)
        cmfs = cmfs_of(obs)
        rep.check("data: CMF tables", 1e-12, 1e-9).add(t[:, 1:].ravel(), cmfs.values.ravel(), obs)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("unweave", help="path to the unweave binary")
    ap.add_argument("--seed", type=int, default=20261213)
    ap.add_argument("--jobs", type=int, default=2, help="unweave processes at once")
    ap.add_argument("--verbose", action="store_true", help="print the worst case of every row")
    a = ap.parse_args()
    if not os.access(a.unweave, os.X_OK):
        print(f"{a.unweave}: not an executable (build with `cargo build --release`)",
              file=sys.stderr)
        return 2
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    rng = np.random.default_rng(a.seed)
    uw = Unweave(a.unweave, a.jobs)
    rep = Report()
    start = time.monotonic()
    print(f"unweave color vs colour-science {colour.__version__}, seed {a.seed}")
    with tempfile.TemporaryDirectory(prefix="colour_check_") as tmp:
        check_tables(rep, repo)
        check_reflectances(uw, rep, rng, tmp, 30)
        check_emission(uw, rep, rng, tmp, 12)
        check_daylight_rounding(uw, rep)
        check_convert(uw, rep, rng)
        check_delta_e(uw, rep, rng, 60)
    ok = rep.print(a.verbose)
    print(f"{uw.calls} unweave runs, {time.monotonic() - start:.1f} s")
    print(f"OVERALL: {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
