#!/usr/bin/env python3
"""The sand and silt checks of docs/scenarios.md, from the output folder of `ebullition run`.

`full_sand_fast` (tests/scenarios.rs) measures sand-fast in process, every step. The paper's
`sand` is a million steps (about an hour), so its checks are taken afterwards from what `run`
wrote: the grains at each snapshot (`grains_*.vtp`), the bubble every output interval
(`bubbles.csv`). The definitions are the test's:

- the path band: x_b0 ± (R_b + 2 R_max), from 2 R_b above the bubble's start, 2 R_max tall;
  the control band the same, a quarter of the width aside, towards the wider half;
- solid fraction: the exact area of the disks inside the band over its area (here by
  integrating each disk's chord over x, to 1e-9 relative);
- the deepest grain-grain overlap over the smaller radius (here: at the snapshots only);
- the grains that start in the path band: their mean distance from the path's vertical;
- for a packing confined to a bed (`packing.region`): the column along the whole path, the path
  band's width from its bottom to the bed's top, and the control column beside it;
- with a bonds frame at step 0 (`bonds_00000000.vtp`): the bonds farther than two bubble
  diameters from the bubble's whole path (their midpoints), how many of them broke (with the
  counting noise √k), and how many bonds broke while the bubble was farther than that from
  them (the settled-bed check of docs/scenarios.md);
- where bonds broke (`bonds_broken.csv`, silt): the angle of each broken bond's position from
  the vertical through the bubble's centre when it broke (here interpolated in time between the
  rows of bubbles.csv) and through its start, + to the right, in 30° bins above the centre.

Python 3 standard library only. Usage: python3 docs/tools/run_checks.py OUT [R_MAX] [--svg FILE]
(R_MAX, m, the packing's largest grain radius: 2.5e-3 for the sand presets, the default,
2.5e-5 for silt's). `--svg FILE` also draws where the bonds broke: the domain, the bubble's path
and its start and end, the rays 30° and 60° from the vertical through the start (the bins'
edges), and a dot per broken bond, coloured by when it broke (blue first, red last).
"""

import csv
import glob
import math
import os
import re
import struct
import sys
import zlib


