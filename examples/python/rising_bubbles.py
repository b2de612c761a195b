"""Two bubbles rising in the tube of water (the `tube-fast` preset) for a few hundred steps:
the fluid's speed with its streamlines, and the bubbles' paths, drawn with matplotlib.

    pip install ./crates/python matplotlib
    python examples/python/rising_bubbles.py [--steps 800] [--out rising_bubbles.png]

It steps the preset from rest, reads the bubbles' rows every 20 steps (the columns of
bubbles.csv) and the velocity field at the end (a (ny, nx, 2) numpy array in m/s).
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only: no window needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ebullition as eb  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description="tube-fast's first steps, drawn")
    ap.add_argument("--steps", type=int, default=800, help="fluid steps (default 800: 0.021 s)")
    ap.add_argument("--every", type=int, default=20, help="steps between bubble rows")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--out", default="rising_bubbles.png")
    args = ap.parse_args()

    scene = eb.Scene.preset("tube-fast")
    sim = eb.Simulation(scene, threads=args.threads)
    paths = {}  # bubble id -> list of (x, y)
    while sim.step_count < args.steps:
        sim.step(min(args.every, args.steps - sim.step_count))
        b = sim.bubbles()
        for k, i in enumerate(b["id"]):
            paths.setdefault(int(i), []).append((b["x"][k], b["y"][k]))

    u = sim.velocity  # (ny, nx, 2), m/s
    speed = np.hypot(u[..., 0], u[..., 1])
    x, y = sim.x * 1e3, sim.y * 1e3  # mm
    fig, ax = plt.subplots(figsize=(4.5, 7.5))
    image = ax.pcolormesh(x, y, speed, shading="auto", cmap="viridis")
    ax.streamplot(x, y, u[..., 0], u[..., 1], color="white", linewidth=0.5, density=1.2)
    for i, p in paths.items():
        p = np.array(p) * 1e3
        ax.plot(p[:, 0], p[:, 1], "-", color="magenta", lw=1.5, label=f"bubble {i}")
    b = sim.bubbles()
    for k in range(len(b["id"])):
        ax.add_patch(plt.Circle((b["x"][k] * 1e3, b["y"][k] * 1e3), b["radius"][k] * 1e3,
                                fill=False, color="magenta", lw=1.5))
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{scene.name}: t = {sim.time:.3f} s, step {sim.step_count}")
    fig.colorbar(image, ax=ax, label="|u| (m/s)", shrink=0.8)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    top = max(p[-1][1] for p in paths.values())
    print(f"{sim.step_count} steps to t = {sim.time:.4f} s; highest bubble at y = {top * 1e3:.2f} mm; "
          f"largest speed {speed.max():.4f} m/s; wrote {args.out}")


if __name__ == "__main__":
    main()
