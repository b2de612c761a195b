//! The binary VTK frames decoded by `vtk::decode`, which shares no code with the writer: the XML
//! head is parsed, each array's compression header (blocks, block size, last block size,
//! compressed sizes) is read at its offset in the appended data, each block is inflated, and the
//! values are compared with what was written, bit for bit in f64 and to f32 rounding in f32.
//!
//! File sizes of a developed 500² frame (text, binary f64, binary f32):
//! `cargo test --release -p ebullition-io --test vtk -- --ignored --nocapture sand_fast`
//! (sand-fast after 1 000 steps; asserts the targets of issue 20). With `EBULLITION_VTK_DIR`
//! set, `sample_files_for_vtk_reader` writes sample frames there for
//! `python crates/io/tests/vtk_reader_check.py DIR` (VTK's own readers; `pip install vtk`).

use ebullition_io::output::vtk::{
    self, BLOCK_SIZE, DecodedArray as Array, DecodedValues as Values, Encoding, FluidFrame,
    Precision, VtkOptions,
};
use ebullition_io::output::{Bond, Bubble, Grain, Region};

/// The little-endian u64 at `at` of `data`.
fn u64_at(data: &[u8], at: usize) -> usize {
    u64::from_le_bytes(data[at..at + 8].try_into().unwrap()) as usize
}

/// The typed values of a decoded array, or a panic naming it.
trait Typed {
    fn f64s(&self) -> &[f64];
    fn f32s(&self) -> &[f32];
    fn i64s(&self) -> &[i64];
}

impl Typed for Array {
    fn f64s(&self) -> &[f64] {
        match &self.values {
            Values::F64(v) => v,
            other => panic!("{} is not Float64: {other:?}", self.name()),
        }
    }
    fn f32s(&self) -> &[f32] {
        match &self.values {
            Values::F32(v) => v,
            other => panic!("{} is not Float32: {other:?}", self.name()),
        }
    }
    fn i64s(&self) -> &[i64] {
        match &self.values {
            Values::I64(v) => v,
            other => panic!("{} is not Int64: {other:?}", self.name()),
        }
    }
}

/// The XML head and every array of a binary file, by the library's reader (which checks the
/// compression headers, the block sizes and the value counts), and the file's closing tags.
fn decode(bytes: &[u8]) -> (String, Vec<Array>) {
    assert!(bytes.ends_with(b"</AppendedData>\n</VTKFile>\n"));
    let d = vtk::decode(bytes).unwrap_or_else(|e| panic!("{e}"));
    (d.head, d.arrays)
}

fn named<'a>(arrays: &'a [Array], name: &str) -> &'a Array {
    arrays
        .iter()
        .find(|a| a.name() == name)
        .unwrap_or_else(|| panic!("no array {name}"))
}

/// A smooth but nontrivial developed-looking field: a few vortices and a shear layer over a
/// slightly compressed density, with the rounding noise a solver leaves.
fn synthetic(nx: usize, ny: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut ux, mut uy, mut rho) = (vec![0.0; nx * ny], vec![0.0; nx * ny], vec![0.0; nx * ny]);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = ((i as f64 + 0.5) / nx as f64, (j as f64 + 0.5) / ny as f64);
            let k = i + nx * j;
            let tau = std::f64::consts::TAU;
            ux[k] = 0.3 * (tau * x).sin() * (tau * 2.0 * y).cos()
                + 0.05 * ((y - 0.5) * 20.0).tanh()
                + 1e-3 * (37.0 * x * y).sin();
            uy[k] = -0.15 * (tau * x).cos() * (tau * 2.0 * y).sin() + 2e-4 * (53.0 * x).cos();
            rho[k] = 1000.0 * (1.0 + 1e-4 * (tau * 3.0 * x).cos() * (tau * y).sin())
                + 1e-3 * (x * 101.0 + y * 7.0).sin();
        }
    }
    (ux, uy, rho)
}

