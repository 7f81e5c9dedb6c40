#!/usr/bin/env python3
"""Writes scenes/cornell-box.gltf: Mitsuba 3's built-in `mitsuba.cornell_box()` scene as glTF 2.0.

The transforms, reflectances, light and camera below were printed from Mitsuba 3.9.1
(`mi.set_variant('scalar_spectral'); print(mi.cornell_box())`); `--check` re-reads them from
Mitsuba and fails if anything differs. Mitsuba's `rectangle` is [-1, 1]^2 in the local xy plane
with normal +z; its `cube` is [-1, 1]^3 with outward faces.

Units: Mitsuba's light has RGB radiance (18.387, 13.9873, 6.75357), whose Rec.709 luminance is
14.40. unweave reads glTF emission as emissiveFactor x emissiveStrength in cd/m^2, so the light
is emissiveFactor = rgb / max(rgb), emissiveStrength = max(rgb) = 18.387: a luminance of
14.40 cd/m^2, which is exactly the Y that Mitsuba's spectral film reports for the light seen
directly (Mitsuba normalises its XYZ by the integral of y-bar, so its Y of an RGB emitter is the
RGB's luminance). One Mitsuba film unit is therefore 1 cd/m^2 in unweave.

Usage: python3 tools/make_cornell_box.py [--check] > scenes/cornell-box.gltf
"""
import base64
import json
import math
import struct
import sys

# Row-major 3x4 of each object's to_world, as printed by Mitsuba 3.9.1.
OBJECTS = {
    "floor": ("rectangle", "white", [[1, 0, 0, 0], [0, -4.37114e-08, 1, -1], [0, -1, -4.37114e-08, 0]]),
    "ceiling": ("rectangle", "white", [[1, 0, 0, 0], [0, -4.37114e-08, -1, 1], [0, 1, -4.37114e-08, 0]]),
    "back": ("rectangle", "white", [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -1]]),
    "green-wall": ("rectangle", "green", [[-4.37114e-08, 0, -1, 1], [0, 1, 0, 0], [1, 0, -4.37114e-08, 0]]),
    "red-wall": ("rectangle", "red", [[-4.37114e-08, 0, 1, -1], [0, 1, 0, 0], [-1, 0, -4.37114e-08, 0]]),
    "small-box": ("cube", "white", [[0.286891, 0, -0.0877115, 0.335], [0, 0.3, 0, -0.7], [0.0877115, 0, 0.286891, 0.38]]),
    "large-box": ("cube", "white", [[0.28491, 0, 0.0939491, -0.33], [0, 0.61, 0, -0.4], [-0.0939491, 0, 0.28491, -0.28]]),
    "light": ("rectangle", "light", [[0.23, 0, 0, 0], [0, -8.30516e-09, -0.19, 0.99], [0, 0.19, -8.30516e-09, 0.01]]),
}
REFLECTANCE = {
    "white": [0.885809, 0.698859, 0.666422],
    "green": [0.105421, 0.37798, 0.076425],
    "red": [0.570068, 0.0430135, 0.0443706],
}
LIGHT_RADIANCE = [18.387, 13.9873, 6.75357]
CAMERA_FOV_DEG = 39.3077  # fov_axis 'smaller'; the film is square (256 x 256)
CAMERA_POSITION = [0.0, 0.0, 3.9]  # looking toward -z, +y up


def rectangle():
    p = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    return p, [(0, 1, 2), (0, 2, 3)]


def cube():
    pos, tris = [], []
    for axis in range(3):
        for sign in (-1, 1):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                q = [0, 0, 0]
                q[axis], q[u], q[v] = sign, a, b
                pos.append(tuple(q))
            # Counter-clockwise seen from outside (normal = sign * axis).
            tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)] if sign > 0 else [(base, base + 2, base + 1), (base, base + 3, base + 2)]
    return pos, tris


def transform(m, p):
    return [sum(m[r][c] * p[c] for c in range(3)) + m[r][3] for r in range(3)]


def check_against_mitsuba():
    import mitsuba as mi
    mi.set_variant("scalar_spectral")
    d = mi.cornell_box()
    for name, (_, bsdf, m) in OBJECTS.items():
        mm = d[name]["to_world"].matrix
        for r in range(3):
            for c in range(4):
                assert abs(mm[r][c] - m[r][c]) < 1e-6, (name, r, c)
    for k, v in REFLECTANCE.items():
        assert list(d[k]["reflectance"]["value"]) == v, k
    assert list(d["light"]["emitter"]["radiance"]["value"]) == LIGHT_RADIANCE
    assert abs(d["sensor"]["fov"] - CAMERA_FOV_DEG) < 1e-4
    print("scene data match mitsuba.cornell_box()", file=sys.stderr)


def main():
    if "--check" in sys.argv:
        check_against_mitsuba()
    blob = bytearray()
    views, accessors, meshes, nodes = [], [], [], []
    mats = {"white": 0, "green": 1, "red": 2, "light": 3}
    for name, (shape, mat, m) in OBJECTS.items():
        pos, tris = rectangle() if shape == "rectangle" else cube()
        world = [transform(m, p) for p in pos]
        # Flat shading: no NORMAL attribute (glTF: flat normals). Positions baked to world space.
        off = len(blob)
        for p in world:
            blob += struct.pack("<3f", *p)
        lo = [min(p[i] for p in world) for i in range(3)]
        hi = [max(p[i] for p in world) for i in range(3)]
        views.append({"buffer": 0, "byteOffset": off, "byteLength": 12 * len(world), "target": 34962})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5126, "count": len(world), "type": "VEC3", "min": lo, "max": hi})
        pa = len(accessors) - 1
        off = len(blob)
        for t in tris:
            blob += struct.pack("<3H", *t)
        while len(blob) % 4:
            blob += b"\0"
        views.append({"buffer": 0, "byteOffset": off, "byteLength": 6 * len(tris), "target": 34963})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": 3 * len(tris), "type": "SCALAR"})
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": pa}, "indices": len(accessors) - 1, "material": mats[mat]}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    nodes.append({"name": "camera", "camera": 0, "translation": CAMERA_POSITION})
    peak = max(LIGHT_RADIANCE)

    def lambertian(name, rgb):
        return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": rgb + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
                "extensions": {"UNWEAVE_spectral": {"model": "lambertian"}}}

    materials = [lambertian(k, REFLECTANCE[k]) for k in ("white", "green", "red")]
    light = lambertian("light", REFLECTANCE["white"])
    light["emissiveFactor"] = [c / peak for c in LIGHT_RADIANCE]
    light["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": peak}
    materials.append(light)
    gltf = {
        "asset": {"version": "2.0", "generator": "unweave tools/make_cornell_box.py (from mitsuba.cornell_box(), Mitsuba 3.9.1)"},
        "extensionsUsed": ["KHR_materials_emissive_strength", "UNWEAVE_spectral"],
        "scene": 0,
        "scenes": [{"name": "cornell-box", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"name": "mitsuba-sensor", "type": "perspective", "perspective": {"yfov": math.radians(CAMERA_FOV_DEG), "aspectRatio": 1.0, "znear": 0.001, "zfar": 100.0}}],
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }
    json.dump(gltf, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
