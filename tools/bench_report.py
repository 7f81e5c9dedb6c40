#!/usr/bin/env python3
"""Markdown tables (for docs/performance.md) from the JSON that tools/bench.py writes.

  tools/bench_report.py bench/2026-12-13-1f0fc72.json [more.json ...]
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench import ratios  # noqa: E402  (recomputed, so older JSON gets every ratio)


def scene_tables(sc, rev):
    out = [f"**{sc['scene']}** — `{sc['gltf']}`, {sc['res']}, {sc['spp']} spp, max depth {sc['max_depth']}, "
           f"rr depth {sc['rr_depth']}, {sc.get('triangles')} triangles, export `--spectra {sc['export_spectra']}` "
           f"({'comparable' if sc['comparable'] else 'not comparable'}); unweave {rev}", ""]
    for c in sc.get("changes", []):
        out.append(f"- bench change: {c}")
    if sc.get("changes"):
        out.append("")
    out.append("| threads | renderer | runs | median render s | min–max s | M paths/s | load + build s | peak RSS MB "
               "| CPU s per run |")
    out.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for th, d in sc["threads"].items():
        for name, s in d["renderers"].items():
            rss = f"{s['peak_rss_mb']:.0f}" if s.get("peak_rss_mb") else "–"
            cpu = f"{s['median_cpu_seconds']:.2f}" if "median_cpu_seconds" in s else "–"
            out.append(f"| {th} | {name} | {s['runs']} | {s['median_render_seconds']:.3f} | "
                       f"{s['min_render_seconds']:.3f}–{s['max_render_seconds']:.3f} | "
                       f"{s['paths_per_second'] / 1e6:.3f} | {s['load_build_seconds']:.2f} | {rss} | {cpu} |")
    loads = "; ".join(f"{th} threads: {d['load_average_start'][0]:.2f} → {d['load_average_end'][0]:.2f}"
                      for th, d in sc["threads"].items())
    out += ["", f"Load average (1 min) during the runs: {loads}.", ""]
    out.append("| ratio | value |")
    out.append("| --- | --- |")
    for k, v in ratios(sc).items():
        out.append(f"| {k} | {v:.2f} |")
    t = sc["threads"]
    if "1" in t and "2" in t and any("median_cpu_seconds" in s for s in t["2"]["renderers"].values()):
        # Throughput per CPU-second does not depend on how much of the machine other processes take;
        # its 2-thread/1-thread ratio is the parallel efficiency (1.0 = perfect), so 2 x efficiency is the
        # wall-clock scaling the renderer would show on 2 otherwise idle cores.
        out += ["", "| renderer | M paths per CPU-second, 2 threads | 1 thread | efficiency 2t/1t | "
                "cores used (CPU s / render s), 2 threads |", "| --- | --- | --- | --- | --- |"]
        for name, s2 in t["2"]["renderers"].items():
            s1 = t["1"]["renderers"].get(name)
            if not s1 or "median_cpu_seconds" not in s2:
                continue
            p2, p1 = sc["paths"] / s2["median_cpu_seconds"], sc["paths"] / s1["median_cpu_seconds"]
            # unweave's CPU seconds are its whole process: mark them where load + build is not negligible
            mark = " †" if name.startswith("unweave") and s2["load_build_seconds"] > 0.05 * s2["median_render_seconds"] else ""
            out.append(f"| {name}{mark} | {p2 / 1e6:.3f} | {p1 / 1e6:.3f} | {p2 / p1:.2f} | "
                       f"{s2['median_cpu_seconds'] / s2['median_render_seconds']:.2f} |")
        if any(n.startswith("unweave") for n in t["2"]["renderers"]) and \
                t["2"]["renderers"].get("unweave spectral", {}).get("load_build_seconds", 0) > \
                0.05 * t["2"]["renderers"].get("unweave spectral", {}).get("median_render_seconds", 1):
            out.append("")
            out.append("† CPU seconds of the whole `unweave render` process, which include glTF loading and the "
                       "BVH build: not a render-only figure.")
    return out


def quality_table(q):
    # recomputed as in bench.py (older JSON estimated it from a Sobol run, which converges faster)
    last = next(v for k, v in q["budgets"][-1]["renderers"].items() if k.startswith("mitsuba") and "(" not in k)
    q["reference_rmse_floor_estimate"] = last["mean_rmse_xyz"] * (last["spp"] / q["reference_spp"]) ** 0.5
    out = [f"Reference: {q['reference_spp']} spp in total "
           f"({', '.join(p['file'].split('/')[-1] + ' ' + str(p['spp']) + ' spp' for p in q['reference'])}), "
           f"mean Y {q['reference_mean_Y']:.5f} cd/m²; estimated RMSE contribution of the reference's own noise "
           f"{q['reference_rmse_floor_estimate']:.5f} cd/m². Load average {q['load_average_start'][0]:.2f} → "
           f"{q['load_average_end'][0]:.2f}.", "",
           "| budget s | renderer | spp | mean render s | mean RMSE XYZ (cd/m²) | RMSE at budget | RMSE Y |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for b in q["budgets"]:
        for name, v in b["renderers"].items():
            out.append(f"| {b['budget_seconds']:g} | {name} | {v['spp']} | {v['mean_seconds']:.2f} | "
                       f"{v['mean_rmse_xyz']:.5f} | {v['rmse_xyz_at_budget']:.5f} | {v['mean_rmse_Y']:.5f} |")
    out += ["", "| budget s | ratio | value |", "| --- | --- | --- |"]
    for b in q["budgets"]:
        for k, v in b.items():
            if k.startswith("rmse ratio"):
                out.append(f"| {b['budget_seconds']:g} | {k} | {v:.2f} |")
    return out


def main():
    for path in sys.argv[1:]:
        with open(path) as f:
            r = json.load(f)
        rev = (r.get("unweave_rev") or "?")[:7]
        simd = f" ({r['machine']['simd']})" if r["machine"].get("simd") else ""
        print(f"<!-- from {path}, {r['date']}, {r['machine']['cpu']}{simd}, {r['machine']['cores']} cores -->")
        for sc in r["scenes"]:
            print("\n".join(scene_tables(sc, rev)))
            print()
        if "quality" in r:
            print("\n".join(quality_table(r["quality"])))
            print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
