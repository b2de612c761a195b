"""The CPU time that stepping from Python costs over the command line, for the same steps.

Runs a preset N steps on one thread in the command line (`ebullition run --steps N`) and in
Python (`Simulation.step(N)`), each in its own process, in interleaved pairs, with the outputs
off in both (no rows, snapshots or frames on the way: the scene's row interval is set past the
run, its snapshot times emptied). Each process's CPU time (user + system, from the operating
system) includes starting up and building the scene, so the same is measured with a few steps
(`--short`) and subtracted: what is left is the stepping. Prints each pair and the median ratio.

    python crates/python/bench/overhead.py [--preset tube-fast] [--steps 20000] [--pairs 5]

The binary is $EBULLITION_BIN or target/release/ebullition.
"""

import argparse
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile

import ebullition as eb

REPO = pathlib.Path(__file__).resolve().parents[3]


def child_cpu(cmd):
    """The CPU time (s, user + system) of running `cmd` to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="tube-fast")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--short", type=int, default=10)
    ap.add_argument("--pairs", type=int, default=5)
    args = ap.parse_args()
    binary = os.environ.get("EBULLITION_BIN", str(REPO / "target" / "release" / "ebullition"))

    scene = eb.Scene.preset(args.preset)
    scene["run.output_interval"] = 10 * args.steps
    scene["run.snapshot_times"] = []
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="ebullition-overhead-"))
    path = tmp / "scene.toml"
    path.write_text(scene.to_toml())

    def cli(n):
        return child_cpu([binary, "run", str(path), "--steps", str(n), "--threads", "1",
                          "--out", str(tmp / "out"), "--overwrite", "--force"])

    def py(n):
        code = (
            "import ebullition as eb;"
            f"s = eb.Scene.from_file({str(path)!r});"
            "sim = eb.Simulation(s, threads=1, force=True);"
            f"sim.step({n})"
        )
        return child_cpu([sys.executable, "-c", code])

    short_cli = statistics.median(cli(args.short) for _ in range(3))
    short_py = statistics.median(py(args.short) for _ in range(3))
    print(f"{args.preset}, {args.steps} steps, 1 thread; start-up and build: "
          f"CLI {short_cli:.3f} s, Python {short_py:.3f} s (CPU, median of 3)")
    ratios = []
    for k in range(args.pairs):
        a = cli(args.steps) - short_cli
        b = py(args.steps) - short_py
        ratios.append(b / a)
        print(f"pair {k + 1}: CLI {a:.3f} s, Python {b:.3f} s, Python/CLI {b / a:.4f}")
    print(f"median Python/CLI over {args.pairs} pairs: {statistics.median(ratios):.4f} "
          f"(range {min(ratios):.4f}–{max(ratios):.4f})")


if __name__ == "__main__":
    main()