fn check_fluid(nx: usize, ny: usize, precision: Precision) {
    let (ux, mut uy, rho) = synthetic(nx, ny);
    // Values that a text round trip or a careless cast would alter.
    uy[0] = -0.0;
    uy[1] = 5e-324;
    uy[2] = 1.0 + f64::EPSILON;
    uy[3] = -1.234_567_890_123_456_7e-300;
    let p: Vec<f64> = rho.iter().map(|r| (r - 1000.0) * 18.5e3 / 1000.0).collect();
    let frame = FluidFrame {
        nx,
        ny,
        h: 2e-4,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: Some(&p),
    };
    let t = 0.026667;
    let bytes = vtk::fluid_vti_with(&frame, &VtkOptions::binary(precision).at(t));
    let (head, arrays) = decode(&bytes);
    assert!(head.contains(&format!("WholeExtent=\"0 {nx} 0 {ny} 0 0\"")));
    assert!(head.contains("Spacing=\"0.0002 0.0002 0.0002\""));
    let time = named(&arrays, "TimeValue");
    assert_eq!(time.f64s(), [t], "the time stays Float64");
    assert_eq!(time.attr("Units"), Some("s"));
    let velocity: Vec<f64> = (0..nx * ny).flat_map(|k| [ux[k], uy[k], 0.0]).collect();
    let expected = [
        ("velocity", "m/s", &velocity),
        ("density", "kg/m^3", &rho),
        ("pressure", "Pa", &p),
    ];
    for (name, unit, values) in expected {
        let array = named(&arrays, name);
        assert_eq!(array.attr("Units"), Some(unit));
        match precision {
            Precision::F64 => {
                let got = array.f64s();
                assert_eq!(got.len(), values.len());
                for (g, w) in got.iter().zip(values.iter()) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{name}");
                }
            }
            Precision::F32 => {
                let got = array.f32s();
                assert_eq!(got.len(), values.len());
                for (g, w) in got.iter().zip(values.iter()) {
                    assert_eq!(g.to_bits(), (*w as f32).to_bits(), "{name}");
                    // Round to nearest: half an ulp, or half the smallest subnormal.
                    let bound = (w.abs() * 2f64.powi(-24)).max(2f64.powi(-150));
                    assert!((*g as f64 - w).abs() <= bound, "{name}");
                }
            }
        }
    }
}

#[test]
fn binary_fluid_frames_decode_to_the_written_values() {
    // 130 × 70: the arrays end in a partial block; 128 × 64 f64: in full blocks (last = 0).
    for (nx, ny) in [(130, 70), (128, 64), (2, 2)] {
        check_fluid(nx, ny, Precision::F64);
        check_fluid(nx, ny, Precision::F32);
    }
    // The last-block word is 0 exactly when the array fills its blocks.
    let (ux, uy, rho) = synthetic(128, 64);
    let frame = FluidFrame {
        nx: 128,
        ny: 64,
        h: 1.0,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: None,
    };
    let bytes = vtk::fluid_vti_with(&frame, &VtkOptions::binary(Precision::F64));
    let (head, arrays) = decode(&bytes);
    assert!(!head.contains("TimeValue"), "no time unless given");
    assert_eq!(arrays.len(), 2);
    let data_start = bytes.windows(2).position(|w| w == b"\n_").unwrap() + 2;
    let density_offset: usize = named(&arrays, "density")
        .attr("offset")
        .unwrap()
        .parse()
        .unwrap();
    let header = |k: usize| u64_at(&bytes[data_start..], density_offset + 8 * k);
    assert_eq!((header(0), header(1), header(2)), (2, BLOCK_SIZE, 0));
}

fn bodies() -> (Vec<Grain>, Vec<Bubble>, Vec<Bond>) {
    let grains: Vec<Grain> = (0..5000)
        .map(|k| Grain {
            x: 1e-3 * (k as f64).sqrt(),
            y: 0.1 / (1.0 + k as f64),
            radius: 1.5e-3 + 1e-3 * ((k * 7919) % 1000) as f64 / 1000.0,
            region: if k % 3 == 0 {
                Region::Lower
            } else {
                Region::Upper
            },
        })
        .collect();
    let bubbles = vec![
        Bubble {
            id: 0,
            x: 0.025,
            y: 0.01,
            radius: 4e-3,
        },
        Bubble {
            id: 9,
            x: 0.075,
            y: 0.0123456789,
            radius: 4.1e-3,
        },
    ];
    let bonds = (0..3)
        .map(|k| Bond {
            a: [grains[k].x, grains[k].y],
            b: [grains[k + 1].x, grains[k + 1].y],
        })
        .collect();
    (grains, bubbles, bonds)
}

