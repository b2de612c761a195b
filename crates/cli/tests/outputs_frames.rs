//! The binary frames `run` writes, decoded by `ebullition_io::output::vtk::decode` (which
//! shares no code with the writer) and compared with the simulation's own read-outs at the
//! frame's step, bit for bit in f64 and to f32 rounding in f32. Every `[output] fields` entry is
//! checked (density, velocity, pressure, the hydrostatic pressure, vorticity, solid fraction),
//! and so are the grains' motion and loads and the bonds' forces, damage and broken flags.

mod common;

use common::temp_dir;
use ebullition::run::{OutputFlags, RunOptions, command_with};
use ebullition_coupling::Simulation;
use ebullition_coupling::scene::{FluidField, FramePrecision, Scene};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// One decoded `DataArray`: its attributes and its values (f32 and Int64 widened to f64, both
/// exactly for the values written here).
struct Array {
    attrs: Vec<(String, String)>,
    values: Vec<f64>,
}

impl Array {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|a| a.0 == key).map(|a| a.1.as_str())
    }
}

/// The XML head and every array of a binary VTK file, by `ebullition_io`'s reader.
fn decode(bytes: &[u8]) -> (String, Vec<Array>) {
    let d = ebullition_io::output::vtk::decode(bytes).unwrap_or_else(|e| panic!("{e}"));
    let arrays = d
        .arrays
        .into_iter()
        .map(|a| Array {
            values: a.values.to_f64(),
            attrs: a.attributes,
        })
        .collect();
    (d.head, arrays)
}

fn named<'a>(arrays: &'a [Array], name: &str) -> &'a Array {
    arrays
        .iter()
        .find(|a| a.attr("Name") == Some(name))
        .unwrap_or_else(|| panic!("no array {name}"))
}

/// `got` holds `want` rounded to the precision, value for value.
fn same(got: &Array, want: &[f64], precision: FramePrecision) {
    let name = got.attr("Name").unwrap_or("points");
    assert_eq!(got.values.len(), want.len(), "{name}");
    for (k, (&g, &w)) in got.values.iter().zip(want).enumerate() {
        let w = match precision {
            FramePrecision::F64 => w,
            FramePrecision::F32 => f64::from(w as f32),
        };
        assert_eq!(g.to_bits(), w.to_bits(), "{name}[{k}]: {g} against {w}");
    }
}

fn xyz(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).flat_map(|(&a, &b)| [a, b, 0.0]).collect()
}

