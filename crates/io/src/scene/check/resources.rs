//! What a scene costs against what the machine can give: the memory bound of the build against
//! the least of the available memory, the cgroup's limit, the process's address-space limit and
//! the user's own cap, and the estimated time of one step.
//!
//! A scene over the memory limit is refused by `run` whatever `--force` says (the refusal
//! names the figure and the key that drives it): a run that cannot allocate its buffers dies
//! with an abort, not with a message.

use super::{Finding, Severity};
use crate::scene::Scene;
use ebullition_coupling::derived::{Derived, Memory};
use std::path::Path;

/// One limit on the memory a run may use.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// Where it comes from: `MemAvailable in /proc/meminfo`, `the cgroup's memory.max`, …
    pub source: String,
}

/// The least of: the memory available now (`MemAvailable`), the cgroup's limit (v2
/// `memory.max`, v1 `memory.limit_in_bytes`), the process's address-space limit (`Max address
/// space` in `/proc/self/limits`) and `max_memory` (`--max-memory`). `None` where none of them
/// can be read (not Linux, and no cap given).
pub fn memory_limit(max_memory: Option<u64>) -> Option<MemoryLimit> {
    let mut limits: Vec<MemoryLimit> = Vec::new();
    let mut add = |bytes: Option<u64>, source: &str| {
        if let Some(bytes) = bytes {
            limits.push(MemoryLimit {
                bytes,
                source: source.into(),
            });
        }
    };
    add(max_memory, "--max-memory");
    add(
        read_small("/proc/meminfo").and_then(|t| meminfo_available(&t)),
        "the memory available now (MemAvailable in /proc/meminfo)",
    );
    add(
        read_small("/sys/fs/cgroup/memory.max")
            .or_else(|| read_small("/sys/fs/cgroup/memory/memory.limit_in_bytes"))
            .and_then(|t| t.trim().parse::<u64>().ok()),
        "the cgroup's memory limit",
    );
    add(
        read_small("/proc/self/limits").and_then(|t| address_space_limit(&t)),
        "the process's address-space limit (ulimit -v)",
    );
    limits.into_iter().min_by_key(|l| l.bytes)
}

/// Reads a small system file (at most 64 KiB), `None` where it cannot be read.
fn read_small(path: &str) -> Option<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(Path::new(path))
        .ok()?
        .take(1 << 16)
        .read_to_string(&mut text)
        .ok()?;
    Some(text)
}