def read_arrays(path):
    """The data arrays of a `.vtp` file of `run`, by name (`points` for the points), as tuples:
    the binary form `run` writes (appended raw data, UInt64 headers, zlib-compressed blocks or
    uncompressed) or the ASCII form."""
    raw = open(path, "rb").read()
    end = raw.find(b"<AppendedData")
    head = (raw if end < 0 else raw[:end]).decode()
    out = {}
    if end < 0:
        for m in re.finditer(r"<DataArray([^>]*)>(.*?)</DataArray>", head, re.S):
            name = re.search(r'Name="(\w+)"', m.group(1))
            out[name.group(1) if name else "points"] = tuple(float(v) for v in m.group(2).split())
        return out
    base = raw.index(b"_", end) + 1
    compressed = "vtkZLibDataCompressor" in head[:head.index("<PolyData")]
    for m in re.finditer(r"<DataArray([^>]*?)/>", head):
        attrs = m.group(1)
        kind = re.search(r'type="(\w+)"', attrs).group(1)
        name = re.search(r'Name="(\w+)"', attrs)
        p = base + int(re.search(r'offset="(\d+)"', attrs).group(1))
        if compressed:
            blocks = struct.unpack("<Q", raw[p:p + 8])[0]
            sizes = struct.unpack("<%dQ" % blocks, raw[p + 24:p + 24 + 8 * blocks])
            p += 24 + 8 * blocks
            data = b""
            for size in sizes:
                data += zlib.decompress(raw[p:p + size])
                p += size
        else:
            size = struct.unpack("<Q", raw[p:p + 8])[0]
            data = raw[p + 8:p + 8 + size]
        fmt = {"Float64": "d", "Float32": "f", "Int64": "q", "Int32": "i", "UInt8": "B"}[kind]
        out[name.group(1) if name else "points"] = struct.unpack(
            "<%d%s" % (len(data) // struct.calcsize(fmt), fmt), data)
    return out


def read_vtp(path):
    """(step, [(x, y, radius)]) of a grains_*.vtp or bubbles_*.vtp snapshot of `run`."""
    a = read_arrays(path)
    radius, points = a["radius"], a["points"]
    disks = [(points[3 * i], points[3 * i + 1], r) for i, r in enumerate(radius)]
    step = int(re.search(r"_(\d+)\.vtp$", path).group(1))
    return step, disks


def far_bonds(out, rows, broken):
    """The bonds farther than two bubble diameters from the bubble's whole path (their
    midpoints, from the first bonds frame), how many of them broke, and how many bonds of all
    broke while the bubble was farther than two diameters from them: (far, far broken, broken
    while far, diameter); None without a bonds frame at step 0."""
    frame = os.path.join(out, "bonds_00000000.vtp")
    if not os.path.exists(frame):
        return None
    a = read_arrays(frame)
    pts, con = a["points"], a["connectivity"]
    mids = [((pts[3 * int(i)] + pts[3 * int(j)]) / 2, (pts[3 * int(i) + 1] + pts[3 * int(j) + 1]) / 2)
            for i, j in zip(con[0::2], con[1::2])]
    path = [(float(r["t"]), float(r["x"]), float(r["y"])) for r in rows]
    diameter = 2.0 * float(rows[0]["radius"])

    def from_path(x, y):
        return min(math.hypot(x - px, y - py) for _, px, py in path)

    def bubble_then(t):
        _, px, py = min(path, key=lambda p: abs(p[0] - t))
        return px, py

    far = sum(1 for m in mids if from_path(*m) > 2.0 * diameter)
    points = [(float(r["t"]), float(r["x"]), float(r["y"])) for r in broken]
    far_broken = sum(1 for _, x, y in points if from_path(x, y) > 2.0 * diameter)
    while_far = sum(1 for t, x, y in points
                    if math.hypot(x - bubble_then(t)[0], y - bubble_then(t)[1]) > 2.0 * diameter)
    return far, far_broken, while_far, diameter


def disk_in_band(x, y, r, band, n=4000):
    """Area of the disk (x, y, r) inside band = (x0, x1, y0, y1), by the midpoint rule on the
    chord length over x (smooth except at the band's edges, which the rule brackets)."""
    x0, x1, y0, y1 = band
    a, b = max(x0, x - r), min(x1, x + r)
    if a >= b or y + r <= y0 or y - r >= y1:
        return 0.0
    dx = (b - a) / n
    area = 0.0
    for k in range(n):
        xs = a + (k + 0.5) * dx
        s = math.sqrt(max(r * r - (xs - x) ** 2, 0.0))
        area += max(min(y + s, y1) - max(y - s, y0), 0.0)
    return area * dx


def solid_fraction(grains, band):
    x0, x1, y0, y1 = band
    return sum(disk_in_band(x, y, r, band) for x, y, r in grains) / ((x1 - x0) * (y1 - y0))


def deepest_overlap(grains):
    order = sorted(range(len(grains)), key=lambda i: grains[i][0])
    r_max = max(g[2] for g in grains)
    best = 0.0
    for k, a in enumerate(order):
        xa, ya, ra = grains[a]
        for b in order[k + 1:]:
            xb, yb, rb = grains[b]
            if xb - xa > ra + r_max:
                break
            depth = ra + rb - math.hypot(xb - xa, yb - ya)
            if depth > 0.0:
                best = max(best, depth / min(ra, rb))
    return best


def broken_bonds_svg(path, width, height, rows, broken):
    """Writes the map of `--svg` (module docs) to `path`."""
    scale = 400.0 / max(width, height)
    px = lambda x: x * scale
    py = lambda y: (height - y) * scale
    x0, y0, r0 = (float(rows[0][k]) for k in ("x", "y", "radius"))
    x1, y1 = float(rows[-1]["x"]), float(rows[-1]["y"])
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{px(width):.0f}" height="{py(0):.0f}">',
             f'<rect width="{px(width):.1f}" height="{py(0):.1f}" fill="white" stroke="black"/>']
    reach = max(width, height)
    for deg in (-60, -30, 30, 60):
        a = math.radians(deg)
        parts.append(f'<line x1="{px(x0):.1f}" y1="{py(y0):.1f}" x2="{px(x0 + reach * math.sin(a)):.1f}" '
                     f'y2="{py(y0 + reach * math.cos(a)):.1f}" stroke="#bbb" stroke-dasharray="4 3"/>')
    for x, y in ((x0, y0), (x1, y1)):
        parts.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="{r0 * scale:.1f}" fill="none" stroke="#f0c000" stroke-width="2"/>')
    path_points = " ".join(f'{px(float(r["x"])):.1f},{py(float(r["y"])):.1f}' for r in rows)
    parts.append(f'<polyline points="{path_points}" fill="none" stroke="#f0c000" stroke-width="1.5"/>')
    t_end = max(float(r["t"]) for r in broken)
    for r in broken:
        c = float(r["t"]) / t_end if t_end > 0 else 0.0
        parts.append(f'<circle cx="{px(float(r["x"])):.1f}" cy="{py(float(r["y"])):.1f}" r="2.2" '
                     f'fill="rgb({255 * c:.0f},0,{255 * (1 - c):.0f})"/>')
    parts.append("</svg>")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(parts) + "\n")
    os.replace(path + ".tmp", path)


