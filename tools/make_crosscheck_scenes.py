#!/usr/bin/env python3
"""Writes the small analytic scenes of the Mitsuba cross-check into tests/scenes/ (glTF 2.0, embedded
buffers, standard library only). Generated files: do not edit, re-run this script.

  conductor.gltf   rough GGX gold sphere (eta/k inline spectra) on a grey Lambertian floor, under a
                   rectangular area light with the built-in D65 SPD (measured emission spectrum).
  dielectric.gltf  rough (roughness 0.3) and smooth constant-IOR 1.5 glass spheres in front of a
                   red/green Lambertian backdrop, under an area light with RGB emission.
  volume.gltf      the dielectric scene with KHR_materials_volume absorption in both spheres (blue-green
                   in the rough one, amber in the smooth one; Mitsuba `homogeneous` interior media).
  punctual.gltf    point light with illuminant A's SPD and a directional light (RGB) over a floor
                   of ColorChecker patches (built-in measured reflectances), in a white box.
  orthographic.gltf  the punctual scene seen by an orthographic camera (glTF 2.0 3.10.3) tilted
                   30 deg down, xmag 1.8, ymag 1.2 (Mitsuba `orthographic` sensor).
  textured.gltf    Lambertian surfaces with sRGB PNG base-colour textures (glTF 2.0 3.8.4), one per
                   sampler kind: bilinear REPEAT with a KHR_texture_transform scale (floor checker),
                   NEAREST CLAMP_TO_EDGE with an offset and scale (back wall), bilinear
                   MIRRORED_REPEAT (a box), under an RGB area light, and a panel before the back wall
                   with an emissiveTexture (Mitsuba `bitmap` textures; the emissive one inside `d65`).
  colorchecker-area.gltf  the 24 ColorChecker patches (built-in measured reflectances) on a wall above a
                   grey floor, lit by two one-sided area lights, D65 from the left and F11 (spiky
                   fluorescent) from the right: measured emission spectra from area lights.
  many-lights.gltf  an open-topped Lambertian room (4 x 4 m floor, 2 m walls, measured ColorChecker
                   reflectances) with boxes and a shelf, lit by 19 one-sided emissive squares of
                   different sizes, luminances and spectra (two of them back to back, two facing
                   away from the camera), 10 point lights, 6 spot lights above the room and a
                   directional light through the open top: the light hierarchy's case.

Usage: python3 tools/make_crosscheck_scenes.py [OUTDIR]   (default tests/scenes)
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

# Gold optical constants, rounded from Johnson & Christy (1972), Phys. Rev. B 6, 4370, Table 1 (the test
# compares unweave with Mitsuba on the same numbers, so only their shape matters here).
GOLD_NM = [360, 400, 450, 500, 550, 600, 650, 700, 750, 830]
GOLD_ETA = [1.70, 1.66, 1.50, 0.97, 0.35, 0.22, 0.17, 0.16, 0.16, 0.18]
GOLD_K = [1.90, 1.96, 1.88, 1.87, 2.50, 3.00, 3.50, 3.95, 4.40, 5.10]


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors, self.meshes, self.nodes = [], [], [], []
        self.materials = []
        self._positions = []
        self.images, self.textures, self.samplers = [], [], []

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        off = len(self.bin)
        self.bin += data
        self.views.append({"buffer": 0, "byteOffset": off, "byteLength": len(data), "target": target})
        return len(self.views) - 1

    def _accessor(self, values, comps, ctype, target, minmax=False):
        fmt = "<" + ("f" if ctype == 5126 else "I") * (len(values) * comps)
        flat = [x for v in values for x in v] if comps > 1 else list(values)
        view = self._view(struct.pack(fmt, *flat), target)
        acc = {"bufferView": view, "componentType": ctype, "count": len(values),
               "type": {1: "SCALAR", 3: "VEC3", 2: "VEC2"}[comps]}
        if minmax:
            acc["min"] = [min(v[i] for v in values) for i in range(comps)]
            acc["max"] = [max(v[i] for v in values) for i in range(comps)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def material(self, m):
        self.materials.append(m)
        return len(self.materials) - 1

    def texture(self, rgb8_rows, sampler):
        """A texture of the sRGB-encoded 8-bit rows [[(r, g, b), ...], ...] (top row first), as an
        embedded PNG, with the glTF sampler dict `sampler`."""
        self.samplers.append(sampler)
        self.images.append({"mimeType": "image/png", "uri": "data:image/png;base64,"
                            + base64.b64encode(png_rgb8(rgb8_rows)).decode()})
        self.textures.append({"sampler": len(self.samplers) - 1, "source": len(self.images) - 1})
        return len(self.textures) - 1

    def mesh(self, name, positions, normals, indices, material, uvs=None):
        self._positions.append(positions)
        pa = self._accessor(positions, 3, 5126, 34962, minmax=True)
        na = self._accessor(normals, 3, 5126, 34962)
        ia = self._accessor(indices, 1, 5125, 34963)
        attributes = {"POSITION": pa, "NORMAL": na}
        if uvs is not None:
            attributes["TEXCOORD_0"] = self._accessor(uvs, 2, 5126, 34962)
        self.meshes.append({"name": name, "primitives": [
            {"attributes": attributes, "indices": ia, "material": material}]})
        self.nodes.append({"name": name, "mesh": len(self.meshes) - 1})

    def quad(self, name, corner, edge_u, edge_v, material, uvs=False):
        """Parallelogram corner + s*edge_u + t*edge_v, front face along edge_u x edge_v; with `uvs`,
        TEXCOORD_0 (s, t)."""
        n = norm(cross(edge_u, edge_v))
        p = [corner, add(corner, edge_u), add(add(corner, edge_u), edge_v), add(corner, edge_v)]
        self.mesh(name, p, [n] * 4, [0, 1, 2, 0, 2, 3], material,
                  uvs=[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] if uvs else None)

    def sphere(self, name, center, radius, material, nu=48, nv=24):
        pos, nrm, idx = [], [], []
        for j in range(nv + 1):
            th = math.pi * j / nv
            for i in range(nu + 1):
                ph = 2 * math.pi * i / nu
                d = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
                pos.append(add(center, scale(d, radius)))
                nrm.append(d)
        for j in range(nv):
            for i in range(nu):
                a, b = j * (nu + 1) + i, (j + 1) * (nu + 1) + i
                if j != 0:
                    idx += [a, b, a + 1]
                if j != nv - 1:
                    idx += [a + 1, b, b + 1]
        self.mesh(name, pos, nrm, idx, material)

    def camera(self, eye, yfov_deg, aspect, tilt_down_deg=0.0):
        # Looking down -Z, optionally tilted down about +X (the camera's -Z turns toward -Y).
        self.cameras = [{"type": "perspective", "name": "camera",
                         "perspective": {"yfov": math.radians(yfov_deg), "aspectRatio": aspect,
                                         "znear": 0.01, "zfar": 100.0}}]
        node = {"name": "camera", "camera": 0, "translation": list(eye)}
        if tilt_down_deg:
            h = -math.radians(tilt_down_deg) / 2
            node["rotation"] = [math.sin(h), 0.0, 0.0, math.cos(h)]
        self.nodes.append(node)

    def cuboid(self, name, lo, hi, material, uvs=False):
        """The five outward faces of an axis-aligned box standing on y = lo[1] (no bottom)."""
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
        self.quad(name + "-top", (x0, y1, z1), (dx, 0, 0), (0, 0, -dz), material, uvs)
        self.quad(name + "-front", (x0, y0, z1), (dx, 0, 0), (0, dy, 0), material, uvs)
        self.quad(name + "-back", (x1, y0, z0), (-dx, 0, 0), (0, dy, 0), material, uvs)
        self.quad(name + "-left", (x0, y0, z0), (0, 0, dz), (0, dy, 0), material, uvs)
        self.quad(name + "-right", (x1, y0, z1), (0, 0, -dz), (0, dy, 0), material, uvs)

    def orthographic_camera(self, eye, tilt_down_deg, xmag, ymag):
        # Rotation about +X by -tilt: the camera's -Z turns toward -Y.
        h = -math.radians(tilt_down_deg) / 2
        self.cameras = [{"type": "orthographic", "name": "camera",
                         "orthographic": {"xmag": xmag, "ymag": ymag, "znear": 0.0, "zfar": 100.0}}]
        self.nodes.append({"name": "camera", "camera": 0, "translation": list(eye),
                           "rotation": [math.sin(h), 0.0, 0.0, math.cos(h)]})

    def write(self, path, lights=None, extra_nodes=()):
        nodes = self.nodes + list(extra_nodes)
        used = lambda ext: any(ext in json.dumps(m) for m in self.materials)
        transformed = used("KHR_texture_transform")
        volumes = ["KHR_materials_transmission", "KHR_materials_volume"] if used("KHR_materials_volume") else []
        doc = {
            "asset": {"version": "2.0", "generator": "unweave tools/make_crosscheck_scenes.py (do not edit)"},
            "extensionsUsed": ["UNWEAVE_spectral", "KHR_materials_emissive_strength"]
            + (["KHR_lights_punctual"] if lights else []) + (["KHR_texture_transform"] if transformed else [])
            + volumes,
            "scene": 0,
            "scenes": [{"nodes": list(range(len(nodes)))}],
            "nodes": nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "cameras": self.cameras,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{"byteLength": len(self.bin),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()}],
        }
        if lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
        if self.textures:
            doc.update(images=self.images, samplers=self.samplers, textures=self.textures)
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")


def png_rgb8(rows):
    """PNG (ISO/IEC 15948) bytes of 8-bit RGB rows, top row first; no colour chunks, so a glTF
    reader takes the values as sRGB-encoded (glTF 2.0 3.8.4)."""
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
    height, width = len(rows), len(rows[0])
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(a, s):
    return tuple(x * s for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def lambertian(name, rgb, reflectance=None):
    ext = {"model": "lambertian"}
    if reflectance is not None:
        ext["reflectance"] = reflectance
    return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": list(rgb) + [1.0], "metallicFactor": 0.0,
                                                   "roughnessFactor": 1.0},
            "extensions": {"UNWEAVE_spectral": ext}}


def emitter(name, rgb, strength, spd=None):
    m = lambertian(name, (0.0, 0.0, 0.0))
    peak = max(rgb)
    m["emissiveFactor"] = [c / peak for c in rgb]
    m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": strength * peak}
    if spd is not None:
        m["extensions"]["UNWEAVE_spectral"]["emission"] = spd
    return m


def rotation_to(d):
    """Unit quaternion (x, y, z, w) turning a node's -Z (a light's direction) to the unit vector d."""
    axis = cross((0, 0, -1), d)
    if math.sqrt(sum(x * x for x in axis)) < 1e-9:
        return [1.0, 0.0, 0.0, 0.0] if d[2] > 0 else [0.0, 0.0, 0.0, 1.0]
    axis = norm(axis)
    ang = math.acos(max(-1.0, min(1.0, -d[2])))
    return [axis[0] * math.sin(ang / 2), axis[1] * math.sin(ang / 2), axis[2] * math.sin(ang / 2), math.cos(ang / 2)]


def box(b, white, size=1.0):
    """Floor, ceiling and back wall of a box [-size, size]^3 (sides open), faces pointing inward."""
    s = size
    b.quad("floor", (-s, -s, s), (2 * s, 0, 0), (0, 0, -2 * s), white)
    b.quad("ceiling", (-s, s, -s), (2 * s, 0, 0), (0, 0, 2 * s), white)
    b.quad("back", (-s, -s, -s), (2 * s, 0, 0), (0, 2 * s, 0), white)


def conductor_scene(out):
    b = Builder()
    grey = b.material(lambertian("grey", (0.5, 0.5, 0.5)))
    gold = b.material({"name": "gold", "pbrMetallicRoughness": {"metallicFactor": 1.0, "roughnessFactor": 0.4},
                       "extensions": {"UNWEAVE_spectral": {"model": "conductor", "conductor": {
                           "eta": {"wavelengths": GOLD_NM, "values": GOLD_ETA},
                           "k": {"wavelengths": GOLD_NM, "values": GOLD_K}}}}})
    light = b.material(emitter("d65-light", (1.0, 1.0, 1.0), 20.0, spd="D65"))
    box(b, grey)
    b.sphere("gold-sphere", (0.0, -0.55, 0.0), 0.45, gold)
    b.quad("light", (-0.4, 0.99, -0.4), (0.8, 0, 0), (0, 0, 0.8), light)  # faces down
    b.camera((0.0, 0.0, 3.4), 40.0, 1.0)
    b.write(os.path.join(out, "conductor.gltf"))


def dielectric_scene(out, absorbing=False):
    b = Builder()
    white = b.material(lambertian("white", (0.8, 0.8, 0.8)))
    red = b.material(lambertian("red", (0.7, 0.1, 0.08)))
    green = b.material(lambertian("green", (0.1, 0.6, 0.15)))
    rough = b.material({"name": "rough-glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                        "roughnessFactor": 0.3},
                        "extensions": {"UNWEAVE_spectral": {"model": "dielectric"}}})
    smooth = b.material({"name": "smooth-glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                          "roughnessFactor": 0.0},
                         "extensions": {"UNWEAVE_spectral": {"model": "dielectric"}}})
    light = b.material(emitter("light", (1.0, 0.85, 0.6), 15.0))
    box(b, white)
    b.quad("red-back-left", (-1, -1, -0.999), (1, 0, 0), (0, 2, 0), red)
    b.quad("green-back-right", (0, -1, -0.999), (1, 0, 0), (0, 2, 0), green)
    if absorbing:
        # KHR_materials_volume: white light keeps attenuationColor after attenuationDistance inside.
        for m, color, distance in ((rough, [0.35, 0.65, 0.9], 0.5), (smooth, [0.9, 0.55, 0.25], 0.4)):
            b.materials[m]["extensions"]["KHR_materials_volume"] = {
                "thicknessFactor": 0.76, "attenuationColor": color, "attenuationDistance": distance}
            b.materials[m]["extensions"]["KHR_materials_transmission"] = {"transmissionFactor": 1.0}
    b.sphere("rough-sphere", (-0.45, -0.6, 0.1), 0.38, rough)
    b.sphere("smooth-sphere", (0.45, -0.6, 0.1), 0.38, smooth)
    b.quad("light", (-0.35, 0.99, -0.35), (0.7, 0, 0), (0, 0, 0.7), light)  # faces down
    b.camera((0.0, 0.0, 3.4), 40.0, 1.0)
    b.write(os.path.join(out, "volume.gltf" if absorbing else "dielectric.gltf"))


def punctual_scene(out, orthographic=False):
    b = Builder()
    white = b.material(lambertian("white", (0.8, 0.8, 0.8)))
    patches = ["dark_skin", "light_skin", "blue_sky", "foliage", "orange", "purplish_blue",
               "moderate_red", "yellow_green", "cyan"]
    for k, name in enumerate(patches):
        m = b.material(lambertian(name, (0.5, 0.5, 0.5), reflectance="colorchecker:" + name))
        i, j = k % 3, k // 3
        x0, z0 = -0.9 + 0.6 * i, 0.9 - 0.6 * j
        b.quad("patch-" + name, (x0, -0.999, z0), (0.58, 0, 0), (0, 0, -0.58), m)
    box(b, white)
    if orthographic:
        # 3.4 units back along the view from (0.1, -0.35, 0); the box's open sides show at the edges.
        t = math.radians(30.0)
        b.orthographic_camera((0.1, -0.35 + 3.4 * math.sin(t), 3.4 * math.cos(t)), 30.0, 1.8, 1.2)
    else:
        b.camera((0.0, 0.0, 3.4), 40.0, 1.0)
    lights = [
        {"name": "point-A", "type": "point", "color": [1.0, 1.0, 1.0], "intensity": 2.0,
         "extensions": {"UNWEAVE_spectral": {"spd": "A"}}},
        {"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.9], "intensity": 1.5},
    ]
    # The directional light points along its node's -Z: rotate -Z toward (0.3, -1, -0.4).
    d = norm((0.3, -1.0, -0.4))
    axis = norm(cross((0, 0, -1), d))
    ang = math.acos(-d[2])
    q = [axis[0] * math.sin(ang / 2), axis[1] * math.sin(ang / 2), axis[2] * math.sin(ang / 2), math.cos(ang / 2)]
    extra = [
        {"name": "point-A", "translation": [0.2, 0.6, 0.3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "sun", "rotation": q, "extensions": {"KHR_lights_punctual": {"light": 1}}},
    ]
    name = "orthographic.gltf" if orthographic else "punctual.gltf"
    b.write(os.path.join(out, name), lights=lights, extra_nodes=extra)


COLORCHECKER = ["dark_skin", "light_skin", "blue_sky", "foliage", "blue_flower", "bluish_green",
                "orange", "purplish_blue", "moderate_red", "purple", "yellow_green", "orange_yellow",
                "blue", "green", "red", "yellow", "magenta", "cyan",
                "white_9_5", "neutral_8", "neutral_6_5", "neutral_5", "neutral_3_5", "black_2"]


def colorchecker_area_scene(out):
    b = Builder()
    grey = b.material(lambertian("grey", (0.4, 0.4, 0.4)))
    # The chart: 6 x 4 patches of 0.28 m with 0.04 m gaps on a dark board, in the plane z = -1.
    board = b.material(lambertian("board", (0.05, 0.05, 0.05)))
    b.quad("board", (-1.12, -0.4, -1.001), (2.24, 0, 0), (0, 1.52, 0), board)
    for k, name in enumerate(COLORCHECKER):
        i, j = k % 6, k // 6
        m = b.material(lambertian(name, (0.5, 0.5, 0.5), reflectance="colorchecker:" + name))
        b.quad("patch-" + name, (-1.08 + 0.36 * i, 0.76 - 0.36 * j, -1.0), (0.32, 0, 0), (0, 0.32, 0), m)
    b.quad("floor", (-2.0, -0.4, 1.0), (4.0, 0, 0), (0, 0, -2.0), grey)
    # Two 0.5 m square lights 1.2 m in front of the chart, turned 40 deg toward it from either side.
    d65 = b.material(emitter("d65-light", (1.0, 1.0, 1.0), 30.0, spd="D65"))
    f11 = b.material(emitter("f11-light", (1.0, 1.0, 1.0), 30.0, spd="F11"))
    for name, m, side in (("light-left", d65, -1.0), ("light-right", f11, 1.0)):
        c, s = math.cos(math.radians(40.0)), math.sin(math.radians(40.0))
        # Facing the chart (-z) and inward: normal (-side sin 40, 0, -cos 40).
        edge_u = (0.5 * c * side, 0.0, -0.5 * s)
        edge_v = (0.0, 0.5, 0.0)
        corner = (side * 1.1 - 0.5 * edge_u[0], 0.15, 0.2 - 0.5 * edge_u[2])
        # quad() faces along edge_u x edge_v; choose the order that faces the chart.
        n = cross(edge_u, edge_v)
        if n[2] > 0:
            edge_u, edge_v = edge_v, edge_u
        b.quad(name, corner, edge_u, edge_v, m)
    b.camera((0.0, 0.35, 2.6), 40.0, 1.0)
    b.write(os.path.join(out, "colorchecker-area.gltf"))


def textured(name, texture, factor=(1.0, 1.0, 1.0), transform=None):
    """A Lambertian whose base colour is `factor` x the texture (TEXCOORD_0)."""
    m = lambertian(name, factor)
    ref = {"index": texture}
    if transform is not None:
        ref["extensions"] = {"KHR_texture_transform": transform}
    m["pbrMetallicRoughness"]["baseColorTexture"] = ref
    return m


def textured_scene(out):
    b = Builder()
    linear, nearest = 9729, 9728
    repeat, clamp, mirror = 10497, 33071, 33648
    # Moderate colours (sRGB code values): the two renderers uplift them almost linearly, so
    # Mitsuba's interpolation of spectra and unweave's of RGB (docs/crosscheck.md) agree.
    warm, cool = (200, 150, 100), (90, 130, 170)
    checker = [[warm if (i + j) % 2 == 0 else cool for i in range(8)] for j in range(8)]
    palette = [(190, 90, 80), (200, 170, 90), (120, 170, 100), (90, 150, 180)]
    tiles = [[tuple(min(255, c + 12 * i) for c in palette[(i + j) % 4]) for i in range(4)] for j in range(4)]
    stripes = [[(170, 170, 190) if (i // 2) % 2 == 0 else (110, 80, 70) for i in range(8)] for _ in range(2)]
    floor_tex = b.texture(checker, {"magFilter": linear, "minFilter": linear, "wrapS": repeat, "wrapT": repeat})
    wall_tex = b.texture(tiles, {"magFilter": nearest, "minFilter": nearest, "wrapS": clamp, "wrapT": clamp})
    box_tex = b.texture(stripes, {"magFilter": linear, "minFilter": linear, "wrapS": mirror, "wrapT": mirror})
    white = b.material(lambertian("white", (0.8, 0.8, 0.8)))
    floor = b.material(textured("floor-checker", floor_tex, (0.9, 0.9, 0.9), {"scale": [2.0, 2.0]}))
    wall = b.material(textured("wall-tiles", wall_tex, transform={"offset": [-0.25, -0.25], "scale": [1.5, 1.5]}))
    stripes_m = b.material(textured("box-stripes", box_tex, (0.85, 0.85, 0.85), {"scale": [1.5, 1.0]}))
    light = b.material(emitter("light", (1.0, 0.9, 0.75), 12.0))
    glow_tex = b.texture([[(255, 200, 120), (60, 160, 255)], [(120, 255, 90), (255, 90, 160)]],
                         {"magFilter": nearest, "minFilter": nearest, "wrapS": repeat, "wrapT": repeat})
    glow = emitter("glow-panel", (1.0, 0.8, 0.6), 3.0)
    glow["emissiveTexture"] = {"index": glow_tex}
    glow = b.material(glow)
    s = 1.0
    b.quad("floor", (-s, -s, s), (2 * s, 0, 0), (0, 0, -2 * s), floor, uvs=True)
    b.quad("ceiling", (-s, s, -s), (2 * s, 0, 0), (0, 0, 2 * s), white)
    b.quad("back", (-s, -s, -s), (2 * s, 0, 0), (0, 2 * s, 0), wall, uvs=True)
    b.cuboid("box", (0.1, -1.0, -0.3), (0.7, -0.3, 0.3), stripes_m, uvs=True)
    b.quad("light", (-0.35, 0.99, -0.35), (0.7, 0, 0), (0, 0, 0.7), light)  # faces down
    b.quad("glow-panel", (-0.9, 0.25, -0.9), (0.5, 0, 0), (0, 0.5, 0), glow, uvs=True)  # faces the camera
    b.camera((0.0, 0.0, 3.4), 40.0, 1.0)
    b.write(os.path.join(out, "textured.gltf"))


def many_lights_scene(out):
    """An open-topped room lit by many lights of every bounded kind (see the module docs).

    Every spot light stands above the room and its inner cone contains every vertex of the scene
    (checked below): KHR_lights_punctual's falloff (squared ramp in cos theta) and Mitsuba's `spot`
    (linear in angle) agree only where both are 1, so the export is comparable only then."""
    b = Builder()
    floor = b.material(lambertian("floor", (0.6, 0.6, 0.6), reflectance="colorchecker:neutral_6_5"))
    wall = b.material(lambertian("wall", (0.8, 0.8, 0.8), reflectance="colorchecker:white_9_5"))
    left = b.material(lambertian("left-wall", (0.5, 0.4, 0.3), reflectance="colorchecker:light_skin"))
    right = b.material(lambertian("right-wall", (0.3, 0.4, 0.5), reflectance="colorchecker:blue_sky"))
    crate = b.material(lambertian("crate", (0.6, 0.4, 0.1), reflectance="colorchecker:orange_yellow"))
    pillar = b.material(lambertian("pillar", (0.3, 0.4, 0.1), reflectance="colorchecker:yellow_green"))
    shelf = b.material(lambertian("shelf", (0.5, 0.5, 0.5),
                                  reflectance={"wavelengths": [360, 480, 560, 830], "values": [0.3, 0.35, 0.6, 0.7]}))
    b.quad("floor", (-2, 0, 2), (4, 0, 0), (0, 0, -4), floor)
    b.quad("back-wall", (-2, 0, -2), (4, 0, 0), (0, 2, 0), wall)
    b.quad("left-wall", (-2, 0, 2), (0, 0, -4), (0, 2, 0), left)
    b.quad("right-wall", (2, 0, -2), (0, 0, 4), (0, 2, 0), right)
    b.cuboid("crate", (0.2, 0.0, -0.6), (0.9, 0.6, 0.1), crate)
    b.cuboid("pillar", (-1.1, 0.0, -1.3), (-0.6, 1.3, -0.8), pillar)
    b.quad("shelf", (-1.6, 0.9, 1.2), (0.9, 0, 0), (0, 0, -0.6), shelf)  # faces up, lit from below too

    # Emissive squares: one-sided (glTF's default), (centre, edge u, edge v) with the front face along
    # u x v; (luminance cd/m2, emissiveFactor RGB or a spectrum).
    lamps = [
        ("back-warm", (-1.2, 1.5, -1.99), (0.3, 0, 0), (0, 0.3, 0), 40.0, (1, 1, 1), "A"),
        ("back-cool", (1.0, 0.8, -1.99), (0.2, 0, 0), (0, 0.2, 0), 60.0, (1, 1, 1), "D65"),
        ("left-red", (-1.99, 1.0, -0.5), (0, 0, -0.25), (0, 0.25, 0), 30.0, (1.0, 0.2, 0.1), None),
        ("right-green", (1.99, 1.4, 0.5), (0, 0, 0.2), (0, 0.3, 0), 25.0, (0.2, 1.0, 0.3), None),
        ("right-blue", (1.99, 0.3, -1.2), (0, 0, 0.15), (0, 0.15, 0), 80.0, (0.2, 0.3, 1.0), None),
        ("floor-f11", (-1.0, 0.005, 1.0), (0.2, 0, 0), (0, 0, -0.2), 20.0, (1, 1, 1), "F11"),
        ("floor-small", (1.4, 0.005, 1.4), (0.1, 0, 0), (0, 0, -0.1), 150.0, (1, 1, 1), "blackbody:2700"),
        ("hanging-panel", (0.3, 1.9, -0.6), (0.4, 0, 0), (0, 0, 0.4), 15.0, (1, 1, 1), "D65"),
        ("hanging-small", (-1.3, 1.6, 1.3), (0.2, 0, 0), (0, 0, 0.2), 35.0, (1, 1, 1), "blackbody:4000"),
        ("pair-front", (0.0, 1.0, 0.81), (0.2, 0, 0), (0, 0.25, 0), 30.0, (1, 1, 1), "D65"),
        ("pair-back", (0.0, 1.0, 0.79), (-0.2, 0, 0), (0, 0.25, 0), 30.0, (1, 1, 1), "A"),
        ("hidden", (-0.5, 1.2, 1.9), (-0.3, 0, 0), (0, 0.3, 0), 50.0, (1, 1, 1), "D65"),
        ("behind-crate", (0.55, 0.005, -1.2), (0.2, 0, 0), (0, 0, -0.2), 40.0, (1.0, 0.7, 0.4), None),
        ("crate-top", (0.55, 0.605, -0.25), (0.15, 0, 0), (0, 0, -0.15), 60.0, (0.6, 0.4, 1.0), None),
        ("corner-tilted", (1.7, 1.7, -1.7), (0.15, -0.15, -0.15), (0.25, 0, 0.25), 45.0, (1, 1, 1), "blackbody:5000"),
        ("far-dim", (-1.99, 0.25, -1.7), (0, 0, -0.3), (0, 0.2, 0), 5.0, (1, 1, 1), "F11"),
        ("pillar-face", (-0.85, 1.0, -0.795), (0.2, 0, 0), (0, 0.2, 0), 70.0, (1.0, 0.9, 0.5), None),
        ("under-shelf", (-1.15, 0.895, 0.9), (0.2, 0, 0), (0, 0, 0.2), 40.0, (1, 1, 1), "blackbody:3200"),
        # Faces the floor from 0.35 m, its back to the camera: the pool of light around it is mostly its own.
        ("floor-wash", (0.2, 0.35, 1.45), (0.3, 0, 0), (0, 0, 0.3), 60.0, (1, 1, 1), "blackbody:3000"),
    ]
    for name, c, u, v, strength, rgb, spd in lamps:
        m = b.material(emitter("lamp-" + name, rgb, strength, spd=spd))
        corner = add(c, scale(add(u, v), -0.5))
        b.quad("lamp-" + name, corner, u, v, m)

    lights, extra = [], []
    points = [  # (position, intensity cd, RGB, spectrum)
        ((-1.5, 0.4, 0.2), 0.6, (1, 1, 1), "A"),
        ((1.5, 1.2, 1.2), 1.5, (1, 1, 1), "D65"),
        ((0.0, 1.8, 0.0), 2.5, (1.0, 0.9, 0.7), None),
        ((-0.3, 0.3, -1.6), 0.4, (1, 1, 1), "F11"),
        ((1.2, 0.25, -0.2), 0.8, (0.4, 0.6, 1.0), None),
        ((-1.6, 1.7, -1.6), 1.2, (1, 1, 1), "blackbody:3000"),
        ((0.8, 0.5, 1.6), 0.5, (1.0, 0.3, 0.3), None),
        ((-0.85, 1.6, -1.05), 1.0, (1, 1, 1), "D65"),
        ((1.7, 0.9, -1.0), 0.7, (0.5, 1.0, 0.5), None),
        ((-1.3, 0.6, 0.9), 0.3, (1, 1, 1), "blackbody:6500"),
    ]
    for k, (p, cd, rgb, spd) in enumerate(points):
        light = {"name": f"point-{k}", "type": "point", "color": list(rgb), "intensity": cd}
        if spd is not None:
            light["extensions"] = {"UNWEAVE_spectral": {"spd": spd}}
        extra.append({"name": light["name"], "translation": list(p),
                      "extensions": {"KHR_lights_punctual": {"light": len(lights)}}})
        lights.append(light)
    vertices = [tuple(v) for mesh in b._positions for v in mesh]
    spots = [  # (position, aim point, intensity cd, RGB, spectrum, outer - inner in degrees)
        ((0.0, 5.0, 0.0), (0.0, 0.0, 0.0), 20.0, (1, 1, 1), "D65", 10.0),
        ((1.5, 4.5, -1.0), (0.3, 0.0, -0.2), 12.0, (1, 1, 1), "A", 5.0),
        ((-1.8, 5.5, 1.5), (-0.5, 0.0, 0.3), 30.0, (1.0, 0.8, 0.6), None, 15.0),
        ((2.0, 6.0, 2.0), (0.0, 0.5, 0.0), 25.0, (0.6, 0.8, 1.0), None, 8.0),
        ((-1.0, 4.8, -2.0), (-0.4, 0.0, -0.4), 15.0, (1, 1, 1), "F11", 12.0),
        ((0.5, 7.0, 1.0), (0.2, 0.0, 0.0), 40.0, (1, 1, 1), "blackbody:3500", 6.0),
    ]
    for k, (p, target, cd, rgb, spd, band_deg) in enumerate(spots):
        d = norm(tuple(t - q for t, q in zip(target, p)))
        widest = max(math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(norm(tuple(x - q for x, q in zip(v, p))), d)))))
                     for v in vertices)
        inner = widest + math.radians(3.0)
        outer = inner + math.radians(band_deg)
        assert outer < math.pi / 2, f"spot-{k}: the room does not fit in its cone"
        light = {"name": f"spot-{k}", "type": "spot", "color": list(rgb), "intensity": cd,
                 "spot": {"innerConeAngle": round(inner, 6), "outerConeAngle": round(outer, 6)}}
        if spd is not None:
            light["extensions"] = {"UNWEAVE_spectral": {"spd": spd}}
        extra.append({"name": light["name"], "translation": list(p), "rotation": rotation_to(d),
                      "extensions": {"KHR_lights_punctual": {"light": len(lights)}}})
        lights.append(light)
    sun = {"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.85], "intensity": 1.2}
    extra.append({"name": "sun", "rotation": rotation_to(norm((0.45, -1.0, -0.3))),
                  "extensions": {"KHR_lights_punctual": {"light": len(lights)}}})
    lights.append(sun)
    b.camera((0.0, 3.0, 4.4), 50.0, 1.0, tilt_down_deg=30.0)
    b.write(os.path.join(out, "many-lights.gltf"), lights=lights, extra_nodes=extra)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "scenes")
    os.makedirs(out, exist_ok=True)
    conductor_scene(out)
    dielectric_scene(out)
    dielectric_scene(out, absorbing=True)
    punctual_scene(out)
    punctual_scene(out, orthographic=True)
    many_lights_scene(out)
    textured_scene(out)
    colorchecker_area_scene(out)


if __name__ == "__main__":
    main()
