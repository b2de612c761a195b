#!/usr/bin/env bash
# Times the 500 x 500 TRT f64 step (the `lbm/trt-f64` bench case) as a crate that depends on
# ebullition-lbm sees it, three ways, interleaved:
#
#   native     built with RUSTFLAGS="-C target-cpu=native" (what the repository's own
#              .cargo/config.toml gives its binaries);
#   dispatched a plain `cargo build --release` (no config, no RUSTFLAGS): the kernel picks its
#              x86-64-v3 code at run time;
#   baseline   the same binary with EBULLITION_CPU=baseline (what a plain build ran before the
#              run-time dispatch);
#   v3-build   (with V3_BUILD=1) built with RUSTFLAGS="-C target-cpu=x86-64-v3": what the
#              dispatched x86-64-v3 code can at best reach (the same instruction set, with FMA
#              contraction of the collision's `fma` helper, which the dispatched code leaves out
#              to give the baseline's bits).
#
# The crate is copied outside the repository first: the repository's .cargo/config.toml applies
# to every cargo invocation under it. The plain build's rustc command lines are checked for a
# target-cpu flag.
#
# Usage: examples/dependent/compare.sh [ROUNDS]   (default 3)
# Environment: THREADS (default 2, as the bench's quick mode), NX, NY (default 500), V3_BUILD,
#              KERNEL (trt-f64, the default; trt-f64-inplace or trt-f32-inplace: the in-place
#              kernel, the default of every scene, with f64 or f32 storage),
#              COMPARE_DIR (work directory, kept between runs; default a fresh temporary one).
set -euo pipefail

rounds=${1:-3}
threads=${THREADS:-2}
nx=${NX:-500}
ny=${NY:-500}
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=${COMPARE_DIR:-$(mktemp -d)}
mkdir -p "$work"
case "$work" in
"$repo" | "$repo"/*)
    echo "COMPARE_DIR must lie outside the repository ($repo)" >&2
    exit 2
    ;;
esac

# The copy, with the path to the crate made absolute and the repository's lock file (the same
# dependency versions).
rm -rf "$work/dependent"
mkdir -p "$work/dependent"
cp -r "$here/Cargo.toml" "$here/src" "$work/dependent/"
sed -i "s|path = \"../../crates/lbm\"|path = \"$repo/crates/lbm\"|" "$work/dependent/Cargo.toml"
cp "$repo/Cargo.lock" "$work/dependent/Cargo.lock"

cd "$work/dependent"
echo "building in $work/dependent" >&2
# Plain: no RUSTFLAGS of any kind. ebullition-lbm is rebuilt (its fingerprint removed) so that
# the verbose log shows its rustc command line.
rm -rf "$work/target-plain/release/.fingerprint/ebullition-lbm-"*
env -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS CARGO_TARGET_DIR="$work/target-plain" \
    cargo build --release -v >"$work/plain-build.log" 2>&1 || {
    cat "$work/plain-build.log" >&2
    exit 1
}
if ! grep -q -- "--crate-name ebullition_lbm" "$work/plain-build.log"; then
    echo "could not see the plain build's rustc command line (see $work/plain-build.log)" >&2
    exit 1
fi
if grep -- "--crate-name ebullition_lbm" "$work/plain-build.log" | grep -q "target-cpu\|target-feature"; then
    echo "the plain build passes a target-cpu or target-feature flag (see $work/plain-build.log)" >&2
    exit 1
fi
env -u CARGO_ENCODED_RUSTFLAGS RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR="$work/target-native" \
    cargo build --release --quiet

kinds=(native dispatched baseline)
if [ -n "${V3_BUILD:-}" ]; then
    env -u CARGO_ENCODED_RUSTFLAGS RUSTFLAGS="-C target-cpu=x86-64-v3" CARGO_TARGET_DIR="$work/target-v3" \
        cargo build --release --quiet
    kinds+=(v3-build)
fi

plain="$work/target-plain/release/lbm-dependent"
native="$work/target-native/release/lbm-dependent"
run() { # kind -> "wall-MLUPS cpu-MLUPS"
    local line cpu
    case "$1" in
    native) line=$("$native" "$nx" "$ny" "$threads") ;;
    dispatched) line=$(env -u EBULLITION_CPU "$plain" "$nx" "$ny" "$threads") ;;
    baseline) line=$(EBULLITION_CPU=baseline "$plain" "$nx" "$ny" "$threads") ;;
    v3-build) line=$("$work/target-v3/release/lbm-dependent" "$nx" "$ny" "$threads") ;;
    esac
    echo "$1: $line" >&2
    cpu=$(echo "$line" | sed -n 's/.*cpu_mlups=\([^ ]*\).*/\1/p')
    echo "${line##* mlups=} ${cpu:--}"
}

declare -A wall cpu
for ((r = 0; r < rounds; r++)); do
    # Interleaved, the order rotated from round to round.
    for ((k = 0; k < ${#kinds[@]}; k++)); do
        kind=${kinds[$(((r + k) % ${#kinds[@]}))]}
        read -r w c < <(run "$kind")
        wall[$kind]+="$w "
        cpu[$kind]+="$c "
    done
done

median() { tr ' ' '\n' | grep '^[0-9]' | sort -g | awk '{v[NR] = $1} END {if (NR == 0) print "-"; else print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {if (a == "-" || b == "-") print "-"; else printf "%.2f", a / b}'; }
table() { # title, name of the associative array
    local -n res=$2
    local nat m kind
    echo
    echo "$1"
    printf '%-11s %-48s %8s %8s\n' build "MLUPS per round (run order rotates)" median /native
    nat=$(echo "${res[native]}" | median)
    for kind in "${kinds[@]}"; do
        m=$(echo "${res[$kind]}" | median)
        printf '%-11s %-48s %8s %8s\n' "$kind" "${res[$kind]}" "$m" "$(ratio "$m" "$nat")"
    done
}
echo
echo "lbm/${KERNEL:-trt-f64} ${nx}x${ny}, $threads thread(s), $rounds rounds, $(lscpu | sed -n 's/^Model name: *//p')"
echo "level of the dispatched build: $("$plain" 8 8 1 1 | sed 's/.*level=\([^ ]*\).*/\1/')"
table "wall time (the bench's figure)" wall
table "CPU time of the process's threads (less sensitive to time-sharing)" cpu
