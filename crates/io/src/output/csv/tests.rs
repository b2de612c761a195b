//! Tests of the number format, the rows' round trip, and writing and resuming the files.

use super::*;
use crate::output::{OutputError, test_dir};
use std::io::Write as _;

fn bubble(step: u64, id: u64, v: f64) -> BubbleRow {
    BubbleRow {
        t: step as f64 * 1e-3,
        step,
        id,
        x: v,
        y: 1.0,
        vx: -0.0,
        vy: 0.1 + 0.2,
        radius: 1.0 / 3.0,
        fx_hydro: 1.5e-9,
        fy_hydro: -2.5e300,
    }
}

fn line_of<R: CsvRow>(row: &R) -> String {
    let mut s = String::new();
    row.push_fields(&mut s);
    s
}

#[test]
fn floats_print_short_and_parse_back_to_the_same_bits() {
    let values = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        0.1 + 0.2,
        1.0 / 3.0,
        1e-4,
        9.999e-5,
        1e16,
        123456.789,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -f64::EPSILON,
        std::f64::consts::PI,
        f64::INFINITY,
    ];
    for v in values {
        let mut s = String::new();
        push_f64(&mut s, v);
        let back: f64 = s.parse().unwrap();
        assert_eq!(back.to_bits(), v.to_bits(), "{v:?} printed as {s}");
        assert!(s.len() <= 24, "{v:?} printed as {s}");
    }
    let mut s = String::new();
    for v in [1.0, 0.5, 1.5e-7, 2.0e20] {
        push_f64(&mut s, v);
        s.push(' ');
    }
    assert_eq!(s, "1 0.5 1.5e-7 2e20 ");
}

#[test]
fn rows_round_trip_bitwise_and_integers_print_as_integers() {
    let row = bubble(0, 3, 0.1 + 0.7);
    let line = line_of(&row);
    assert!(line.starts_with("0,0,3,"), "{line}");
    let back = BubbleRow::parse(&line).unwrap();
    assert_eq!(back, row);
    assert_eq!(back.vx.to_bits(), (-0.0f64).to_bits());
    let bond = BrokenBondRow {
        t: 0.25,
        step: 250,
        i: 0,
        j: 17,
        x: 2e-3,
        y: 1e-5,
        mode: BondMode::Shear,
    };
    let line = line_of(&bond);
    assert_eq!(line, "0.25,250,0,17,0.002,1e-5,shear");
    assert_eq!(BrokenBondRow::parse(&line).unwrap(), bond);
    assert!(BrokenBondRow::parse("0.25,250,0,17,0.002,1e-5,bent").is_err());
    // Extra columns from a later version are ignored.
    assert_eq!(
        BubbleRow::parse(&format!("{},9", line_of(&row))).unwrap(),
        row
    );
}

#[test]
fn grain_rows_round_trip_bitwise() {
    let row = GrainRow {
        t: 0.5,
        step: 7,
        id: 526,
        x: 0.1 + 0.2,
        y: 1e-5,
        vx: -0.0,
        vy: 2.5e-9,
        omega: -3.25,
        radius: 1.5e-3,
        fx: 1e20,
        fy: -0.125,
        torque: 4e-12,
        contacts: 5,
    };
    let line = line_of(&row);
    assert_eq!(line.split(',').count(), GRAINS_HEADER.split(',').count());
    assert!(
        line.starts_with("0.5,7,526,") && line.ends_with(",5"),
        "{line}"
    );
    assert_eq!(GrainRow::parse(&line).unwrap(), row);
    assert!(GrainRow::parse("0.5,7,526,0,0").is_err());
}

#[test]
fn writer_writes_header_and_rows_that_read_back() {
    let dir = test_dir("csv-write");
    let path = dir.join("bubbles.csv");
    let rows = [bubble(0, 0, 0.5), bubble(0, 1, 0.75), bubble(10, 0, 0.5)];
    let mut w = CsvWriter::<BubbleRow>::create(&path).unwrap();
    w.write_rows(&rows[..2]).unwrap();
    w.write_row(&rows[2]).unwrap();
    drop(w);
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().next().unwrap(), BUBBLES_HEADER);
    assert_eq!(text.lines().count(), 4);
    assert_eq!(read_rows::<BubbleRow>(&path).unwrap(), rows);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resume_truncates_to_the_checkpoint_step_and_drops_a_torn_line() {
    let dir = test_dir("csv-resume");
    let path = dir.join("bubbles.csv");
    let mut w = CsvWriter::<BubbleRow>::create(&path).unwrap();
    for step in [0, 10, 20, 30] {
        w.write_rows(&[bubble(step, 0, 0.5), bubble(step, 1, 0.25)])
            .unwrap();
    }
    drop(w);
    let uninterrupted = std::fs::read(&path).unwrap();
    // A killed process: half a row at the end.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    f.write_all(b"0.04,40,0,0.5,1,-0,0.3000").unwrap();
    drop(f);

    let mut w = CsvWriter::<BubbleRow>::resume(&path, 10).unwrap();
    let after = read_rows::<BubbleRow>(&path).unwrap();
    assert_eq!(after.len(), 4);
    assert!(after.iter().all(|r| r.step <= 10));
    // Writing the same rows again gives the uninterrupted file, byte for byte.
    for step in [20, 30] {
        w.write_rows(&[bubble(step, 0, 0.5), bubble(step, 1, 0.25)])
            .unwrap();
    }
    drop(w);
    assert_eq!(std::fs::read(&path).unwrap(), uninterrupted);

    // Resuming past the end keeps everything; a torn line alone is dropped.
    std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap()
        .write_all(b"0.0")
        .unwrap();
    drop(CsvWriter::<BubbleRow>::resume(&path, 1000).unwrap());
    assert_eq!(std::fs::read(&path).unwrap(), uninterrupted);

    // Resuming at step 0 of a file torn in its header starts it afresh.
    std::fs::write(&path, "t,step,i").unwrap();
    drop(CsvWriter::<BubbleRow>::resume(&path, 0).unwrap());
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        format!("{BUBBLES_HEADER}\n")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resume_refuses_another_header_or_a_corrupt_row_and_leaves_the_file() {
    let dir = test_dir("csv-refuse");
    let path = dir.join("bonds_broken.csv");
    std::fs::write(&path, "a,b\n1,2\n").unwrap();
    let err = CsvWriter::<BrokenBondRow>::resume(&path, 5).unwrap_err();
    assert!(matches!(err, OutputError::CsvHeader { .. }), "{err}");
    let corrupt = format!("{BONDS_BROKEN_HEADER}\n0,1,2,3,0,0,tension\n0,x,2,3,0,0,shear\n");
    std::fs::write(&path, &corrupt).unwrap();
    let err = CsvWriter::<BrokenBondRow>::resume(&path, 5).unwrap_err();
    assert!(matches!(err, OutputError::BadLine { line: 3, .. }), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), corrupt);
    // A missing file is created with its header.
    let fresh = dir.join("new.csv");
    drop(CsvWriter::<BrokenBondRow>::resume(&fresh, 5).unwrap());
    assert_eq!(
        std::fs::read_to_string(&fresh).unwrap(),
        format!("{BONDS_BROKEN_HEADER}\n")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
