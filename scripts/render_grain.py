#!/usr/bin/env python3
"""Renders a crushlab grain (balls and bonds) to a PNG picture, with only the Python standard
library: orthographic view, z-buffered shaded spheres, bonds drawn as thin sticks through the
cut-away half (x > 0 removed when --cut is given). Input: a ParaView snapshot written by crushlab
(.vtp: balls with `radius`, bonds as lines with `bond_state`, 0 intact / 1 tension / 2 shear;
broken bonds are drawn red / blue) or a grain file (.txt).

usage: scripts/render_grain.py GRAIN.vtp|GRAIN.txt OUT.png [--size 600] [--cut]
"""
import math
import struct
import sys
import xml.etree.ElementTree as ET
import zlib


def read_vtp(path):
    """Balls (x, y, z, r) and bonds (i, j, state) of a crushlab VTK XML PolyData file (ascii)."""
    piece = ET.parse(path).getroot().find('PolyData/Piece')
    def numbers(node, cast):
        return [cast(t) for t in node.text.split()]
    pts = numbers(piece.find('Points/DataArray'), float)
    arrays = {a.get('Name'): a for a in piece.iter('DataArray') if a.get('Name')}
    radius = numbers(piece.find("PointData/DataArray[@Name='radius']"), float)
    balls = [(pts[3 * k], pts[3 * k + 1], pts[3 * k + 2], radius[k]) for k in range(len(radius))]
    bonds = []
    lines = piece.find('Lines')
    if lines is not None:
        conn = numbers(lines.find("DataArray[@Name='connectivity']"), int)
        state_node = piece.find("CellData/DataArray[@Name='bond_state']")
        state = numbers(state_node, int) if state_node is not None else [0] * (len(conn) // 2)
        bonds = [(conn[2 * k], conn[2 * k + 1], state[k]) for k in range(len(conn) // 2)]
    return balls, bonds


def read_grain(path):
    balls, bonds = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith('#'):
                continue
            if t[0] == 'ball':
                balls.append(tuple(float(v) for v in t[1:5]))
            elif t[0] == 'bond':
                bonds.append((int(t[1]), int(t[2]), 0))
    return balls, bonds


def write_png(path, w, h, rgb):
    raw = b''.join(b'\x00' + bytes(rgb[y * w * 3:(y + 1) * w * 3]) for y in range(h))
    def chunk(kind, data):
        c = struct.pack('>I', len(data)) + kind + data
        return c + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    png = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
    png += chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')
    with open(path, 'wb') as f:
        f.write(png)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    size = int(args[args.index('--size') + 1]) if '--size' in args else 600
    cut = '--cut' in args
    balls, bonds = read_vtp(args[0]) if args[0].endswith('.vtp') else read_grain(args[0])
    # centre the picture on the balls' centroid (a crushed grain sits on its platen at z = 0)
    c = [sum(b[k] for b in balls) / len(balls) for k in range(3)]
    balls = [(x - c[0], y - c[1], z - c[2], r) for x, y, z, r in balls]
    # view from (1, 0.6, 0.8): screen axes u, v and depth
    view = (1.0, 0.6, 0.8)
    n = math.sqrt(sum(c * c for c in view))
    d = tuple(c / n for c in view)
    u = (d[1], -d[0], 0.0)
    nu = math.hypot(u[0], u[1])
    u = (u[0] / nu, u[1] / nu, 0.0)
    v = (d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0])
    dot = lambda a, b: a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    extent = max(math.sqrt(x * x + y * y + z * z) + r for x, y, z, r in balls)
    scale = 0.46 * size / extent
    zbuf = [-1e30] * (size * size)
    rgb = bytearray([255, 255, 255] * (size * size))
    light = (0.4, 0.7, 0.6)
    ln = math.sqrt(dot(light, light))
    light = tuple(c / ln for c in light)
    shown = [not (cut and b[0] > 0) for b in balls]
    rmin = min(b[3] for b in balls)
    rmax = max(b[3] for b in balls)
    for k, (x, y, z, r) in enumerate(balls):
        if not shown[k]:
            continue
        p = (x, y, z)
        cx, cy, cz = size / 2 + scale * dot(p, u), size / 2 - scale * dot(p, v), dot(p, d)
        rp = scale * r
        t = 0.5 if rmax == rmin else (r - rmin) / (rmax - rmin)
        base = (0.85 - 0.25 * t, 0.62 - 0.1 * t, 0.35 + 0.3 * t)  # sand to slate by size
        for py in range(max(0, int(cy - rp)), min(size, int(cy + rp) + 2)):
            for px in range(max(0, int(cx - rp)), min(size, int(cx + rp) + 2)):
                sx, sy = (px - cx) / rp, (cy - py) / rp
                q = sx * sx + sy * sy
                if q > 1:
                    continue
                sz = math.sqrt(1 - q)
                depth = cz + r * sz
                i = py * size + px
                if depth <= zbuf[i]:
                    continue
                zbuf[i] = depth
                nrm = (sx * u[0] + sy * v[0] + sz * d[0], sx * u[1] + sy * v[1] + sz * d[1], sx * u[2] + sy * v[2] + sz * d[2])
                shade = 0.25 + 0.75 * max(0.0, dot(nrm, light))
                rgb[3 * i:3 * i + 3] = bytes(min(255, int(255 * c * shade)) for c in base)
    if cut:  # bonds of the removed half, seen in front of the cut face
        colour = {0: b'\x30\x30\x80', 1: b'\xd0\x20\x20', 2: b'\x20\x90\xd0'}
        for i, j, state in bonds:
            if shown[i] and shown[j]:
                continue
            a, b = balls[i], balls[j]
            for s in range(40):
                f = s / 39
                p = tuple(a[c] + f * (b[c] - a[c]) for c in range(3))
                px, py = int(size / 2 + scale * dot(p, u)), int(size / 2 - scale * dot(p, v))
                for ox in (0, 1):
                    for oy in (0, 1):
                        q = (py + oy) * size + px + ox
                        if 0 <= px + ox < size and 0 <= py + oy < size and dot(p, d) + 1e-9 > zbuf[q] - 2 * rmax:
                            rgb[3 * q:3 * q + 3] = colour.get(state, colour[0])
    write_png(args[1], size, size, rgb)
    print(f"{args[1]}: {sum(shown)} of {len(balls)} balls, {len(bonds)} bonds")


if __name__ == '__main__':
    main()