/// The small sand scene with every fluid field, its fluid step, and the simulation stepped to
/// `steps` in this process (bit-identical to the run's).
fn scene_and_state(root: &Path, steps: u64) -> (std::path::PathBuf, Scene, Simulation) {
    let path = common::small_sand(root, "frames", &[0]);
    let mut scene = ebullition_io::scene::read(&path).unwrap();
    scene.output.fields = vec![
        FluidField::Density,
        FluidField::Velocity,
        FluidField::Pressure,
        FluidField::PressureHydrostatic,
        FluidField::Vorticity,
        FluidField::SolidFraction,
    ];
    // Bonds weak enough that settling breaks some within the steps, so that the bond frame
    // holds broken and intact ones: at 1e-3 of their strength 9 of the 10 break by step 30,
    // and the grains still touch (the frame's contact counts are then not all zero).
    let bonds = scene.bonds.as_mut().expect("small sand has bonds");
    bonds.tensile_strength *= 1e-3;
    bonds.shear_strength *= 1e-3;
    std::fs::write(&path, ebullition_io::scene::to_toml(&scene)).unwrap();
    let scene = ebullition_io::scene::read(&path).unwrap();
    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.advance(steps, &AtomicBool::new(false), |_| {
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    (path, scene, sim)
}

#[test]
fn binary_frames_decode_to_the_simulations_fields_in_f64_and_f32() {
    let root = temp_dir("outputs-frames");
    let steps = 30;
    let (path, scene, sim) = scene_and_state(&root, steps);
    let f = sim.fluid_fields().unwrap();
    let (nx, ny, h) = (f.nx, f.ny, f.spacing);
    // Independent forms of the derived fields.
    let cs2 = (h / scene.dt()).powi(2) / 3.0;
    let rho_f = scene.fluid.density;
    let pressure: Vec<f64> = f.density.iter().map(|&r| (r - rho_f) * cs2).collect();
    let env = &scene.environment;
    let absolute: Vec<f64> = (0..nx * ny)
        .map(|k| {
            let y = ((k / nx) as f64 + 0.5) * h;
            pressure[k] + rho_f * env.gravity * (scene.domain.height - y) + env.surface_pressure
        })
        .collect();
    let at = |v: &[f64], i: usize, j: usize| v[i + nx * j];
    let mut vorticity = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let (i0, i1) = (i.saturating_sub(1), (i + 1).min(nx - 1));
            let (j0, j1) = (j.saturating_sub(1), (j + 1).min(ny - 1));
            vorticity[i + nx * j] = (at(&f.uy, i1, j) - at(&f.uy, i0, j)) / ((i1 - i0) as f64 * h)
                - (at(&f.ux, i, j1) - at(&f.ux, i, j0)) / ((j1 - j0) as f64 * h);
        }
    }
    let solid = sim.solid_fraction_field().unwrap();
    // The cover holds each grain's area at its hydraulic radius κR.
    let kappa = scene.ibm.hydraulic_radius_factor;
    let disks: f64 = sim
        .grain_records()
        .iter()
        .map(|g| std::f64::consts::PI * (kappa * g.radius).powi(2))
        .sum();
    let covered: f64 = solid.iter().sum::<f64>() * h * h;
    assert!(
        (covered - disks).abs() < 1e-9 * disks,
        "{covered} against {disks}"
    );
    assert!(solid.iter().all(|&s| (0.0..=1.0).contains(&s)));

    for precision in [FramePrecision::F64, FramePrecision::F32] {
        let out = root.join(format!("{precision:?}"));
        let opts = RunOptions {
            scene: Some(path.display().to_string()),
            out: Some(out.clone()),
            steps: Some(steps),
            threads: Some(1),
            ..RunOptions::default()
        };
        let flags = OutputFlags {
            precision: Some(precision),
            ..OutputFlags::default()
        };
        assert_eq!(command_with(&opts, &flags), 0);
        let file = |stem: &str, ext: &str| {
            std::fs::read(out.join(format!("{stem}_{steps:08}.{ext}"))).unwrap()
        };
        let (head, arrays) = decode(&file("fluid", "vti"));
        let float = match precision {
            FramePrecision::F64 => "Float64",
            FramePrecision::F32 => "Float32",
        };
        for (name, unit) in [
            ("density", "kg/m^3"),
            ("velocity", "m/s"),
            ("pressure", "Pa"),
            ("pressure_hydrostatic", "Pa"),
            ("vorticity", "1/s"),
            ("solid_fraction", "1"),
        ] {
            let a = named(&arrays, name);
            assert_eq!(a.attr("Units"), Some(unit), "{name}");
            assert_eq!(a.attr("type"), Some(float), "{name}");
        }
        assert!(
            head.contains(&format!("WholeExtent=\"0 {nx} 0 {ny} 0 0\"")),
            "{head}"
        );
        // The time, in Float64 whatever the precision.
        let time = named(&arrays, "TimeValue");
        assert_eq!(time.values, [sim.time_s()]);
        same(named(&arrays, "density"), &f.density, precision);
        same(named(&arrays, "velocity"), &xyz(&f.ux, &f.uy), precision);
        same(
            named(&arrays, "pressure"),
            &sim.dynamic_pressure(&f),
            precision,
        );
        same(named(&arrays, "solid_fraction"), &solid, precision);
        for (name, want) in [
            ("pressure", &pressure),
            ("pressure_hydrostatic", &absolute),
            ("vorticity", &vorticity),
        ] {
            let got = &named(&arrays, name).values;
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (g, w)) in got.iter().zip(want.iter()).enumerate() {
                assert!(
                    (g - w).abs() <= 1e-6 * scale,
                    "{name}[{k}]: {g} against {w}"
                );
            }
        }

        let (_, arrays) = decode(&file("grains", "vtp"));
        let d = sim.grain_dynamics();
        let col = |f: fn(&ebullition_coupling::readout::GrainDynamics) -> f64| -> Vec<f64> {
            d.iter().map(f).collect()
        };
        same(
            named(&arrays, "velocity"),
            &xyz(&col(|g| g.vx), &col(|g| g.vy)),
            precision,
        );
        same(named(&arrays, "spin"), &col(|g| g.omega), precision);
        same(
            named(&arrays, "force"),
            &xyz(&col(|g| g.fx), &col(|g| g.fy)),
            precision,
        );
        same(named(&arrays, "torque"), &col(|g| g.torque), precision);
        let contacts = named(&arrays, "contacts");
        assert_eq!(contacts.attr("type"), Some("Int64"));
        assert_eq!(contacts.values, col(|g| f64::from(g.contacts)));
        assert!(d.iter().any(|g| g.contacts > 0), "the bed touches");
        let radius: Vec<f64> = sim.grain_records().iter().map(|g| g.radius).collect();
        same(named(&arrays, "radius"), &radius, precision);

        let (head, arrays) = decode(&file("bonds", "vtp"));
        // Every bond, the broken ones flagged.
        let intact = sim.bond_records();
        assert!(
            head.contains(&format!("NumberOfLines=\"{}\"", intact.len())),
            "{head}"
        );
        assert!(!intact.is_empty());
        let broken = named(&arrays, "broken");
        assert_eq!(broken.attr("type"), Some("Int64"));
        assert_eq!(broken.values, bcol_broken(&intact));
        let broken_count = intact.iter().filter(|b| b.broken).count();
        eprintln!("{} bonds, {broken_count} broken", intact.len());
        assert!(
            (1..intact.len()).contains(&broken_count),
            "some bonds broken, some intact"
        );
        let bcol = |f: fn(&ebullition_coupling::readout::BondRecord) -> f64| -> Vec<f64> {
            intact.iter().map(f).collect()
        };
        same(
            named(&arrays, "normal_force"),
            &bcol(|b| b.normal_force),
            precision,
        );
        same(
            named(&arrays, "tangential_force"),
            &bcol(|b| b.tangential_force),
            precision,
        );
        same(named(&arrays, "damage"), &bcol(|b| b.damage), precision);
        assert!(intact.iter().all(|b| (0.0..=1.0).contains(&b.damage)));
        assert!(intact.iter().all(|b| !b.broken || b.damage == 1.0));

        let (_, arrays) = decode(&file("bubbles", "vtp"));
        let radius: Vec<f64> = sim.bubble_records().iter().map(|b| b.radius).collect();
        same(named(&arrays, "radius"), &radius, precision);
    }
    // f32 frames are about half the size of f64 ones.
    let size = |p: &str| {
        std::fs::metadata(root.join(p).join(format!("fluid_{steps:08}.vti")))
            .unwrap()
            .len()
    };
    assert!(size("F32") < size("F64"), "{} {}", size("F32"), size("F64"));
    let _ = std::fs::remove_dir_all(&root);
}

/// The `broken` flags of `bonds` as the frame's values (0 or 1).
fn bcol_broken(bonds: &[ebullition_coupling::readout::BondRecord]) -> Vec<f64> {
    bonds
        .iter()
        .map(|b| f64::from(u8::from(b.broken)))
        .collect()
}
