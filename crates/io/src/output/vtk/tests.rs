use super::*;

/// An XML element as the test reader sees it.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
    children: Vec<Element>,
}

impl Element {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|a| a.0 == name)
            .map(|a| a.1.as_str())
    }

    fn find_all<'a>(&'a self, name: &str, out: &mut Vec<&'a Element>) {
        if self.name == name {
            out.push(self);
        }
        for c in &self.children {
            c.find_all(name, out);
        }
    }

    fn all(&self, name: &str) -> Vec<&Element> {
        let mut out = Vec::new();
        self.find_all(name, &mut out);
        out
    }

    fn child(&self, name: &str) -> &Element {
        self.children
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name))
    }
}

/// A small XML reader: checks that tags balance and that there is one root, parses
/// attributes (`name="value"`), and keeps each element's text.
fn parse_xml(text: &str) -> Element {
    let mut stack = vec![Element {
        name: String::new(),
        attrs: vec![],
        text: String::new(),
        children: vec![],
    }];
    let mut rest = text;
    while let Some(open) = rest.find('<') {
        stack.last_mut().unwrap().text.push_str(&rest[..open]);
        let close = rest[open..].find('>').expect("unclosed tag") + open;
        let tag = &rest[open + 1..close];
        rest = &rest[close + 1..];
        if tag.starts_with('?') {
            assert!(tag.ends_with('?'), "bad declaration {tag}");
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let done = stack.pop().unwrap();
            assert_eq!(done.name, name, "</{name}> closes <{}>", done.name);
            stack
                .last_mut()
                .expect("extra closing tag")
                .children
                .push(done);
            continue;
        }
        let self_closing = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let (name, mut attrs_text) = tag.split_once(' ').unwrap_or((tag, ""));
        let mut attrs = vec![];
        loop {
            attrs_text = attrs_text.trim_start();
            if attrs_text.is_empty() {
                break;
            }
            let (key, after) = attrs_text
                .split_once("=\"")
                .expect("attribute without value");
            let (value, after) = after.split_once('"').expect("unterminated attribute");
            assert!(
                !key.contains(' ') && !key.is_empty(),
                "bad attribute {key:?}"
            );
            attrs.push((key.to_string(), value.to_string()));
            attrs_text = after;
        }
        let element = Element {
            name: name.to_string(),
            attrs,
            text: String::new(),
            children: vec![],
        };
        if self_closing {
            stack.last_mut().unwrap().children.push(element);
        } else {
            stack.push(element);
        }
    }
    assert!(rest.trim().is_empty(), "text after the root");
    assert_eq!(stack.len(), 1, "unclosed <{}>", stack.last().unwrap().name);
    let mut doc = stack.pop().unwrap();
    assert_eq!(doc.children.len(), 1, "one root element");
    assert!(doc.text.trim().is_empty());
    doc.children.pop().unwrap()
}

/// The numbers of a DataArray, checked to be as many as `tuples` × its components.
fn values(array: &Element, tuples: usize) -> Vec<f64> {
    assert_eq!(array.attr("format"), Some("ascii"));
    let components: usize = array
        .attr("NumberOfComponents")
        .map_or(1, |c| c.parse().unwrap());
    let v: Vec<f64> = array
        .text
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(v.len(), tuples * components, "{:?}", array.attr("Name"));
    v
}

fn named<'a>(parent: &'a Element, name: &str) -> &'a Element {
    parent
        .children
        .iter()
        .find(|c| c.attr("Name") == Some(name))
        .unwrap_or_else(|| panic!("no DataArray {name}"))
}

