//! `ebullition stability --quick`: the map runs, writes its four files and prints its JSON.

use std::process::Command;

#[test]
fn the_quick_map_writes_its_files_and_json() {
    let out = std::env::temp_dir().join(format!("ebullition-stability-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_ebullition"))
        .args(["stability", "--quick", "--json", "--threads", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let points = json["points"].as_array().unwrap();
    // Three values on each of the 4 operator, 3 density and 2 contact rows, two on each of the
    // 3 rows at fixed viscosity.
    assert_eq!(points.len(), 33);
    for p in points {
        let verdict = p["verdict"].as_str().unwrap();
        assert!(
            ["stable", "bonds-lost", "diverged", "refused"].contains(&verdict),
            "{p}"
        );
        // A point that did not run says why.
        assert_eq!(
            p["cause"].is_null(),
            matches!(verdict, "stable" | "bonds-lost"),
            "{p}"
        );
    }
    // The partially saturated cells refuse grains lighter than 1.2 ρ_f: a verdict, not an error.
    assert!(points.iter().any(|p| p["row"] == "grains-psm"
        && p["value"].as_f64() == Some(0.001)
        && p["verdict"] == "refused"));
    assert_eq!(json["limits"].as_array().unwrap().len(), 12);
    for f in [
        "stability.csv",
        "stability.md",
        "stability.json",
        "stability.png",
    ] {
        let len = std::fs::metadata(out.join(f)).map_or(0, |m| m.len());
        assert!(len > 100, "{f}: {len} bytes");
    }
    let csv = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    assert_eq!(csv.lines().count(), 34);
    let _ = std::fs::remove_dir_all(&out);
}
