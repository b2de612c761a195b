//! Every fast preset's line in `ebullition scenes` carries its measured error against the
//! study's reference and how many times cheaper than the paper's parameters it is, as
//! `error X.X %` and `N× cheaper` (issue 9; the figures come from `ebullition study`,
//! docs/accuracy.md).

use ebullition_io::scene::{self, presets};
use std::process::Command;

/// The number between `error ` and ` %` (`error 18.4 %` → 18.4), if the text has one with
/// one decimal, as `X.X`.
fn error_figure(text: &str) -> Option<f64> {
    let start = text.find("error ")? + "error ".len();
    let rest = &text[start..];
    let end = rest.find(" %")?;
    let figure = &rest[..end];
    let (whole, decimals) = figure.split_once('.')?;
    (!whole.is_empty() && decimals.len() == 1).then_some(())?;
    figure.parse().ok()
}

/// The whole number before `× cheaper` (`20× cheaper` → 20), if the text has one.
fn cheaper_figure(text: &str) -> Option<f64> {
    let end = text.find("× cheaper")?;
    let digits: String = text[..end]
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits.parse().ok()
}

#[test]
fn the_figure_parsers_take_the_formats_and_refuse_others() {
    assert_eq!(error_figure("x: error 18.4 %, 20× cheaper"), Some(18.4));
    assert_eq!(cheaper_figure("x: error 18.4 %, 20× cheaper"), Some(20.0));
    assert_eq!(error_figure("error 18 %"), None, "one decimal");
    assert_eq!(error_figure("the fast variant"), None);
    assert_eq!(cheaper_figure("faster"), None);
}

#[test]
fn every_fast_preset_states_its_error_and_how_much_cheaper_it_is() {
    let listing = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .arg("scenes")
        .output()
        .expect("ebullition scenes runs");
    assert!(listing.status.success());
    let listing = String::from_utf8(listing.stdout).expect("UTF-8");
    let fast: Vec<_> = presets::PRESETS
        .iter()
        .filter(|p| p.name.ends_with("-fast"))
        .collect();
    assert_eq!(fast.len(), 3, "tube-fast, sand-fast, silt-fast");
    for p in fast {
        let s = scene::parse(p.toml, p.name).expect("the preset parses");
        let d = &s.description;
        let error =
            error_figure(d).unwrap_or_else(|| panic!("{}: no `error X.X %` in `{d}`", p.name));
        let cheaper =
            cheaper_figure(d).unwrap_or_else(|| panic!("{}: no `N× cheaper` in `{d}`", p.name));
        assert!(error.is_finite() && error >= 0.0, "{}: {error}", p.name);
        assert!(cheaper > 0.0, "{}: {cheaper}", p.name);
        let line = listing
            .lines()
            .find(|l| l.split_whitespace().next() == Some(p.name))
            .unwrap_or_else(|| panic!("{} is listed", p.name));
        assert!(line.contains(d.as_str()), "`scenes` shows `{d}`: {line}");
    }
}
