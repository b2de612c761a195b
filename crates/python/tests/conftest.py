"""Fixtures of the Python package's tests: the command-line binary they compare against, a
small fast scene, and a reader of the binary ParaView frames written independently of the
package (from the VTK file format's description), so that a spot check does not read the frames
with the code under test."""

import base64  # noqa: F401  (kept for readers who extend the frame reader to inline data)
import csv
import os
import pathlib
import re
import subprocess
import zlib

import numpy as np
import pytest

import ebullition as eb

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """The `ebullition` binary: $EBULLITION_BIN, or the workspace's release build."""
    path = pathlib.Path(os.environ.get("EBULLITION_BIN", REPO / "target" / "release" / "ebullition"))
    if not path.exists():
        pytest.fail(f"no ebullition binary at {path}: run `cargo build --release -p ebullition` first")
    return path


def run_cli(cli, *args, check=True):
    """Runs the binary with `args`; returns the completed process (text output)."""
    p = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"ebullition {' '.join(map(str, args))} exited {p.returncode}:\n{p.stderr}")
    return p


def tube_scene(interval=10):
    """tube-fast with a row every `interval` steps and no snapshots: 150 × 300 cells."""
    s = eb.Scene.preset("tube-fast")
    s["run.output_interval"] = interval
    s["run.snapshot_times"] = []
    return s


def read_csv(path):
    """The rows of a CSV file as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_frame(path):
    """The named arrays of a binary frame (appended raw data, vtkZLibDataCompressor blocks,
    UInt64 headers) as numpy arrays of shape (tuples, components), and their XML attributes."""
    data = pathlib.Path(path).read_bytes()
    marker = b'<AppendedData encoding="raw">'
    start = data.index(marker)
    head = data[:start].decode()
    body = data[data.index(b"_", start + len(marker)) + 1 :]
    arrays = {}
    for tag in re.findall(r"<DataArray ([^>]*)>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', tag))
        offset = int(attrs["offset"])
        nblocks, _, _ = np.frombuffer(body, "<u8", 3, offset)
        sizes = np.frombuffer(body, "<u8", int(nblocks), offset + 24)
        at = offset + 24 + 8 * int(nblocks)
        raw = b""
        for size in sizes:
            raw += zlib.decompress(body[at : at + int(size)])
            at += int(size)
        dtype = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8"}[attrs["type"]]
        values = np.frombuffer(raw, dtype)
        comps = int(attrs.get("NumberOfComponents", "1"))
        arrays[attrs.get("Name", "")] = (values.reshape(-1, comps), attrs)
    return arrays
