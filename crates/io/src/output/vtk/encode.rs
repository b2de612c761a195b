//! The document builder behind the writers: XML with ASCII arrays, or XML with every array in
//! one appended raw section, zlib-compressed in blocks as VTK's `vtkZLibDataCompressor` writes
//! them (header type `UInt64`).
//!
//! A compressed array in the appended section is, little-endian:
//!
//! ```text
//! [number of blocks b: u64] [uncompressed block size: u64] [last block's uncompressed size: u64]
//! [compressed size of block 1: u64] … [compressed size of block b: u64]
//! [zlib stream of block 1] … [zlib stream of block b]
//! ```
//!
//! Every block holds [`BLOCK_SIZE`] bytes of values except the last, whose size is the third
//! word (0 when the last block is full); an empty array is `[0, BLOCK_SIZE, 0]`. The
//! `offset` attribute of each `DataArray` counts bytes from the first byte after the `_`
//! that opens the appended data.

use super::{Encoding, Precision, VtkOptions};
use crate::output::csv::push_f64;
use flate2::Compression;
use flate2::write::ZlibEncoder;
use std::fmt::Write as _;
use std::io::Write as _;

/// Uncompressed bytes per compressed block: VTK's default (`vtkXMLWriter::BlockSize`).
pub const BLOCK_SIZE: usize = 32 * 1024;

/// A VTK XML document being written.
pub(super) struct Doc {
    options: VtkOptions,
    xml: String,
    appended: Vec<u8>,
}

impl Doc {
    /// A document of `kind` (`ImageData`, `PolyData`) with its `<VTKFile>` tag open.
    pub(super) fn new(kind: &str, options: &VtkOptions) -> Self {
        let mut xml = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\""
        );
        if options.encoding == Encoding::Binary {
            xml.push_str(" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"");
        }
        xml.push_str(">\n");
        Doc {
            options: *options,
            xml,
            appended: Vec::new(),
        }
    }

    /// Appends markup as it is.
    pub(super) fn push(&mut self, markup: &str) {
        self.xml.push_str(markup);
    }

    /// `<FieldData>` with the time as `TimeValue` (s, one Float64 tuple, the array ParaView
    /// reads a dataset's time from), when the options carry a time; nothing otherwise.
    pub(super) fn time_field(&mut self) {
        if let Some(t) = self.options.time {
            self.push("<FieldData>\n");
            self.array_f64("Float64", Some("TimeValue"), Some("s"), 1, &[t]);
            self.push("</FieldData>\n");
        }
    }

    /// A floating-point `DataArray` of `components` values per tuple, in the options'
    /// precision, with its unit as the `Units` attribute.
    pub(super) fn floats(
        &mut self,
        name: Option<&str>,
        unit: Option<&str>,
        components: usize,
        values: &[f64],
    ) {
        match self.options.precision {
            Precision::F64 => self.array_f64("Float64", name, unit, components, values),
            Precision::F32 => {
                let open = open_tag("Float32", name, unit, components, values.len() / components);
                if self.options.encoding == Encoding::Ascii {
                    let mut body = String::with_capacity(values.len() * 12);
                    for (k, &v) in values.iter().enumerate() {
                        push_f32(&mut body, v as f32);
                        body.push(separator(k, components));
                    }
                    self.ascii(&open, &body);
                } else {
                    let bytes: Vec<u8> = values
                        .iter()
                        .flat_map(|&v| (v as f32).to_le_bytes())
                        .collect();
                    self.appended_array(&open, &bytes);
                }
            }
        }
    }

    /// A Float64 array whatever the precision (time, and [`floats`](Self::floats) in f64).
    fn array_f64(
        &mut self,
        ty: &str,
        name: Option<&str>,
        unit: Option<&str>,
        components: usize,
        values: &[f64],
    ) {
        let open = open_tag(ty, name, unit, components, values.len() / components);
        if self.options.encoding == Encoding::Ascii {
            let mut body = String::with_capacity(values.len() * 20);
            for (k, &v) in values.iter().enumerate() {
                push_f64(&mut body, v);
                body.push(separator(k, components));
            }
            self.ascii(&open, &body);
        } else {
            let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
            self.appended_array(&open, &bytes);
        }
    }

