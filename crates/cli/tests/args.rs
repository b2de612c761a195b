//! Strict arguments: `--threads` from 1 to 4 × the cores, `--until` and `--steps` positive and
//! finite, and `--case` prefixes that match something; everything else exits 2 with a message
//! naming the flag, before any work is done.

mod common;

use common::binary;
use ebullition::run::{RunOptions, command};

fn run(args: &[&str]) -> (i32, String) {
    let mut all = vec!["run", "tube-fast"];
    all.extend_from_slice(args);
    binary(&all)
}

#[test]
fn thread_counts_outside_one_to_four_times_the_cores_exit_2() {
    let too_many = (4 * ebullition::args::cores() + 1).to_string();
    for n in ["0", too_many.as_str(), "100000"] {
        let (code, err) = run(&["--threads", n, "--steps", "1"]);
        assert_eq!(code, 2, "--threads {n}: {err}");
        assert!(err.contains(&format!("--threads {n}")), "{err}");
        let (code, err) = binary(&["study", "tube", "--quick", "--threads", n]);
        assert_eq!(code, 2, "study --threads {n}: {err}");
        assert!(err.contains("--threads"), "{err}");
    }
    assert!(ebullition::args::threads(Some(4 * ebullition::args::cores())).is_ok());
    assert!(ebullition::args::threads(Some(1)).is_ok());
    assert!(ebullition::args::threads(None).is_ok());
}

#[test]
fn until_and_steps_must_be_positive_and_finite() {
    for t in ["-5", "NaN", "0", "inf", "-inf", "0.0"] {
        let (code, err) = run(&[&format!("--until={t}")]);
        assert_eq!(code, 2, "--until {t}: {err}");
        assert!(err.contains("--until"), "--until {t}: {err}");
    }
    for n in ["0", "-5"] {
        let (code, err) = run(&[&format!("--steps={n}")]);
        assert_eq!(code, 2, "--steps {n}: {err}");
        assert!(err.contains("--steps"), "--steps {n}: {err}");
    }
    // The library refuses the same (no folder is made: the refusal comes first).
    let out = std::env::temp_dir().join(format!("ebullition-cli-never-{}", std::process::id()));
    for opts in [
        RunOptions {
            until: Some(f64::NAN),
            ..RunOptions::default()
        },
        RunOptions {
            until: Some(-5.0),
            ..RunOptions::default()
        },
        RunOptions {
            steps: Some(0),
            ..RunOptions::default()
        },
        RunOptions {
            threads: Some(0),
            ..RunOptions::default()
        },
    ] {
        let opts = RunOptions {
            scene: Some("tube-fast".into()),
            out: Some(out.clone()),
            ..opts
        };
        assert_eq!(command(&opts), 2, "{opts:?}");
    }
    assert!(!out.exists());
}

#[test]
fn case_prefixes_that_match_nothing_exit_2_and_list_the_known_ones() {
    let (code, err) = binary(&["validate", "--quick", "--case", "nosuch"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("nosuch") && err.contains("lbm/") && err.contains("dem/"),
        "{err}"
    );
    // One good prefix does not hide a mistyped one.
    let (code, err) = binary(&["validate", "--quick", "--case", "lbm/", "--case", "nosuch"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = binary(&["bench", "--quick", "--case", "nosuch"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("nosuch") && err.contains("lbm/"), "{err}");
}
