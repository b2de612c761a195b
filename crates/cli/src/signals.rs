//! SIGINT, SIGTERM and SIGHUP as a flag that `run` polls between steps, and the exit code that
//! tells which one came: 130, 143 and 129 (128 + the signal's number, as shells report it).
//!
//! Only the command line installs handlers (the libraries take a flag), once per process, on
//! the first call of [`install`]. The first signal sets the flag, and a thread says so on stderr
//! within a hundredth of a second: the run stops after its current step and writes its checkpoint. A second one, while the first is being served (a step that
//! does not finish, a checkpoint that does not get written), ends the process at once with the
//! same code.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Exit code after SIGINT (Ctrl-C).
pub const EXIT_SIGINT: i32 = 130;
/// Exit code after SIGTERM (`kill`, a batch system's time limit).
pub const EXIT_SIGTERM: i32 = 143;
/// Exit code after SIGHUP (the terminal went away).
pub const EXIT_SIGHUP: i32 = 129;

/// Set by the first signal; `run` polls it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// The number of the last signal that came (0: none).
static SIGNAL: AtomicUsize = AtomicUsize::new(0);
/// Whether the first signal has been acknowledged on stderr.
static ACKNOWLEDGED: AtomicBool = AtomicBool::new(false);
/// How often the acknowledging thread looks at the flag.
const ACKNOWLEDGE_POLL: std::time::Duration = std::time::Duration::from_millis(10);
/// Whether the handlers were installed (and the error if they could not be).
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// The signals served, with their exit codes.
#[cfg(unix)]
const SIGNALS: [(i32, i32); 3] = [
    (signal_hook::consts::SIGINT, EXIT_SIGINT),
    (signal_hook::consts::SIGTERM, EXIT_SIGTERM),
    (signal_hook::consts::SIGHUP, EXIT_SIGHUP),
];
/// The signals served, with their exit codes.
#[cfg(not(unix))]
const SIGNALS: [(i32, i32); 2] = [
    (signal_hook::consts::SIGINT, EXIT_SIGINT),
    (signal_hook::consts::SIGTERM, EXIT_SIGTERM),
];

/// Installs the handlers (once per process; later calls only clear the flag, so that a command
/// called again in the same process starts uninterrupted) and returns the flag to poll.
pub fn install() -> Result<&'static AtomicBool, String> {
    let installed = INSTALLED.get_or_init(|| {
        for (signal, code) in SIGNALS {
            // The shutdown goes first: it fires only when an earlier signal set the flag.
            signal_hook::flag::register_conditional_shutdown(signal, code, &INTERRUPTED)
                .and_then(|_| signal_hook::flag::register_usize(signal, &SIGNAL, signal as usize))
                .and_then(|_| signal_hook::flag::register(signal, &INTERRUPTED))
                .map_err(|e| format!("cannot install the handler of signal {signal}: {e}"))?;
        }
        std::thread::Builder::new()
            .name("signal-acknowledge".into())
            .spawn(acknowledge)
            .map_err(|e| format!("cannot start the thread that acknowledges signals: {e}"))?;
        Ok(())
    });
    installed.clone()?;
    INTERRUPTED.store(false, Ordering::SeqCst);
    SIGNAL.store(0, Ordering::SeqCst);
    ACKNOWLEDGED.store(false, Ordering::SeqCst);
    Ok(&INTERRUPTED)
}

/// Says on stderr, within [`ACKNOWLEDGE_POLL`] of the first signal, that it was seen: a step
/// may take long, and the run stops only after it.
fn acknowledge() {
    loop {
        std::thread::sleep(ACKNOWLEDGE_POLL);
        if INTERRUPTED.load(Ordering::SeqCst) && !ACKNOWLEDGED.swap(true, Ordering::SeqCst) {
            eprintln!(
                "\n{} received: stopping after the step in progress and writing the checkpoint \
                 (send it again to stop at once, without one)",
                name()
            );
        }
    }
}

/// The exit code for the signal that came: 130 (SIGINT, also when none is recorded), 143
/// (SIGTERM) or 129 (SIGHUP).
pub fn exit_code() -> i32 {
    let signal = SIGNAL.load(Ordering::SeqCst);
    SIGNALS
        .iter()
        .find(|(s, _)| *s as usize == signal)
        .map_or(EXIT_SIGINT, |&(_, code)| code)
}

/// The name of the signal that came, for messages (`SIGINT` when none is recorded).
pub fn name() -> &'static str {
    match exit_code() {
        EXIT_SIGTERM => "SIGTERM",
        EXIT_SIGHUP => "SIGHUP",
        _ => "SIGINT",
    }
}