/// Compares decoded floats with the f64 values written, at `precision`.
fn same(array: &Array, want: &[f64], precision: Precision) {
    match precision {
        Precision::F64 => {
            let bits: Vec<u64> = array.f64s().iter().map(|v| v.to_bits()).collect();
            assert_eq!(bits, want.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        }
        Precision::F32 => {
            let bits: Vec<u32> = array.f32s().iter().map(|v| v.to_bits()).collect();
            assert_eq!(
                bits,
                want.iter()
                    .map(|&v| (v as f32).to_bits())
                    .collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn binary_poly_data_decodes_to_the_written_bodies() {
    let (grains, bubbles, bonds) = bodies();
    for precision in [Precision::F64, Precision::F32] {
        let options = VtkOptions::binary(precision).at(1.5);
        let (head, arrays) = decode(&vtk::grains_vtp_with(&grains, &options));
        assert!(head.contains("NumberOfPoints=\"5000\" NumberOfVerts=\"5000\""));
        assert_eq!(named(&arrays, "TimeValue").f64s(), [1.5]);
        let radius: Vec<f64> = grains.iter().map(|g| g.radius).collect();
        same(named(&arrays, "radius"), &radius, precision);
        assert_eq!(named(&arrays, "radius").attr("Units"), Some("m"));
        let region: Vec<i64> = grains
            .iter()
            .map(|g| (g.region == Region::Upper) as i64)
            .collect();
        assert_eq!(named(&arrays, "region").i64s(), region);
        assert_eq!(
            named(&arrays, "index").i64s(),
            (0..5000).collect::<Vec<i64>>()
        );
        let points = arrays.iter().find(|a| a.attr("Name").is_none()).unwrap();
        let coords: Vec<f64> = grains.iter().flat_map(|g| [g.x, g.y, 0.0]).collect();
        same(points, &coords, precision);
        assert_eq!(
            named(&arrays, "offsets").i64s(),
            (1..=5000).collect::<Vec<i64>>()
        );

        let (_, arrays) = decode(&vtk::bubbles_vtp_with(&bubbles, &options));
        assert_eq!(named(&arrays, "id").i64s(), [0, 9]);
        same(named(&arrays, "radius"), &[4e-3, 4.1e-3], precision);

        let (head, arrays) = decode(&vtk::bonds_vtp_with(&bonds, &options));
        assert!(head.contains("NumberOfPoints=\"6\"") && head.contains("NumberOfLines=\"3\""));
        assert_eq!(named(&arrays, "connectivity").i64s(), [0, 1, 2, 3, 4, 5]);
        assert_eq!(named(&arrays, "offsets").i64s(), [2, 4, 6]);

        // No bodies: every array is a header of zero blocks.
        let (_, arrays) = decode(&vtk::grains_vtp_with(&[], &options));
        assert_eq!(arrays.len(), 7);
        assert!(
            arrays
                .iter()
                .filter(|a| a.name() != "TimeValue")
                .all(|a| match &a.values {
                    Values::F64(v) => v.is_empty(),
                    Values::F32(v) => v.is_empty(),
                    Values::I64(v) => v.is_empty(),
                })
        );
    }
}

#[test]
fn ascii_options_write_f32_and_the_time_as_text() {
    let (ux, uy, rho) = synthetic(4, 3);
    let frame = FluidFrame {
        nx: 4,
        ny: 3,
        h: 1e-3,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: None,
    };
    let options = VtkOptions {
        encoding: Encoding::Ascii,
        precision: Precision::F32,
        time: Some(0.5),
    };
    let text = String::from_utf8(vtk::fluid_vti_with(&frame, &options)).unwrap();
    assert!(!text.contains("compressor"));
    let time = text.split("Name=\"TimeValue\"").nth(1).unwrap();
    assert_eq!(
        time.split('>').nth(1).unwrap().split_whitespace().next(),
        Some("0.5")
    );
    let density = text.split("Name=\"density\"").nth(1).unwrap();
    assert!(density.starts_with(" NumberOfTuples=\"12\" Units=\"kg/m^3\" format=\"ascii\">"));
    let values: Vec<f32> = density
        .split('>')
        .nth(1)
        .unwrap()
        .split('<')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(values, rho.iter().map(|&r| r as f32).collect::<Vec<_>>());
    // The option-less writer is the default options: ASCII f64 without a time.
    assert_eq!(
        vtk::fluid_vti(&frame).into_bytes(),
        vtk::fluid_vti_with(&frame, &VtkOptions::default())
    );
}

/// Text, binary f64 and binary f32 sizes of a frame, printed, in bytes.
fn sizes(frame: &FluidFrame<'_>, what: &str) -> [usize; 3] {
    let text = vtk::fluid_vti(frame).len();
    let f64 = vtk::fluid_vti_with(frame, &VtkOptions::binary(Precision::F64)).len();
    let f32 = vtk::fluid_vti_with(frame, &VtkOptions::binary(Precision::F32)).len();
    println!(
        "{what}: text {:.2} MB, binary f64 {:.2} MB ({:.2}x smaller), binary f32 {:.2} MB ({:.2}x smaller)",
        text as f64 / 1e6,
        f64 as f64 / 1e6,
        text as f64 / f64 as f64,
        f32 as f64 / 1e6,
        text as f64 / f32 as f64
    );
    [text, f64, f32]
}

#[test]
fn synthetic_500_squared_frame_sizes() {
    let (ux, uy, rho) = synthetic(500, 500);
    let frame = FluidFrame {
        nx: 500,
        ny: 500,
        h: 2e-4,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: None,
    };
    let [text, f64, f32] = sizes(&frame, "synthetic 500x500");
    // Compression of doubles depends on the data: only the order is asserted here.
    assert!(f32 < f64 && f64 < text);
}

#[test]
#[ignore = "runs sand-fast for 1 000 steps (about a minute in release)"]
fn sand_fast_after_1000_steps_meets_the_size_targets() {
    let scene = ebullition_io::scene::load("sand-fast").unwrap();
    let mut sim = ebullition_coupling::Simulation::from_scene(&scene).unwrap();
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    let fields = sim.fluid_fields().unwrap();
    let frame = FluidFrame::of(&fields);
    assert_eq!((frame.nx, frame.ny), (500, 500));
    let [text, f64, f32] = sizes(&frame, "sand-fast after 1000 steps");
    assert!(text as f64 / f64 as f64 >= 2.5, "f64 {f64} vs text {text}");
    assert!(f64 <= 6_000_000, "f64 {f64} bytes");
    assert!(text as f64 / f32 as f64 >= 5.0, "f32 {f32} vs text {text}");
    // And the developed field decodes to the values written.
    let bytes = vtk::fluid_vti_with(&frame, &VtkOptions::binary(Precision::F64).at(sim.time_s()));
    let (_, arrays) = decode(&bytes);
    same(named(&arrays, "density"), &fields.density, Precision::F64);
    if let Ok(dir) = std::env::var("EBULLITION_VTK_DIR") {
        std::fs::write(std::path::Path::new(&dir).join("sand_fast_f64.vti"), &bytes).unwrap();
    }
}

#[test]
fn sample_files_for_vtk_reader() {
    let Ok(dir) = std::env::var("EBULLITION_VTK_DIR") else {
        return;
    };
    let dir = std::path::Path::new(&dir);
    let (ux, uy, rho) = synthetic(130, 70);
    let frame = FluidFrame {
        nx: 130,
        ny: 70,
        h: 2e-4,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: Some(&rho),
    };
    let (grains, bubbles, bonds) = bodies();
    for (precision, tag) in [(Precision::F64, "f64"), (Precision::F32, "f32")] {
        let options = VtkOptions::binary(precision).at(0.125);
        vtk::write_fluid_vti_with(&dir.join(format!("fluid_{tag}.vti")), &frame, &options).unwrap();
        vtk::write_grains_vtp_with(&dir.join(format!("grains_{tag}.vtp")), &grains, &options)
            .unwrap();
        vtk::write_bubbles_vtp_with(&dir.join(format!("bubbles_{tag}.vtp")), &bubbles, &options)
            .unwrap();
        vtk::write_bonds_vtp_with(&dir.join(format!("bonds_{tag}.vtp")), &bonds, &options).unwrap();
        vtk::write_grains_vtp_with(&dir.join(format!("empty_{tag}.vtp")), &[], &options).unwrap();
    }
    // What the reader should find: a few values, printed exactly.
    let expect = format!(
        "{{\"nx\": 130, \"ny\": 70, \"ux_77\": {:e}, \"uy_77\": {:e}, \"rho_9099\": {:e}, \"grain_x_4321\": {:e}, \"grain_r_4321\": {:e}, \"bubble_y_1\": {:e}, \"time\": 0.125}}",
        ux[77], uy[77], rho[9099], grains[4321].x, grains[4321].radius, bubbles[1].y
    );
    std::fs::write(dir.join("expect.json"), expect).unwrap();
}
