//! Reading back the binary frames this module writes ([`decode`]): the XML head up to the
//! appended data, and every `DataArray` decoded from its compression header (blocks, block
//! size, last block's size, compressed sizes) and its zlib blocks. It reads what
//! [`super::Encoding::Binary`] writes (UInt64 headers, little-endian, zlib), not VTK files in
//! general; a file of another kind is an error that says what was found.

use super::BLOCK_SIZE;
use std::io::Read as _;

/// The values of one decoded array, in the type the file declares.
#[derive(Clone, Debug, PartialEq)]
pub enum DecodedValues {
    /// `type="Float64"`.
    F64(Vec<f64>),
    /// `type="Float32"`.
    F32(Vec<f32>),
    /// `type="Int64"`.
    I64(Vec<i64>),
}

impl DecodedValues {
    /// The values as f64 (exact for Float32; Int64 beyond 2⁵³ rounds).
    pub fn to_f64(&self) -> Vec<f64> {
        match self {
            DecodedValues::F64(v) => v.clone(),
            DecodedValues::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
            DecodedValues::I64(v) => v.iter().map(|&x| x as f64).collect(),
        }
    }

    /// The number of values (components × tuples).
    pub fn len(&self) -> usize {
        match self {
            DecodedValues::F64(v) => v.len(),
            DecodedValues::F32(v) => v.len(),
            DecodedValues::I64(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One decoded `DataArray`: its XML attributes (`Name`, `type`, `NumberOfComponents`,
/// `NumberOfTuples`, `offset`, …) and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct DecodedArray {
    /// The attributes in the order written.
    pub attributes: Vec<(String, String)>,
    /// The values.
    pub values: DecodedValues,
}

impl DecodedArray {
    /// The attribute `key`, if present.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|a| a.0 == key)
            .map(|a| a.1.as_str())
    }

    /// The `Name` attribute (empty for the unnamed point coordinates).
    pub fn name(&self) -> &str {
        self.attr("Name").unwrap_or("")
    }
}

/// A decoded binary frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    /// The XML text before the appended data.
    pub head: String,
    /// Every `DataArray`, in file order.
    pub arrays: Vec<DecodedArray>,
}

impl Decoded {
    /// The array named `name`, if any.
    pub fn array(&self, name: &str) -> Option<&DecodedArray> {
        self.arrays.iter().find(|a| a.name() == name)
    }

    /// The attribute `key` of the `<VTKFile>` element.
    pub fn root_attr(&self, key: &str) -> Option<String> {
        let tag = self.head.split("<VTKFile ").nth(1)?.split('>').next()?;
        attributes(tag)
            .into_iter()
            .find(|a| a.0 == key)
            .map(|a| a.1)
    }
}

/// Why a file could not be decoded.
#[derive(Debug, thiserror::Error)]
#[error("not a binary frame of this writer: {0}")]
pub struct DecodeError(String);

fn fail<T>(what: impl Into<String>) -> Result<T, DecodeError> {
    Err(DecodeError(what.into()))
}

/// The `key="value"` attributes of a tag's text.
fn attributes(tag: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq].rsplit(' ').next().unwrap_or("").to_string();
        let after = &rest[eq + 2..];
        let Some(end) = after.find('"') else { break };
        out.push((key, after[..end].to_string()));
        rest = &after[end + 1..];
    }
    out
}

/// The little-endian u64 at `at` of `data`.
fn u64_at(data: &[u8], at: usize) -> Result<usize, DecodeError> {
    let Some(bytes) = at.checked_add(8).and_then(|end| data.get(at..end)) else {
        return fail(format!("the header at byte {at} runs past the data"));
    };
    let v = u64::from_le_bytes(bytes.try_into().expect("8 bytes"));
    usize::try_from(v).or_else(|_| fail(format!("a size of {v} bytes")))
}

