#!/usr/bin/env python3
"""Writes scenes/cornell-box-measured.gltf, the measured Cornell box of the Cornell University Program of
Computer Graphics ("Cornell Box Data", graphics.cornell.edu/online/box/data.html), from the transcription in
../shared/data/cornell_box/, with its spectra in scenes/spectra/cornell-box-*.csv. Standard library only.

  geometry   every quad of the data page (floor, ceiling, back, left and right walls, the light, the
             short and tall blocks of five quads each), millimetres -> metres. The light lies in the
             ceiling's plane on the page; here it is 0.1 mm below it, facing down (one-sided), so that the
             two do not occupy the same plane. Wall quads face into the box, block quads out of their
             block.
  materials  Lambertian ("model": "lambertian") with the page's measured reflectances (400-700 nm every
             4 nm): white (floor, ceiling, back wall, both blocks), red (left wall), green (right wall).
             baseColorFactor is the RGB fallback for viewers without UNWEAVE_spectral: the reflectance's
             linear sRGB under D65 (CIE 1931 2 deg).
  light      the page's emission spectrum (400: 0, 500: 8, 600: 15.6, 700: 18.4, no units stated) taken
             as spectral radiance in W sr^-1 m^-2 nm^-1. Its luminance, 683 lm/W x integral of ybar x L over
             360-830 nm at 1 nm (linear interpolation, end values held: unweave's convention for tabulated
             curves), is written as emissiveStrength x the Rec.709 luminance of emissiveFactor.
  camera     at (278, 273, -800) mm looking along +z, 35 mm focal length on a 25 x 25 mm film:
             yfov = 2 atan(12.5 / 35) = 39.31 deg, square.

Usage: python3 tools/make_measured_cornell_box.py [DATA_DIR] [OUT_DIR]
       (defaults ../shared/data/cornell_box and scenes)
"""
import base64
import csv
import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = ("Cornell University Program of Computer Graphics, 'Cornell Box Data' "
          "(graphics.cornell.edu/online/box/data.html), as transcribed in ../shared/data/cornell_box/")
LIGHT_DROP_M = 1e-4


def read_table(path):
    """Rows of a CSV with a header, '#' comment lines skipped: (header, [[float, ...], ...])."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#")) if r]
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def interp(xs, ys, x):
    """Linear interpolation, end values held."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = next(k for k in range(1, len(xs)) if xs[k] >= x)
    f = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] + f * (ys[i] - ys[i - 1])


def xyz_of(wl, values, weight=None, cmfs=None):
    """XYZ = sum over 360-830 nm at 1 nm of cmf x value (x weight)."""
    x = y = z = 0.0
    for lam, (xb, yb, zb) in cmfs.items():
        v = interp(wl, values, lam) * (weight(lam) if weight else 1.0)
        x, y, z = x + xb * v, y + yb * v, z + zb * v
    return x, y, z


# IEC 61966-2-1 XYZ (D65, Y = 1) -> linear sRGB.
XYZ_TO_SRGB = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]]


def to_srgb(xyz):
    return [sum(m * c for m, c in zip(row, xyz)) for row in XYZ_TO_SRGB]


def rec709_luminance(rgb):
    """Y of linear Rec.709 RGB: the Y row of the RGB -> XYZ matrix derived from the BT.709 primaries
    and D65 (what unweave multiplies emissiveFactor x emissiveStrength by)."""
    return 0.212639 * rgb[0] + 0.715169 * rgb[1] + 0.072192 * rgb[2]


