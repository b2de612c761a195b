//! `run.json`: what ran, where, how and how far, beside the outputs. Written atomically when
//! the run starts (`"status": "running"`) and again when it ends, whatever the ending (done,
//! interrupted, diverged, failed), so a folder always says what made it.

use ebullition_io::output;
use ebullition_io::scene::check::Finding;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// The file's name in the output folder.
pub(super) const RUN_JSON: &str = "run.json";

/// The machine a run ran on.
#[derive(Clone, Debug, Serialize)]
struct Machine {
    /// `/etc/hostname`, when readable.
    hostname: Option<String>,
    /// `std::env::consts::OS` (`linux`, `macos`, …).
    os: &'static str,
    /// `std::env::consts::ARCH` (`x86_64`, `aarch64`, …).
    arch: &'static str,
    /// The logical cores the process may use.
    logical_cores: usize,
}

/// The content of `run.json` (its keys are documented in docs/run.md).
#[derive(Clone, Debug, Serialize)]
struct Content<'a> {
    version: &'static str,
    commit: &'static str,
    command_line: &'a [String],
    threads: usize,
    machine: &'a Machine,
    scene: &'a str,
    scene_fnv1a64: &'a str,
    resumed_from: Option<&'a str>,
    start_unix_s: f64,
    start_utc: &'a str,
    end_unix_s: Option<f64>,
    end_utc: Option<String>,
    wall_s: f64,
    first_step: u64,
    last_step: u64,
    steps_done: u64,
    time_reached_s: f64,
    status: &'a str,
    findings: &'a [Finding],
}

/// The record of one invocation of `run`, rewritten as it goes.
pub(super) struct Manifest {
    path: PathBuf,
    command_line: Vec<String>,
    threads: usize,
    machine: Machine,
    scene: String,
    scene_hash: String,
    resumed_from: Option<String>,
    started: Instant,
    start_unix_s: f64,
    start_utc: String,
    first_step: u64,
    findings: Vec<Finding>,
}

impl Manifest {
    /// The record of a run of the scene `name` (its TOML `scene_text`) into `dir` from
    /// `first_step`, with the `check` findings; call inside the run's thread pool (its thread
    /// count is recorded). Nothing is written yet.
    pub(super) fn new(
        dir: &Path,
        name: &str,
        scene_text: &str,
        resumed_from: Option<&Path>,
        first_step: u64,
        findings: &[Finding],
    ) -> Self {
        let start_unix_s = unix_now();
        Manifest {
            path: dir.join(RUN_JSON),
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
            threads: rayon::current_num_threads(),
            machine: Machine {
                hostname: std::fs::read_to_string("/etc/hostname")
                    .ok()
                    .map(|h| h.trim().to_string())
                    .filter(|h| !h.is_empty()),
                os: std::env::consts::OS,
                arch: std::env::consts::ARCH,
                logical_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            },
            scene: name.to_string(),
            scene_hash: format!("{:016x}", fnv1a(scene_text.as_bytes())),
            resumed_from: resumed_from.map(|p| p.display().to_string()),
            started: Instant::now(),
            start_unix_s,
            start_utc: rfc3339(start_unix_s),
            first_step,
            findings: findings.to_vec(),
        }
    }

    /// Writes `run.json` as of now: the run at `last_step` and `time_s` (s), with `status`
    /// (`running` at the start, then `done`, `interrupted by SIGINT`, `diverged: …`,
    /// `failed: …`); every status but `running` gets the end time. The error names the file.
    pub(super) fn write(&self, status: &str, last_step: u64, time_s: f64) -> Result<(), String> {
        let ended = status != "running";
        let end_unix_s = ended.then(unix_now);
        let content = Content {
            version: env!("CARGO_PKG_VERSION"),
            commit: option_env!("EBULLITION_COMMIT").unwrap_or("unknown"),
            command_line: &self.command_line,
            threads: self.threads,
            machine: &self.machine,
            scene: &self.scene,
            scene_fnv1a64: &self.scene_hash,
            resumed_from: self.resumed_from.as_deref(),
            start_unix_s: self.start_unix_s,
            start_utc: &self.start_utc,
            end_unix_s,
            end_utc: end_unix_s.map(rfc3339),
            wall_s: self.started.elapsed().as_secs_f64(),
            first_step: self.first_step,
            last_step,
            steps_done: last_step.saturating_sub(self.first_step),
            time_reached_s: time_s,
            status,
            findings: &self.findings,
        };
        let mut text = serde_json::to_string_pretty(&content).expect("plain data serialises");
        text.push('\n');
        output::write_atomically(&self.path, text.as_bytes())
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}

/// Seconds since the UNIX epoch, now (0 if the clock is before it).
fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// FNV-1a, 64 bit (as the checkpoint's checksum).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// `unix_s` (seconds since the epoch) as RFC 3339 UTC with milliseconds,
/// `2026-04-30T22:06:02.125Z` (the proleptic Gregorian calendar; days from the epoch to a civil
/// date as in H. Hinnant's `civil_from_days`).
pub(super) fn rfc3339(unix_s: f64) -> String {
    let millis_total = (unix_s * 1000.0).floor() as i64;
    let (secs, millis) = (millis_total.div_euclid(1000), millis_total.rem_euclid(1000));
    let (days, sod) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{millis:03}Z",
        sod / 3600,
        sod % 3600 / 60,
        sod % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_dates_match_known_instants() {
        assert_eq!(rfc3339(0.0), "1970-01-01T00:00:00.000Z");
        assert_eq!(rfc3339(951_782_400.0), "2000-02-29T00:00:00.000Z");
        assert_eq!(rfc3339(1_000_000_000.5), "2001-09-09T01:46:40.500Z");
        assert_eq!(rfc3339(1_709_251_199.999), "2024-02-29T23:59:59.999Z");
        assert_eq!(rfc3339(4_107_542_400.0), "2100-03-01T00:00:00.000Z");
        assert_eq!(rfc3339(-1.0), "1969-12-31T23:59:59.000Z");
    }

    #[test]
    fn fnv1a_is_the_reference_hash() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
