#!/usr/bin/env python3
"""Makes the images of scenes/textures.yaml, procedurally (no photographs, no downloads):

  glaze.png            a vase's painted glaze: bands and a wave (sRGB colour)
  glaze_roughness.png  its roughness: the paint glossier than the bare clay (linear grey)
  label.png            a bottle's label: a cream band with a border and an emblem
  tiles_normal.png     a tiled floor's normal map (tangent space, OpenGL's +y up)
  tiles.png            the tiles' colour
  studio.exr           a lat-long studio environment: a soft key light, a fill, a grey
                       cyclorama, z up (the centre column faces +x)

  python3 make_textures.py    (writes them beside itself; needs oiiotool, from
                               Debian's openimageio-tools, to encode PNG and EXR)
"""
import math
import os
import struct
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def clamp(x, lo=0.0, hi=1.0):
    return lo if x < lo else hi if x > hi else x


def smooth(e0, e1, x):
    t = clamp((x - e0) / (e1 - e0))
    return t * t * (3 - 2 * t)


def mix(a, b, t):
    return tuple(x + (y - x) * t for x, y in zip(a, b))


def write(name, w, h, pixel, kind):
    """kind: 'srgb8' (values 0-1 encoded as sRGB), 'linear8', 'grey8', 'half'."""
    tmp = tempfile.NamedTemporaryFile(suffix=".pfm", delete=False)
    with tmp:
        tmp.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        for y in range(h - 1, -1, -1):  # PFM rows run bottom to top
            row = []
            for x in range(w):
                c = pixel(x, y)
                if kind == "srgb8":
                    c = tuple(12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055 for v in map(clamp, c))
                row += c
            tmp.write(struct.pack("<%df" % len(row), *row))
    out = os.path.join(HERE, name)
    args = ["oiiotool", tmp.name]
    if kind == "grey8":
        args += ["--ch", "R"]
    args += ["-d", "half" if kind == "half" else "uint8"]
    if kind == "half":
        args += ["--compression", "zip"]
    subprocess.run(args + ["-o", out], check=True)
    os.unlink(tmp.name)


def glaze(x, y, w=512, h=256):
    u, v = (x + 0.5) / w, 1 - (y + 0.5) / h
    clay = (0.55, 0.32, 0.2)
    cobalt, cream = (0.08, 0.16, 0.5), (0.85, 0.8, 0.66)
    c = cream
    band = lambda v0, v1: smooth(v0, v0 + 0.01, v) * (1 - smooth(v1, v1 + 0.01, v))
    wave = 0.62 + 0.05 * math.sin(u * 2 * math.pi * 8)
    c = mix(c, cobalt, band(0.2, 0.26) + band(0.8, 0.84) + band(wave - 0.03, wave + 0.03))
    dots = math.sin(u * 2 * math.pi * 24) * math.sin((v - 0.4) * math.pi * 12)
    c = mix(c, cobalt, smooth(0.75, 0.8, dots) * band(0.33, 0.5))
    return mix(c, clay, 1 - smooth(0.05, 0.07, v))  # the foot unglazed


def glaze_roughness(x, y):
    v = 1 - (y + 0.5) / 256
    r = 0.15 + 0.5 * (1 - smooth(0.05, 0.07, v))  # glossy glaze, rough clay foot
    return (r, r, r)


def label(x, y, w=512, h=128):
    u, v = (x + 0.5) / w, 1 - (y + 0.5) / h
    paper, red, ink = (0.86, 0.8, 0.64), (0.55, 0.06, 0.05), (0.12, 0.08, 0.05)
    c = paper
    border = min(v, 1 - v)
    c = mix(c, red, 1 - smooth(0.06, 0.08, border))
    c = mix(c, ink, (1 - smooth(0.11, 0.115, border)) * smooth(0.095, 0.1, border))
    # an emblem: a ring and a star at the label's centre (u = 0.5), stretched by the aspect
    du, dv = (u - 0.5) * w / h, v - 0.5
    r = math.hypot(du, dv)
    c = mix(c, red, smooth(0.3, 0.31, r) * (1 - smooth(0.34, 0.35, r)))
    a = math.atan2(dv, du)
    star = 0.17 + 0.08 * math.cos(5 * a)
    return mix(c, red, 1 - smooth(star, star + 0.01, r))


def tile_height(x, y, n=256, tiles=4):
    s = n / tiles
    fx, fy = (x % s) / s, (y % s) / s
    edge = min(fx, 1 - fx, fy, 1 - fy)
    return smooth(0.0, 0.06, edge)


def tiles_normal(x, y, n=256):
    k = 6.0  # height per unit of (u, v)
    hx = (tile_height((x + 1) % n, y) - tile_height((x - 1) % n, y)) * n / 2
    hy = (tile_height(x, (y - 1) % n) - tile_height(x, (y + 1) % n)) * n / 2  # +y up: the image's rows run down
    nx, ny, nz = -hx / k / 4, -hy / k / 4, 1.0
    l = math.sqrt(nx * nx + ny * ny + nz * nz)
    return (0.5 + 0.5 * nx / l, 0.5 + 0.5 * ny / l, 0.5 + 0.5 * nz / l)


def tiles(x, y, n=256):
    t = ((x * 4 // n) + (y * 4 // n)) % 2
    base = (0.62, 0.6, 0.56) if t else (0.5, 0.47, 0.43)
    return mix((0.3, 0.29, 0.27), base, tile_height(x, y))


def studio(x, y, w=512, h=256):
    lon = math.pi - 2 * math.pi * (x + 0.5) / w
    lat = math.pi / 2 - math.pi * (y + 0.5) / h
    d = (math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat))
    # The cyclorama: grey, darker towards the floor.
    g = 0.12 + 0.18 * smooth(-0.3, 0.6, d[2])
    c = (g, g, g * 1.05)

    def softbox(center_lon, center_lat, size, radiance):
        cl, sl = math.radians(center_lon), math.radians(center_lat)
        axis = (math.cos(sl) * math.cos(cl), math.cos(sl) * math.sin(cl), math.sin(sl))
        cosang = sum(a * b for a, b in zip(axis, d))
        return radiance * smooth(math.cos(math.radians(size)), math.cos(math.radians(size * 0.8)), cosang)

    key = softbox(15, 35, 14, 40.0)    # warm key, to the right of the camera's view
    fill = softbox(-120, 20, 30, 2.5)  # cool fill, left of the camera
    rim = softbox(180, 60, 8, 12.0)    # rim from behind, high
    return (c[0] + key + 0.8 * fill + rim, c[1] + 0.92 * key + 0.9 * fill + rim, c[2] + 0.8 * key + fill + rim)


if __name__ == "__main__":
    write("glaze.png", 512, 256, glaze, "srgb8")
    write("glaze_roughness.png", 512, 256, glaze_roughness, "grey8")
    write("label.png", 512, 128, label, "srgb8")
    write("tiles_normal.png", 256, 256, tiles_normal, "linear8")
    write("tiles.png", 256, 256, tiles, "srgb8")
    write("studio.exr", 512, 256, studio, "half")