/// `MemAvailable` of `/proc/meminfo`, in bytes.
fn meminfo_available(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The soft `Max address space` of `/proc/self/limits`, in bytes (`None` when unlimited).
fn address_space_limit(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// The part of a build's memory that drives it, as (what, the scene key to change).
fn largest_part(m: &Memory) -> (&'static str, &'static str) {
    let lattice = m
        .populations_bytes
        .saturating_add(m.force_field_bytes)
        .saturating_add(m.moment_buffers_bytes)
        .saturating_add(m.links_bytes)
        .saturating_add(m.ibm_cells_bytes);
    let parts = [
        (lattice, "the lattice's cells", "lattice.spacing"),
        (m.ibm_markers_bytes, "the markers", "ibm.marker_spacing"),
        (m.grains_bytes, "the grains", "packing.count"),
        (
            m.psm_cover_bytes,
            "the grains' partially saturated cells",
            "lattice.spacing",
        ),
    ];
    let (_, what, key) = parts.into_iter().max_by_key(|p| p.0).expect("four parts");
    (what, key)
}

/// Bytes for people: `12.3 MB`, `4.29 GB`; `more than 18 EB (the count overflows)` for a bound
/// that saturated.
pub fn bytes_text(bytes: usize) -> String {
    if bytes == usize::MAX {
        return "more than 18 EB (the count overflows)".into();
    }
    let b = bytes as f64;
    let (v, unit) = [
        (1e18, "EB"),
        (1e15, "PB"),
        (1e12, "TB"),
        (1e9, "GB"),
        (1e6, "MB"),
        (1e3, "kB"),
    ]
    .into_iter()
    .find(|&(scale, _)| b >= scale)
    .map_or((b, "B"), |(scale, unit)| (b / scale, unit));
    format!("{v:.3} {unit}")
}

/// The memory `run`'s writers hold besides the simulation, counted from the scene: a fluid
/// frame's arrays (each value as f64, its stored copy at the frame's precision and the
/// compressed stream, at most as long), the snapshot's raster (4 bytes a pixel, at most one
/// pixel a cell or a 2000 × 2000 image) and the bubble rows that the plots are drawn from
/// (one per bubble and output row of the whole run). Saturating.
pub fn output_bytes(scene: &Scene) -> usize {
    use ebullition_coupling::scene::{FluidField, FramePrecision};
    let cells = scene
        .lattice_size()
        .map_or(0, |(nx, ny)| nx.saturating_mul(ny));
    let components: usize = scene
        .output
        .fields
        .iter()
        .map(|f| if *f == FluidField::Velocity { 3 } else { 1 })
        .sum();
    let stored = match scene.output.precision {
        FramePrecision::F64 => 8,
        FramePrecision::F32 => 4,
    };
    let frame = cells.saturating_mul(components.saturating_mul(8 + 2 * stored));
    let raster = 4 * cells.min(2000 * 2000);
    let rows = (scene.steps() / scene.run.output_interval.max(1)).saturating_add(1);
    let bubble_rows = usize::try_from(rows)
        .unwrap_or(usize::MAX)
        .saturating_mul(scene.bubble.len())
        .saturating_mul(std::mem::size_of::<crate::output::csv::BubbleRow>());
    frame.saturating_add(raster).saturating_add(bubble_rows)
}

/// The memory verdict: `memory-exceeds` (an error) when the build's bound plus the writers'
/// buffers (`outputs`, from [`output_bytes`]) is above `limit`, naming the figure, the limit
/// and where it comes from, and the key that drives the bound.
pub fn memory_finding(d: &Derived, outputs: usize, limit: Option<&MemoryLimit>) -> Option<Finding> {
    let bound = d.memory_bytes.saturating_add(outputs);
    let overflow = bound == usize::MAX;
    let over = limit.is_some_and(|l| bound as u64 > l.bytes);
    if !(overflow || over) {
        return None;
    }
    let (what, key) = largest_part(&d.memory);
    let against = limit.map_or_else(String::new, |l| {
        format!(
            ", more than {} ({})",
            bytes_text(usize::try_from(l.bytes).unwrap_or(usize::MAX)),
            l.source
        )
    });
    Some(Finding {
        severity: Severity::Error,
        code: "memory-exceeds",
        message: format!(
            "the build and the outputs need up to {} ({} of it the writers'){against}; most of \
             it is {what}: raise `{key}` (run refuses this scene even with --force)",
            bytes_text(bound),
            bytes_text(outputs)
        ),
    })
}

/// The longest estimated time of one step (s) that `check` accepts without `step-slow`.
pub const SLOW_STEP_S: f64 = 1.0;

/// `step-slow` (a warning) when one step is estimated above [`SLOW_STEP_S`]: Ctrl-C is served
/// between steps, and progress is reported per step.
pub fn step_time_finding(step_s: f64) -> Option<Finding> {
    (step_s > SLOW_STEP_S).then(|| Finding {
        severity: Severity::Warning,
        code: "step-slow",
        message: format!(
            "one step is estimated at {step_s:.3} s (above {SLOW_STEP_S} s): Ctrl-C and the \
             progress line wait for the step in progress; a coarser lattice, fewer markers or \
             fewer DEM substeps make it shorter"
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn system_limits_are_parsed() {
        let meminfo = "MemTotal:       24000000 kB\nMemAvailable:   20000000 kB\n";
        assert_eq!(meminfo_available(meminfo), Some(20_000_000 * 1024));
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max address space         4294967296           unlimited            bytes\n";
        assert_eq!(address_space_limit(limits), Some(4_294_967_296));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(address_space_limit(unlimited), None);
    }

    #[test]
    fn the_least_limit_wins_and_a_cap_counts() {
        let l = memory_limit(Some(1000)).expect("the cap is a limit");
        assert_eq!((l.bytes, l.source.as_str()), (1000, "--max-memory"));
    }

    #[test]
    fn bytes_read_as_people_write_them() {
        assert_eq!(bytes_text(11_421_852), "11.422 MB");
        assert_eq!(bytes_text(18_500_000_000), "18.500 GB");
        assert_eq!(bytes_text(512), "512.000 B");
        assert!(bytes_text(usize::MAX).contains("overflows"));
    }
}
