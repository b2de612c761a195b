//! [`PvdSeries`]: the `.pvd` collection of a frame series, rewritten atomically as frames are
//! added, and read back on resume.

use super::super::{OutputError, write_file};
use super::{header, num};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A `.pvd` collection: the frames of one series (time in s → file name, relative to the
/// `.pvd`'s folder), rewritten atomically each time a frame is added.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdSeries {
    path: PathBuf,
    frames: Vec<(f64, String)>,
}

impl PvdSeries {
    /// An empty series that will be written at `path` (nothing is written until [`add`](Self::add)).
    pub fn new(path: &Path) -> Self {
        PvdSeries {
            path: path.to_path_buf(),
            frames: Vec::new(),
        }
    }

    /// The series at `path` as this module wrote it, to continue after a checkpoint (a missing
    /// file is an empty series). Lines that are not `DataSet` entries are ignored.
    pub fn load(path: &Path) -> Result<Self, OutputError> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self::new(path)),
            Err(e) => return Err(OutputError::io(path)(e)),
        };
        let mut series = Self::new(path);
        for (k, line) in text.lines().enumerate() {
            if !line.trim_start().starts_with("<DataSet") {
                continue;
            }
            let bad = |message: &str| OutputError::BadLine {
                path: path.to_path_buf(),
                line: k + 1,
                message: message.to_string(),
            };
            let t = attribute(line, "timestep")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad("DataSet without a numeric timestep"))?;
            let file = attribute(line, "file").ok_or_else(|| bad("DataSet without a file"))?;
            series.frames.push((t, file.to_string()));
        }
        Ok(series)
    }

    /// Drops the frames after time `t` (s), e.g. those past the checkpoint being resumed.
    /// Does not rewrite the file; the next [`add`](Self::add) does.
    pub fn retain_until(&mut self, t: f64) {
        self.frames.retain(|f| f.0 <= t);
    }

    /// Drops the frames whose file is missing beside the `.pvd` (a run killed between writing
    /// a frame list and its files, or frames removed on resume). Does not rewrite the file;
    /// [`write`](Self::write) or the next [`add`](Self::add) does.
    pub fn retain_existing(&mut self) {
        let dir = self
            .path
            .parent()
            .map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
        self.frames.retain(|(_, file)| dir.join(file).is_file());
    }

    /// Rewrites the `.pvd` atomically with the frames as they are.
    pub fn write(&self) -> Result<(), OutputError> {
        write_file(&self.path, self.to_xml().as_bytes())
    }

    /// The frames, (time in s, file name), in the order added.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// The `.pvd` text.
    pub fn to_xml(&self) -> String {
        let mut out = header("Collection");
        out.push_str("<Collection>\n");
        for (t, file) in &self.frames {
            let _ = writeln!(
                out,
                "<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
                num(*t),
                escape(file)
            );
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        out
    }

    /// Adds a frame (time in s, file name relative to the `.pvd`) and rewrites the `.pvd`
    /// atomically.
    pub fn add(&mut self, t: f64, file: &str) -> Result<(), OutputError> {
        self.frames.push((t, file.to_string()));
        write_file(&self.path, self.to_xml().as_bytes())
    }
}

/// The value of `name="…"` in an XML tag written by this module (unescaped).
fn attribute<'a>(tag: &'a str, name: &str) -> Option<std::borrow::Cow<'a, str>> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(unescape(&tag[start..start + len]))
}

/// XML attribute escaping for file names.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The inverse of [`escape`].
fn unescape(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains('&') {
        s.replace("&quot;", "\"")
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&")
            .into()
    } else {
        s.into()
    }
}