#[test]
fn fluid_vti_parses_with_declared_counts_and_values() {
    let (nx, ny) = (4, 3);
    let ux: Vec<f64> = (0..12).map(|k| k as f64 * 0.1).collect();
    let uy: Vec<f64> = (0..12).map(|k| -(k as f64) * 1e-7).collect();
    let rho = vec![1000.0; 12];
    let p = vec![1.5; 12];
    let frame = FluidFrame {
        nx,
        ny,
        h: 2.5e-4,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: Some(&p),
    };
    let doc = parse_xml(&fluid_vti(&frame));
    assert_eq!(doc.name, "VTKFile");
    assert_eq!(doc.attr("type"), Some("ImageData"));
    let image = doc.child("ImageData");
    assert_eq!(image.attr("WholeExtent"), Some("0 4 0 3 0 0"));
    assert_eq!(image.attr("Spacing"), Some("0.00025 0.00025 0.00025"));
    assert_eq!(image.attr("Origin"), Some("0 0 0"));
    let extent: Vec<usize> = image
        .child("Piece")
        .attr("Extent")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let cells = (extent[1] - extent[0]) * (extent[3] - extent[2]);
    let cell_data = image.child("Piece").child("CellData");
    let v = values(named(cell_data, "velocity"), cells);
    assert_eq!(v[3 * 5], ux[5]);
    assert_eq!(v[3 * 5 + 1].to_bits(), uy[5].to_bits());
    assert_eq!(v[3 * 5 + 2], 0.0);
    assert_eq!(values(named(cell_data, "density"), cells), rho);
    assert_eq!(values(named(cell_data, "pressure"), cells), p);
    let dir = crate::output::test_dir("vti");
    let path = dir.join("fluid_000000.vti");
    write_fluid_vti(&path, &frame).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), fluid_vti(&frame));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn particle_and_bond_vtp_parse_with_declared_counts() {
    let grains = [
        Grain {
            x: 0.01,
            y: 0.02,
            radius: 1e-3,
            region: Region::Lower,
        },
        Grain {
            x: 0.03,
            y: 0.04,
            radius: 2e-3,
            region: Region::Upper,
        },
        Grain {
            x: 0.05,
            y: 0.06,
            radius: 3e-3,
            region: Region::Upper,
        },
    ];
    let doc = parse_xml(&grains_vtp(&grains));
    let piece = doc.child("PolyData").child("Piece");
    let n: usize = piece.attr("NumberOfPoints").unwrap().parse().unwrap();
    assert_eq!(n, 3);
    let points = values(&piece.child("Points").children[0], n);
    assert_eq!(&points[3..6], &[0.03, 0.04, 0.0]);
    let data = piece.child("PointData");
    assert_eq!(values(named(data, "radius"), n), [1e-3, 2e-3, 3e-3]);
    assert_eq!(values(named(data, "region"), n), [0.0, 1.0, 1.0]);
    let verts: usize = piece.attr("NumberOfVerts").unwrap().parse().unwrap();
    assert_eq!(verts, n);
    assert_eq!(
        values(named(piece.child("Verts"), "offsets"), verts),
        [1.0, 2.0, 3.0]
    );

    let bubbles = [Bubble {
        id: 7,
        x: 0.5,
        y: 0.25,
        radius: 4e-3,
    }];
    let doc = parse_xml(&bubbles_vtp(&bubbles));
    let piece = doc.child("PolyData").child("Piece");
    assert_eq!(values(named(piece.child("PointData"), "id"), 1), [7.0]);

    let bonds = [
        Bond {
            a: [0.01, 0.02],
            b: [0.03, 0.04],
        },
        Bond {
            a: [0.03, 0.04],
            b: [0.05, 0.06],
        },
    ];
    let doc = parse_xml(&bonds_vtp(&bonds));
    let piece = doc.child("PolyData").child("Piece");
    assert_eq!(piece.attr("NumberOfPoints"), Some("4"));
    assert_eq!(piece.attr("NumberOfLines"), Some("2"));
    let lines = piece.child("Lines");
    assert_eq!(
        values(named(lines, "connectivity"), 4),
        [0.0, 1.0, 2.0, 3.0]
    );
    assert_eq!(values(named(lines, "offsets"), 2), [2.0, 4.0]);
    assert_eq!(values(&piece.child("Points").children[0], 4)[9], 0.05);

    // No bodies at all is still a valid file.
    let doc = parse_xml(&grains_vtp(&[]));
    assert_eq!(doc.all("DataArray").len(), 6);
    for empty in doc.all("DataArray") {
        values(empty, 0);
    }
}

