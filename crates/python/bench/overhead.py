"""The CPU time that stepping from Python costs over the command line, for the same steps.

Runs a preset N steps on one thread in the command line (`ebullition run --steps N`) and in
Python (`Simulation.step(N)`), each in its own process, in interleaved pairs, with the outputs
off in both (no rows, snapshots or frames on the way: the scene's row interval is set past the
run, its snapshot times and its fluid frame's fields emptied; the command line still writes its
end-of-run files, the same for every run length). Each process's CPU time (user + system, from the operating
system) includes starting up and building the scene, so the same is measured with a few steps
(`--short`) and subtracted: what is left is the stepping. Prints each pair and the median ratio.

    python crates/python/bench/overhead.py [--preset tube-fast] [--steps 20000] [--pairs 5]

CPU time on a shared machine varies by tens of percent from one process to the next. With
`--callgrind`, each process runs under valgrind's callgrind instead and the figure is the number
of instructions it executed: the same count on every run, whatever the machine is doing (use
about 300 steps: callgrind runs some 50 times slower).

The binary is $EBULLITION_BIN or target/release/ebullition.
"""

import argparse
import os
import pathlib
import re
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


def child_instructions(cmd):
    """The instructions executed by `cmd` (all its threads), counted by callgrind."""
    p = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *cmd],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    return float(re.search(r"Collected : (\d+)", p.stderr).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="tube-fast")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--short", type=int, default=10)
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--callgrind", action="store_true", help="count instructions, not CPU time")
    args = ap.parse_args()
    measure, unit = (child_instructions, "instructions") if args.callgrind else (child_cpu, "s CPU")
    binary = os.environ.get("EBULLITION_BIN", str(REPO / "target" / "release" / "ebullition"))

    scene = eb.Scene.preset(args.preset)
    scene["run.output_interval"] = 10 * args.steps
    scene["run.snapshot_times"] = []
    scene["output.fields"] = []  # the CLI's final frame then holds no fluid field to compress
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="ebullition-overhead-"))
    path = tmp / "scene.toml"
    path.write_text(scene.to_toml())

    def cli(n):
        return measure([binary, "run", str(path), "--steps", str(n), "--threads", "1",
                          "--out", str(tmp / "out"), "--overwrite", "--force"])

    def py(n):
        code = (
            "import ebullition as eb;"
            f"s = eb.Scene.from_file({str(path)!r});"
            "sim = eb.Simulation(s, threads=1, force=True);"
            f"sim.step({n})"
        )
        return measure([sys.executable, "-c", code])

    short_cli = statistics.median(cli(args.short) for _ in range(3))
    short_py = statistics.median(py(args.short) for _ in range(3))
    print(f"{args.preset}, {args.steps} steps, 1 thread; start-up and build: "
          f"CLI {short_cli:.4g}, Python {short_py:.4g} {unit} (median of 3)")
    ratios = []
    for k in range(args.pairs):
        a = cli(args.steps) - short_cli
        b = py(args.steps) - short_py
        ratios.append(b / a)
        print(f"pair {k + 1}: CLI {a:.4g}, Python {b:.4g} {unit}, Python/CLI {b / a:.4f}")
    print(f"median Python/CLI over {args.pairs} pairs: {statistics.median(ratios):.4f} "
          f"(range {min(ratios):.4f}–{max(ratios):.4f})")


if __name__ == "__main__":
    main()
