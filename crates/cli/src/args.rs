//! The checks of numeric arguments that clap's types do not make: thread counts within what
//! the machine can serve, and step counts and times that are positive and finite. Each error
//! names the flag; the commands refuse with exit code 2.

/// The most worker threads per logical core that `--threads` accepts.
pub const THREADS_PER_CORE: usize = 4;

/// The logical cores of this machine (1 when they cannot be told).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The most threads `--threads` accepts: [`THREADS_PER_CORE`] × the logical cores.
pub fn max_threads() -> usize {
    THREADS_PER_CORE.saturating_mul(cores())
}

/// `--threads N`: at least 1 and at most [`max_threads`] (`None`, all cores, passes).
pub fn threads(n: Option<usize>) -> Result<(), String> {
    match n {
        Some(n) if n == 0 || n > max_threads() => Err(format!(
            "--threads {n}: give at least 1 and at most {} ({THREADS_PER_CORE} × the {} logical \
             cores of this machine); leave it out to use all cores",
            max_threads(),
            cores()
        )),
        _ => Ok(()),
    }
}

/// `--until SECONDS`: a positive, finite time.
pub fn until(t: Option<f64>) -> Result<(), String> {
    match t {
        Some(t) if !(t.is_finite() && t > 0.0) => Err(format!(
            "--until {t}: give a positive, finite simulated time in seconds"
        )),
        _ => Ok(()),
    }
}

/// `--steps N`: at least 1.
pub fn steps(n: Option<u64>) -> Result<(), String> {
    match n {
        Some(0) => Err("--steps 0: give a number of steps of at least 1".to_string()),
        _ => Ok(()),
    }
}

/// `--checkpoint-every N`: at least 1.
pub fn checkpoint_every(n: Option<u64>) -> Result<(), String> {
    match n {
        Some(0) => Err("--checkpoint-every 0: give a number of steps of at least 1".to_string()),
        _ => Ok(()),
    }
}

/// A folder name made from a scene's `name`: only `[A-Za-z0-9._-]` are kept (every other
/// character, path separators included, becomes `-`), a name of dots only (`.`, `..`) or an
/// empty one becomes `scene`, and a leading `.` becomes `-`, so the result is one plain
/// component of the working folder: never absolute, never the folder or its parent, never
/// hidden.
///
/// ```
/// use ebullition::args::folder_name;
/// assert_eq!(folder_name("../../x"), "-.-..-x");
/// assert_eq!(folder_name("/etc"), "-etc");
/// assert_eq!(folder_name(""), "scene");
/// assert_eq!(folder_name(".."), "scene");
/// assert_eq!(folder_name("sand-fast"), "sand-fast");
/// ```
pub fn folder_name(name: &str) -> String {
    let kept: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '-'
            }
        })
        .collect();
    if kept.chars().all(|c| c == '.') {
        return "scene".to_string();
    }
    match kept.strip_prefix('.') {
        Some(rest) => format!("-{rest}"),
        None => kept,
    }
}

/// `--max-memory BYTES`: a positive byte count, plain or with a suffix K, M, G, T (powers of
/// 1024; `KiB`, `MB`, … read the same).
///
/// ```
/// use ebullition::args::bytes;
/// assert_eq!(bytes("4G"), Ok(4 << 30));
/// assert_eq!(bytes("1500"), Ok(1500));
/// assert!(bytes("0").is_err() && bytes("-1G").is_err() && bytes("lots").is_err());
/// ```
pub fn bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let digits = t.trim_end_matches(|c: char| c.is_ascii_alphabetic());
    let suffix = t[digits.len()..].to_ascii_uppercase();
    let scale: u64 = match suffix.trim_end_matches("IB").trim_end_matches('B') {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(format!("{text}: give bytes, or a number with K, M, G or T")),
    };
    let n: u64 = digits
        .trim()
        .parse()
        .map_err(|_| format!("{text}: give a positive whole number of bytes, e.g. 4G"))?;
    match n.checked_mul(scale) {
        Some(b) if b > 0 => Ok(b),
        _ => Err(format!(
            "{text}: give a positive number of bytes below 16 EiB"
        )),
    }
}
