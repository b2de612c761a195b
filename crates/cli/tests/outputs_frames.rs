//! The binary frames `run` writes, decoded independently of the writer and compared with the
//! simulation's own read-outs at the frame's step: the XML head is parsed, each array's block
//! header read at its offset in the appended data, each zlib block inflated by a small
//! inflater of its own (RFC 1950/1951, no library), and the values compared bit for bit in f64
//! and to f32 rounding in f32. Every `[output] fields` entry is checked (density, velocity,
//! pressure, the hydrostatic pressure, vorticity, solid fraction), and so are the grains'
//! motion and loads and the bonds' forces and damage.
//!
//! The block-header reading follows `crates/io/tests/vtk.rs`; the inflater replaces its
//! `flate2` (not a dependency of the command line).

mod common;

use common::temp_dir;
use ebullition::run::{OutputFlags, RunOptions, command_with};
use ebullition_coupling::Simulation;
use ebullition_coupling::scene::{FluidField, FramePrecision, Scene};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The bits of a deflate stream, least significant first.
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    buf: u64,
    held: u32,
}

impl Bits<'_> {
    fn take(&mut self, n: u32) -> u32 {
        while self.held < n {
            self.buf |= u64::from(self.data[self.pos]) << self.held;
            self.pos += 1;
            self.held += 8;
        }
        let v = (self.buf & ((1u64 << n) - 1)) as u32;
        self.buf >>= n;
        self.held -= n;
        v
    }
}

/// A canonical Huffman code: the count of codes per length and the symbols in code order.
struct Huffman {
    count: [u16; 16],
    symbol: Vec<u16>,
}

impl Huffman {
    fn new(lengths: &[u8]) -> Self {
        let mut count = [0u16; 16];
        lengths.iter().for_each(|&l| count[l as usize] += 1);
        count[0] = 0;
        let mut offs = [0usize; 16];
        for l in 1..15 {
            offs[l + 1] = offs[l] + count[l] as usize;
        }
        let mut symbol = vec![0u16; lengths.len()];
        for (s, &l) in lengths.iter().enumerate() {
            if l != 0 {
                symbol[offs[l as usize]] = s as u16;
                offs[l as usize] += 1;
            }
        }
        Huffman { count, symbol }
    }

    fn decode(&self, bits: &mut Bits<'_>) -> usize {
        let (mut code, mut first, mut index) = (0i32, 0i32, 0i32);
        for len in 1..16 {
            code |= bits.take(1) as i32;
            let count = i32::from(self.count[len]);
            if code - count < first {
                return self.symbol[(index + code - first) as usize] as usize;
            }
            index += count;
            first = (first + count) << 1;
            code <<= 1;
        }
        panic!("an invalid Huffman code");
    }
}