#[test]
fn pvd_lists_the_frames_and_reloads_for_resume() {
    let dir = crate::output::test_dir("pvd");
    let path = dir.join("fluid.pvd");
    let mut series = PvdSeries::new(&path);
    assert!(!path.exists());
    for (k, t) in [0.0, 0.1, 0.2].into_iter().enumerate() {
        series.add(t, &format!("fluid_{:06}.vti", k * 100)).unwrap();
        let doc = parse_xml(&std::fs::read_to_string(&path).unwrap());
        assert_eq!(doc.attr("type"), Some("Collection"));
        let sets = doc.all("DataSet");
        assert_eq!(sets.len(), k + 1);
        assert_eq!(sets[k].attr("timestep").unwrap().parse::<f64>().unwrap(), t);
        assert_eq!(
            sets[k].attr("file"),
            Some(format!("fluid_{:06}.vti", k * 100).as_str())
        );
    }
    let mut again = PvdSeries::load(&path).unwrap();
    assert_eq!(again, series);
    again.retain_until(0.1);
    again.add(0.15, "fluid_000150.vti").unwrap();
    let reloaded = PvdSeries::load(&path).unwrap();
    let times: Vec<f64> = reloaded.frames().iter().map(|f| f.0).collect();
    assert_eq!(times, [0.0, 0.1, 0.15]);
    assert_eq!(
        PvdSeries::load(&dir.join("none.pvd")).unwrap().frames(),
        &[]
    );
    // File names with XML's special characters survive the round trip.
    let mut odd = PvdSeries::new(&dir.join("odd.pvd"));
    odd.add(1.0, "a&b\"<c>.vtp").unwrap();
    parse_xml(&odd.to_xml());
    assert_eq!(PvdSeries::load(&dir.join("odd.pvd")).unwrap(), odd);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pvd_keeps_only_frames_whose_file_exists() {
    let dir = crate::output::test_dir("pvd-existing");
    let path = dir.join("grains.pvd");
    let mut series = PvdSeries::new(&path);
    for (t, f) in [
        (0.0, "grains_a.vtp"),
        (0.1, "grains_b.vtp"),
        (0.2, "grains_c.vtp"),
    ] {
        series.add(t, f).unwrap();
    }
    std::fs::write(dir.join("grains_a.vtp"), "x").unwrap();
    std::fs::write(dir.join("grains_c.vtp"), "x").unwrap();
    series.retain_existing();
    series.write().unwrap();
    let names: Vec<String> = PvdSeries::load(&path)
        .unwrap()
        .frames()
        .iter()
        .map(|f| f.1.clone())
        .collect();
    assert_eq!(names, ["grains_a.vtp", "grains_c.vtp"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn decode_refuses_what_it_cannot_read_and_says_why() {
    let (ux, uy, rho) = (vec![0.5; 6], vec![0.25; 6], vec![1.0; 6]);
    let frame = FluidFrame {
        nx: 3,
        ny: 2,
        h: 1.0,
        ux: &ux,
        uy: &uy,
        density: &rho,
        pressure: None,
    };
    let text = fluid_vti_with(&frame, &VtkOptions::default());
    let e = decode(&text).unwrap_err().to_string();
    assert!(e.contains("AppendedData"), "{e}");
    let binary = fluid_vti_with(&frame, &VtkOptions::binary(Precision::F64));
    assert_eq!(
        decode(&binary)
            .unwrap()
            .array("density")
            .unwrap()
            .values
            .to_f64(),
        rho
    );
    // Cut inside the appended data: an error, not a panic.
    for cut in [binary.len() / 2, binary.len() - 40, binary.len() - 30] {
        assert!(decode(&binary[..cut]).is_err(), "cut at {cut}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]
    /// Whatever bytes a frame holds, `decode` answers Ok or Err, never panics.
    #[test]
    fn decode_never_panics_on_a_damaged_frame(
        flips in proptest::collection::vec((0usize..1 << 16, proptest::prelude::any::<u8>()), 1..8),
        cut in 0usize..1 << 16,
    ) {
        let (ux, uy, rho) = (vec![0.5; 12], vec![0.25; 12], vec![1.0; 12]);
        let frame = FluidFrame { nx: 4, ny: 3, h: 1.0, ux: &ux, uy: &uy, density: &rho, pressure: None };
        let mut bytes = fluid_vti_with(&frame, &VtkOptions::binary(Precision::F32));
        for (at, value) in flips {
            let n = bytes.len();
            bytes[at % n] = value;
        }
        let n = bytes.len();
        bytes.truncate(n - cut % n);
        let _ = decode(&bytes);
    }
}