def main():
    args = sys.argv[1:]
    svg = None
    if "--svg" in args:
        k = args.index("--svg")
        svg = args[k + 1]
        del args[k:k + 2]
    out = args[0]
    r_max = float(args[1]) if len(args) > 1 else 2.5e-3
    scene = open(os.path.join(out, "scene.toml")).read()

    def key(name):
        return float(re.search(r"^" + name + r"\s*=\s*([0-9.eE+-]+)", scene, re.M).group(1))

    width, height, dt = key("width"), key("height"), key("dt")
    rows = list(csv.DictReader(open(os.path.join(out, "bubbles.csv"))))
    b0 = rows[0]
    xb, yb, rb = float(b0["x"]), float(b0["y"]), float(b0["radius"])
    half = rb + 2.0 * r_max
    y_lo, y_hi = yb + 2.0 * rb, yb + 2.0 * rb + 2.0 * r_max
    side = 1.0 if xb < 0.5 * width else -1.0
    band = (xb - half, xb + half, y_lo, y_hi)
    xc = xb + side * 0.25 * width
    control = (xc - half, xc + half, y_lo, y_hi)

    region = re.search(r"^region\s*=\s*\[([^\]]*)\]", scene, re.M)
    bed_top = float(region.group(1).split(",")[3]) if region else None
    snaps = sorted(read_vtp(p) for p in glob.glob(os.path.join(out, "grains_*.vtp")))
    tracked = [i for i, (x, y, _) in enumerate(snaps[0][1]) if abs(x - xb) < half and y_lo < y < y_hi]
    print(f"path band x {band[0]*1e3:.2f}..{band[1]*1e3:.2f} mm, y {y_lo*1e3:.2f}..{y_hi*1e3:.2f} mm;"
          f" control at x {xc*1e3:.2f} mm; {len(tracked)} grains start in the band")
    print("step       t (s)     bubble y (mm)  phi path  phi control  aside (mm)  overlap (R)")
    for step, grains in snaps:
        aside = sum(abs(grains[i][0] - xb) for i in tracked) / max(len(tracked), 1)
        bubble = read_vtp(os.path.join(out, f"bubbles_{step:08}.vtp"))[1][0]
        print(f"{step:<10} {step * dt:8.4f}  {bubble[1]*1e3:13.2f}  {solid_fraction(grains, band):8.3f}  "
              f"{solid_fraction(grains, control):11.3f}  {aside*1e3:10.2f}  {deepest_overlap(grains):11.2e}")
    if bed_top is not None and bed_top > y_lo:
        print(f"column along the path, y {y_lo*1e3:.2f}..{bed_top*1e3:.2f} mm (the bed's top): path / control")
        for step, grains in snaps:
            column = (band[0], band[1], y_lo, bed_top)
            beside = (control[0], control[1], y_lo, bed_top)
            print(f"  {step:<10} {step * dt:8.4f}  {solid_fraction(grains, column):.3f} / {solid_fraction(grains, beside):.3f}")

    fy = [float(r["fy_hydro"]) for r in rows[1:]]
    if fy:
        mean = sum(fy) / len(fy)
        s = sorted(fy)
        q = lambda p: s[round((len(s) - 1) * p)]
        print(f"fy_hydro over {len(fy)} rows of bubbles.csv: mean {mean:.3f} N, 5-95 % {q(0.05):.3f} .. {q(0.95):.3f} N,"
              f" min {s[0]:.3f} N, max {s[-1]:.3f} N")
    broken_path = os.path.join(out, "bonds_broken.csv")
    broken = list(csv.DictReader(open(broken_path))) if os.path.exists(broken_path) else []
    if broken:
        ts = [float(r["t"]) for r in rows]

        def bubble_at(t):
            k = next((k for k in range(1, len(ts)) if ts[k] >= t), len(ts) - 1)
            w = 0.0 if ts[k] == ts[k - 1] else min(max((t - ts[k - 1]) / (ts[k] - ts[k - 1]), 0.0), 1.0)
            a, b = rows[k - 1], rows[k]
            return (float(a["x"]) + w * (float(b["x"]) - float(a["x"])),
                    float(a["y"]) + w * (float(b["y"]) - float(a["y"])))

        def bins(centre):
            below, counts, above_theta = 0, [0] * 6, []
            for r in broken:
                x, y = float(r["x"]), float(r["y"])
                cx, cy = centre(float(r["t"]))
                if y < cy:
                    below += 1
                    continue
                theta = math.degrees(math.atan2(x - cx, y - cy))
                counts[min(int((theta + 90.0) // 30.0), 5)] += 1
                above_theta.append(abs(theta))
            return below, counts, above_theta

        print(f"bonds broken: {len(broken)}; by angle: below | -90..-60, -60..-30, -30..0 | 0..30, 30..60, 60..90")
        below, counts, above = bins(bubble_at)
        mean = sum(above) / len(above) if above else float("nan")
        print(f"  about the bubble: {below} | {counts[0]}, {counts[1]}, {counts[2]} | {counts[3]}, {counts[4]}, {counts[5]}"
              f" ({len(above)} above its centre, mean |theta| {mean:.1f} deg)")
        below, counts, _ = bins(lambda t: (xb, yb))
        print(f"  about its start:  {below} | {counts[0]}, {counts[1]}, {counts[2]} | {counts[3]}, {counts[4]}, {counts[5]}")
        if svg:
            broken_bonds_svg(svg, width, height, rows, broken)
            print(f"broken bonds drawn in {svg}")
    b0_rows = [r for r in rows if r.get("id", "0") == "0"]
    far = far_bonds(out, b0_rows, broken)
    if far is not None:
        n, k, while_far, d = far
        noise = 100.0 * math.sqrt(k) / max(n, 1)
        print(f"bonds farther than 2 bubble diameters (2 x {d*1e3:.2f} mm) from the whole path: {n}, "
              f"{k} of them broken ({100.0 * k / max(n, 1):.1f} % +- {noise:.1f} %, counting noise); "
              f"bonds broken while the bubble was farther than that from them: {while_far} of {len(broken)}")
    last = rows[-1]
    print(f"bubble: y {yb*1e3:.2f} -> {float(last['y'])*1e3:.2f} mm at t = {float(last['t']):.4f} s,"
          f" x {xb*1e3:.2f} -> {float(last['x'])*1e3:.2f} mm, radius {rb:.6e} -> {float(last['radius']):.6e} m")


if __name__ == "__main__":
    main()
