//! Reads a scene (a preset name or a scene file, `silt` by default), prints what `check`
//! derives from it and its findings, and writes the scene back as TOML: what a front end other
//! than the command line does with `ebullition-io`.
//!
//! ```sh
//! cargo run --release -p ebullition-io --example check_scene -- silt
//! ```

use ebullition_io::scene::{self, check};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "silt".into());
    let scene = scene::load(&name)?;
    let report = check::check(&scene, check::BUILT_IN_THROUGHPUT, "built-in figure");
    for key in [
        "tau",
        "nu_implied_m2_s",
        "mach",
        "dem_substeps",
        "memory_bytes",
    ] {
        if let Some(v) = report.derived.get(key) {
            println!("{key:16} {v}");
        }
    }
    for f in &report.findings {
        println!("{:?} {}: {}", f.severity, f.code, f.message);
    }
    let text = scene::to_toml(&scene);
    println!("as TOML: {} lines", text.lines().count());
    Ok(())
}
