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
