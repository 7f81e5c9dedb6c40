#!/usr/bin/env python3
"""A smooth sky-and-sun latitude-longitude environment map (OpenEXR), for `--environment-map`.

    .venv/bin/python tools/sky_map.py sky.exr [--width 512]

A blue sky brightening toward the zenith (about 5 cd/m2 there) and varying with azimuth, a dim
ground, and a warm Gaussian 'sun' (sigma ~ 8 deg, peak ~ 120 cd/m2) 50 deg from the zenith at
azimuth 60 deg; linear Rec.709, values in cd/m2, unweave's and Mitsuba's convention (top row +Y,
image centre +Z). Smooth on purpose: it is the map of the Mitsuba cross-check
(tools/mitsuba_check.py), and Mitsuba centres its rows at theta = j pi/(H-1) where unweave uses
(j + 1/2) pi/H (docs/crosscheck.md); at 512x256 the two agree within 0.2 %.
"""

import argparse

import numpy as np


def radiance(width, height):
    """H x W x 3 linear Rec.709 radiance in cd/m2 at the texel centres."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    phi, theta = np.meshgrid(2 * np.pi * u, np.pi * v)
    d = np.stack([np.sin(phi) * np.sin(theta), np.cos(theta), -np.cos(phi) * np.sin(theta)], axis=-1)
    sun_theta, sun_phi = np.radians(50.0), np.radians(60.0)
    sun = np.array([np.sin(sun_phi) * np.sin(sun_theta), np.cos(sun_theta), -np.cos(sun_phi) * np.sin(sun_theta)])
    sky = 8.0 * (0.55 + 0.45 * np.cos(theta)) * (1.0 + 0.3 * np.cos(phi - 1.0))
    glow = 120.0 * np.exp(-(1.0 - d @ sun) / 0.02)
    return sky[..., None] * np.array([0.35, 0.55, 1.0]) + glow[..., None] * np.array([1.0, 0.85, 0.6])


def write(path, width=512):
    """Writes the map (width x width/2 texels, float32) with Mitsuba's OpenEXR writer."""
    import mitsuba as mi

    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    rgb = radiance(width, width // 2).astype(np.float32)
    mi.Bitmap(rgb, mi.Bitmap.PixelFormat.RGB).write(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("output", help="the OpenEXR file to write")
    ap.add_argument("--width", type=int, default=512, help="texels around (height = width/2)")
    args = ap.parse_args()
    write(args.output, args.width)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