def sub(a, b):
    return [p - q for p, q in zip(a, b)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(p * q for p, q in zip(a, b))


def normalised(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def mean(points):
    return [sum(p[i] for p in points) / len(points) for i in range(3)]


def write_spectrum(path, header_lines, name, wl, values):
    with open(path, "w") as f:
        for line in header_lines:
            f.write(f"# {line}\n")
        f.write(f"wavelength_nm,{name}\n")
        for lam, v in zip(wl, values):
            f.write(f"{lam:g},{v:g}\n")


def main():
    data_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "shared", "data", "cornell_box")
    out_dir = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "..", "scenes")
    shared = os.path.join(data_dir, "..")
    with open(os.path.join(data_dir, "cornell_box_data.json")) as f:
        data = json.load(f)
    _, cmf_rows = read_table(os.path.join(shared, "cmfs", "cie1931_2deg_xyz.csv"))
    cmfs = {int(r[0]): r[1:4] for r in cmf_rows if 360 <= r[0] <= 830 and float(r[0]).is_integer()}
    _, d65_rows = read_table(os.path.join(shared, "illuminants", "cie_d65.csv"))
    d65_wl, d65 = [r[0] for r in d65_rows], [r[1] for r in d65_rows]
    d65_y = xyz_of(d65_wl, d65, cmfs=cmfs)[1]

    # -- spectra --
    header, rows = read_table(os.path.join(data_dir, "cornell_box_reflectance.csv"))
    wl = [r[0] for r in rows]
    reflectances = {name: [r[i] for r in rows] for i, name in enumerate(header) if i > 0}
    _, light_rows = read_table(os.path.join(data_dir, "cornell_box_light_emission.csv"))
    light_wl, light = [r[0] for r in light_rows], [r[1] for r in light_rows]
    spectra_dir = os.path.join(out_dir, "spectra")
    os.makedirs(spectra_dir, exist_ok=True)
    for name, values in reflectances.items():
        write_spectrum(os.path.join(spectra_dir, f"cornell-box-{name}.csv"),
                       [f"Measured Cornell box, {name} reflectance factor (0-1), 400-700 nm every 4 nm.",
                        f"Source: {SOURCE}. Written by tools/make_measured_cornell_box.py."],
                       "reflectance", wl, values)
    write_spectrum(os.path.join(spectra_dir, "cornell-box-light.csv"),
                   ["Measured Cornell box, light emission spectrum; the page states no units: taken here as",
                    "spectral radiance in W sr^-1 m^-2 nm^-1 (scenes/cornell-box-measured.gltf scales it by its luminance).",
                    f"Source: {SOURCE}. Written by tools/make_measured_cornell_box.py."],
                   "emission", light_wl, light)

    # -- materials --
    def fallback_rgb(values):
        xyz = xyz_of(wl, values, weight=lambda lam: interp(d65_wl, d65, lam), cmfs=cmfs)
        return [min(1.0, max(0.0, c / d65_y)) for c in to_srgb(xyz)]

    materials, index = [], {}
    for name, values in reflectances.items():
        index[name] = len(materials)
        materials.append({
            "name": name,
            "pbrMetallicRoughness": {"baseColorFactor": [round(c, 6) for c in fallback_rgb(values)] + [1.0],
                                     "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"UNWEAVE_spectral": {"model": "lambertian",
                                                "reflectance": f"spectra/cornell-box-{name}.csv"}}})
    luminance_cd_m2 = 683.0 * xyz_of(light_wl, light, cmfs=cmfs)[1]
    light_rgb = to_srgb(xyz_of(light_wl, light, cmfs=cmfs))
    peak = max(light_rgb)
    emissive_factor = [max(0.0, c / peak) for c in light_rgb]
    strength = luminance_cd_m2 / rec709_luminance(emissive_factor)
    index["emitter"] = len(materials)
    materials.append({
        "name": "light",
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0,
                                 "roughnessFactor": 1.0},
        "emissiveFactor": emissive_factor,
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": strength},
                       "UNWEAVE_spectral": {"model": "lambertian", "emission": "spectra/cornell-box-light.csv"}}})

    # -- geometry (metres) --
    mm = 1e-3
    walls = ["floor", "ceiling", "back_wall", "left_wall", "right_wall"]
    all_points = [p for q in data["quads"].values() for face in (q if isinstance(q[0][0], list) else [q])
                  for p in face]
    box_centre = mean(all_points)
    buffer, views, accessors, meshes, nodes = bytearray(), [], [], [], []

    def accessor(values, comps, ctype, target, minmax=False):
        while len(buffer) % 4:
            buffer.append(0)
        fmt = "<" + ("f" if ctype == 5126 else "I") * (len(values) * comps)
        flat = [x for v in values for x in v] if comps > 1 else list(values)
        views.append({"buffer": 0, "byteOffset": len(buffer), "byteLength": struct.calcsize(fmt), "target": target})
        buffer.extend(struct.pack(fmt, *flat))
        acc = {"bufferView": len(views) - 1, "componentType": ctype, "count": len(values),
               "type": {1: "SCALAR", 2: "VEC2", 3: "VEC3"}[comps]}
        if minmax:
            acc["min"] = [min(v[i] for v in values) for i in range(comps)]
            acc["max"] = [max(v[i] for v in values) for i in range(comps)]
        accessors.append(acc)
        return len(accessors) - 1

    def add_mesh(name, quads, material, outward_from=None, facing=None):
        positions, normals, indices = [], [], []
        for quad in quads:
            q = [[c * mm for c in p] for p in quad]
            n = normalised(cross(sub(q[1], q[0]), sub(q[2], q[0])))
            centre = mean(q)
            if facing is not None:
                want = facing
            elif outward_from is not None:
                want = sub(centre, [c * mm for c in outward_from])
            else:
                want = sub([c * mm for c in box_centre], centre)
            if dot(n, want) < 0:
                q, n = q[::-1], [-c for c in n]
            base = len(positions)
            positions += q
            normals += [n] * 4
            indices += [base, base + 1, base + 2, base, base + 2, base + 3]
        meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": accessor(positions, 3, 5126, 34962, minmax=True),
                           "NORMAL": accessor(normals, 3, 5126, 34962)},
            "indices": accessor(indices, 1, 5125, 34963), "material": material}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})

    for name in walls:
        add_mesh(name, [data["quads"][name]], index[data["materials"][name]])
    for name in ["short_block", "tall_block"]:
        faces = data["quads"][name]
        add_mesh(name, faces, index[data["materials"][name]], outward_from=mean([p for f in faces for p in f]))
    light_quad = [[p[0], p[1] - LIGHT_DROP_M / mm, p[2]] for p in data["quads"]["light"]]
    add_mesh("light", [light_quad], index["emitter"], facing=[0.0, -1.0, 0.0])

    cam = data["camera"]
    assert cam["direction"] == [0, 0, 1] and cam["up"] == [0, 1, 0], "the camera looks along +z, y up"
    yfov = 2.0 * math.atan(0.5 * cam["film_width_height_m"][1] / cam["focal_length_m"])
    aspect = cam["film_width_height_m"][0] / cam["film_width_height_m"][1]
    # glTF cameras look along their local -Z: half a turn about +Y looks along +z.
    nodes.append({"name": "camera", "camera": 0, "translation": [c * mm for c in cam["position"]],
                  "rotation": [0.0, 1.0, 0.0, 0.0]})
    doc = {
        "asset": {"version": "2.0", "generator": "unweave tools/make_measured_cornell_box.py (do not edit)",
                  "copyright": "geometry, reflectances and emission: " + SOURCE},
        "extensionsUsed": ["UNWEAVE_spectral", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "cameras": [{"type": "perspective", "name": "camera",
                     "perspective": {"yfov": yfov, "aspectRatio": aspect, "znear": 0.01, "zfar": 100.0}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(buffer),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buffer)).decode()}],
    }
    path = os.path.join(out_dir, "cornell-box-measured.gltf")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"{path}: light luminance {luminance_cd_m2:.1f} cd/m2 (emissiveFactor {emissive_factor}, "
          f"strength {strength:.3f}), yfov {math.degrees(yfov):.4f} deg")


if __name__ == "__main__":
    main()