const LEN_BASE: [usize; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEN_EXTRA: [u32; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
const DIST_BASE: [usize; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
const DIST_EXTRA: [u32; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];

/// Inflates one zlib stream (RFC 1950 around RFC 1951), checking its Adler-32.
fn inflate_zlib(data: &[u8]) -> Vec<u8> {
    assert_eq!(data[0] & 0x0f, 8, "zlib: deflate");
    assert_eq!(
        (u16::from(data[0]) << 8 | u16::from(data[1])) % 31,
        0,
        "zlib header check"
    );
    let mut bits = Bits {
        data: &data[2..],
        pos: 0,
        buf: 0,
        held: 0,
    };
    let mut out = Vec::new();
    loop {
        let last = bits.take(1) == 1;
        match bits.take(2) {
            0 => {
                bits.buf = 0;
                bits.held = 0;
                let d = &bits.data[bits.pos..];
                let len = usize::from(u16::from_le_bytes([d[0], d[1]]));
                assert_eq!(len as u16, !u16::from_le_bytes([d[2], d[3]]));
                out.extend_from_slice(&d[4..4 + len]);
                bits.pos += 4 + len;
            }
            kind @ (1 | 2) => {
                let (lit, dist) = if kind == 1 {
                    let mut l = [8u8; 288];
                    l[144..256].fill(9);
                    l[256..280].fill(7);
                    (Huffman::new(&l), Huffman::new(&[5u8; 30]))
                } else {
                    dynamic_codes(&mut bits)
                };
                loop {
                    let sym = lit.decode(&mut bits);
                    if sym < 256 {
                        out.push(sym as u8);
                    } else if sym == 256 {
                        break;
                    } else {
                        let s = sym - 257;
                        let len = LEN_BASE[s] + bits.take(LEN_EXTRA[s]) as usize;
                        let d = dist.decode(&mut bits);
                        let back = DIST_BASE[d] + bits.take(DIST_EXTRA[d]) as usize;
                        let from = out.len() - back;
                        for k in 0..len {
                            out.push(out[from + k]);
                        }
                    }
                }
            }
            _ => panic!("deflate: reserved block type"),
        }
        if last {
            break;
        }
    }
    // The Adler-32 after the (byte-aligned) end of the deflate data.
    let end = 2 + bits.pos - (bits.held / 8) as usize;
    let want = u32::from_be_bytes(data[end..end + 4].try_into().unwrap());
    let (mut a, mut b) = (1u32, 0u32);
    for &byte in &out {
        a = (a + u32::from(byte)) % 65521;
        b = (b + a) % 65521;
    }
    assert_eq!(b << 16 | a, want, "Adler-32");
    out
}

/// The literal/length and distance codes of a dynamic block.
fn dynamic_codes(bits: &mut Bits<'_>) -> (Huffman, Huffman) {
    const ORDER: [usize; 19] = [
        16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15,
    ];
    let nlen = bits.take(5) as usize + 257;
    let ndist = bits.take(5) as usize + 1;
    let ncode = bits.take(4) as usize + 4;
    let mut cl = [0u8; 19];
    for &k in &ORDER[..ncode] {
        cl[k] = bits.take(3) as u8;
    }
    let code = Huffman::new(&cl);
    let mut lengths = Vec::with_capacity(nlen + ndist);
    while lengths.len() < nlen + ndist {
        match code.decode(bits) {
            sym @ 0..=15 => lengths.push(sym as u8),
            16 => {
                let prev = *lengths.last().expect("a length to repeat");
                let n = 3 + bits.take(2);
                (0..n).for_each(|_| lengths.push(prev));
            }
            17 => (0..3 + bits.take(3)).for_each(|_| lengths.push(0)),
            _ => (0..11 + bits.take(7)).for_each(|_| lengths.push(0)),
        }
    }
    (
        Huffman::new(&lengths[..nlen]),
        Huffman::new(&lengths[nlen..]),
    )
}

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

/// The `key="value"` attributes of a tag's text.
fn attributes(tag: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq].rsplit(' ').next().unwrap().to_string();
        let after = &rest[eq + 2..];
        let end = after.find('"').unwrap();
        out.push((key, after[..end].to_string()));
        rest = &after[end + 1..];
    }
    out
}

fn u64_at(data: &[u8], at: usize) -> usize {
    u64::from_le_bytes(data[at..at + 8].try_into().unwrap()) as usize
}

/// The XML head and every array of a binary VTK file.
fn decode(bytes: &[u8]) -> (String, Vec<Array>) {
    let marker = b"<AppendedData encoding=\"raw\">";
    let start = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("binary frames");
    let head = std::str::from_utf8(&bytes[..start]).unwrap().to_string();
    assert!(
        head.contains("compressor=\"vtkZLibDataCompressor\""),
        "{head}"
    );
    let underscore = start + marker.len() + 1;
    assert_eq!(bytes[underscore], b'_');
    let data = &bytes[underscore + 1..];
    let mut arrays = Vec::new();
    for chunk in head.split("<DataArray ").skip(1) {
        let attrs = attributes(chunk.split('>').next().unwrap());
        let get = |k: &str| attrs.iter().find(|a| a.0 == k).unwrap().1.clone();
        let offset: usize = get("offset").parse().unwrap();
        let blocks = u64_at(data, offset);
        let mut at = offset + 24 + 8 * blocks;
        let mut raw = Vec::new();
        for b in 0..blocks {
            let size = u64_at(data, offset + 24 + 8 * b);
            raw.extend(inflate_zlib(&data[at..at + size]));
            at += size;
        }
        let values = match get("type").as_str() {
            "Float64" => raw
                .chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
            "Float32" => raw
                .chunks(4)
                .map(|c| f64::from(f32::from_le_bytes(c.try_into().unwrap())))
                .collect(),
            "Int64" => raw
                .chunks(8)
                .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                .collect(),
            other => panic!("type {other}"),
        };
        arrays.push(Array { attrs, values });
    }
    (head, arrays)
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