    /// An Int64 `DataArray` of single values (no unit).
    pub(super) fn ints(&mut self, name: &str, values: &[i64]) {
        let open = open_tag("Int64", Some(name), None, 1, values.len());
        if self.options.encoding == Encoding::Ascii {
            let mut body = String::new();
            for (k, v) in values.iter().enumerate() {
                let _ = write!(body, "{v}");
                body.push(separator(k, 1));
            }
            self.ascii(&open, &body);
        } else {
            let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
            self.appended_array(&open, &bytes);
        }
    }

    fn ascii(&mut self, open: &str, body: &str) {
        let _ = writeln!(self.xml, "{open} format=\"ascii\">");
        self.xml.push_str(body);
        self.xml.push_str("\n</DataArray>\n");
    }

    fn appended_array(&mut self, open: &str, bytes: &[u8]) {
        let offset = self.appended.len();
        let _ = writeln!(self.xml, "{open} format=\"appended\" offset=\"{offset}\"/>");
        compress_into(&mut self.appended, bytes);
    }

    /// Closes the document (`</VTKFile>`, after the appended data if binary) and returns it.
    pub(super) fn finish(mut self) -> Vec<u8> {
        if self.options.encoding == Encoding::Ascii {
            self.xml.push_str("</VTKFile>\n");
            return self.xml.into_bytes();
        }
        self.xml.push_str("<AppendedData encoding=\"raw\">\n_");
        let mut out = self.xml.into_bytes();
        out.extend_from_slice(&self.appended);
        out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        out
    }
}

/// `<DataArray type=… Name=… NumberOfComponents=… NumberOfTuples=… Units=…`, unclosed.
fn open_tag(
    ty: &str,
    name: Option<&str>,
    unit: Option<&str>,
    components: usize,
    tuples: usize,
) -> String {
    let mut tag = format!("<DataArray type=\"{ty}\"");
    if let Some(name) = name {
        let _ = write!(tag, " Name=\"{name}\"");
    }
    if components != 1 {
        let _ = write!(tag, " NumberOfComponents=\"{components}\"");
    }
    let _ = write!(tag, " NumberOfTuples=\"{tuples}\"");
    if let Some(unit) = unit {
        let _ = write!(tag, " Units=\"{unit}\"");
    }
    tag
}

/// A newline after every third tuple, a space otherwise.
fn separator(k: usize, components: usize) -> char {
    if (k + 1).is_multiple_of(3 * components.max(1)) {
        '\n'
    } else {
        ' '
    }
}

/// An f32 in shortest round-trip form (as an f32), exponent form outside [1e-4, 1e16).
fn push_f32(out: &mut String, v: f32) {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e16).contains(&a) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// Appends `bytes` as one compressed array: the block header, then each block's zlib stream.
pub(super) fn compress_into(out: &mut Vec<u8>, bytes: &[u8]) {
    let blocks: Vec<Vec<u8>> = bytes
        .chunks(BLOCK_SIZE)
        .map(|block| {
            let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
            // Writing into a Vec cannot fail.
            z.write_all(block).expect("in-memory zlib stream");
            z.finish().expect("in-memory zlib stream")
        })
        .collect();
    let last = bytes.len() % BLOCK_SIZE;
    for word in [blocks.len(), BLOCK_SIZE, last] {
        out.extend_from_slice(&(word as u64).to_le_bytes());
    }
    for block in &blocks {
        out.extend_from_slice(&(block.len() as u64).to_le_bytes());
    }
    for block in &blocks {
        out.extend_from_slice(block);
    }
}