/// Decodes a binary frame (`.vti` or `.vtp`) as [`super::Encoding::Binary`] writes it: each
/// array's blocks are inflated, their sizes checked against the compression header, and the
/// values' count against `NumberOfComponents` × `NumberOfTuples`.
pub fn decode(bytes: &[u8]) -> Result<Decoded, DecodeError> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let Some(start) = bytes.windows(marker.len()).position(|w| w == marker) else {
        return fail("no <AppendedData encoding=\"raw\"> section (a text frame?)");
    };
    let Ok(head) = std::str::from_utf8(&bytes[..start]) else {
        return fail("the XML head is not UTF-8");
    };
    let after = start + marker.len();
    let Some(underscore) = bytes[after..].iter().position(|&b| b == b'_') else {
        return fail("no '_' before the appended data");
    };
    let data = &bytes[after + underscore + 1..];
    let decoded_root = Decoded {
        head: head.to_string(),
        arrays: Vec::new(),
    };
    for (key, want) in [
        ("header_type", "UInt64"),
        ("compressor", "vtkZLibDataCompressor"),
        ("byte_order", "LittleEndian"),
    ] {
        let got = decoded_root.root_attr(key);
        if got.as_deref() != Some(want) {
            return fail(format!("{key} is {got:?}, not {want:?}"));
        }
    }
    let mut arrays = Vec::new();
    for chunk in head.split("<DataArray ").skip(1) {
        let tag = chunk.split('>').next().unwrap_or("");
        let attrs = attributes(tag);
        let get = |k: &str| attrs.iter().find(|a| a.0 == k).map(|a| a.1.as_str());
        if get("format") != Some("appended") {
            return fail(format!("a DataArray that is not appended: {tag}"));
        }
        let Some(offset) = get("offset").and_then(|o| o.parse::<usize>().ok()) else {
            return fail(format!("a DataArray without an offset: {tag}"));
        };
        let word = |k: usize| match k.checked_mul(8).and_then(|b| b.checked_add(offset)) {
            Some(at) => u64_at(data, at),
            None => fail(format!("a header past the end of the address space: {tag}")),
        };
        let (blocks, block_size, last) = (word(0)?, word(1)?, word(2)?);
        if block_size != BLOCK_SIZE {
            return fail(format!("block size {block_size}, not {BLOCK_SIZE}"));
        }
        if blocks > data.len() / 8 {
            return fail(format!(
                "{blocks} blocks announced in {} bytes: {tag}",
                data.len()
            ));
        }
        let mut at = offset + 24 + 8 * blocks;
        let mut raw = Vec::new();
        for b in 0..blocks {
            let size = word(3 + b)?;
            let Some(compressed) = at.checked_add(size).and_then(|end| data.get(at..end)) else {
                return fail(format!("block {b} of {tag} runs past the data"));
            };
            let expected = if b + 1 == blocks && last != 0 {
                last
            } else {
                block_size
            };
            // At most one byte more than announced is inflated: a stream that would inflate
            // to more is refused without being inflated whole.
            let mut block = Vec::new();
            let mut inflater = flate2::read::ZlibDecoder::new(compressed).take(expected as u64 + 1);
            if let Err(e) = inflater.read_to_end(&mut block) {
                return fail(format!("block {b} of {tag}: {e}"));
            }
            if block.len() != expected {
                return fail(format!(
                    "block {b} of {tag} inflates to {} bytes, not {expected}",
                    block.len()
                ));
            }
            raw.extend_from_slice(&block);
            at += size;
        }
        let values = match get("type") {
            Some("Float64") => DecodedValues::F64(
                raw.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                    .collect(),
            ),
            Some("Float32") => DecodedValues::F32(
                raw.chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
                    .collect(),
            ),
            Some("Int64") => DecodedValues::I64(
                raw.chunks_exact(8)
                    .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
                    .collect(),
            ),
            other => return fail(format!("array type {other:?}")),
        };
        let components: usize = get("NumberOfComponents")
            .map_or(Some(1), |c| c.parse().ok())
            .unwrap_or(0);
        let tuples: Option<usize> = get("NumberOfTuples").and_then(|t| t.parse().ok());
        if tuples.is_none_or(|t| t * components != values.len()) {
            return fail(format!(
                "{} values for {components} components × {tuples:?} tuples: {tag}",
                values.len()
            ));
        }
        arrays.push(DecodedArray {
            attributes: attrs,
            values,
        });
    }
    Ok(Decoded {
        head: head.to_string(),
        arrays,
    })
}
