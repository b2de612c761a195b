#!/usr/bin/env bash
# The project's tests: the Rust workspace, then the Python package, installed with the README's
# `pip install` line into a fresh virtual environment, and its pytest suite (which compares the
# package against the command line's binary, built by the first step).
#
# EBULLITION_VENV names the virtual environment's folder (default target/python-venv; it is
# made anew each time).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
cargo build --release -p ebullition
venv="${EBULLITION_VENV:-target/python-venv}"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install ./crates/python
"$venv/bin/pip" install --quiet "pytest>=7" "matplotlib>=3.5"
EBULLITION_BIN="$PWD/target/release/ebullition" "$venv/bin/python" -m pytest crates/python/tests -q
