//! The file side of a series: creating, resuming after a checkpoint, appending, reading back.

use super::CsvRow;
use crate::output::OutputError;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// An open CSV series that rows are appended to.
#[derive(Debug)]
pub struct CsvWriter<R: CsvRow> {
    path: PathBuf,
    file: std::fs::File,
    line: String,
    _row: std::marker::PhantomData<R>,
}

impl<R: CsvRow> CsvWriter<R> {
    /// Creates (or empties) the file and writes the header. Creates the parent folders.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(OutputError::io(dir))?;
        }
        let mut file = std::fs::File::create(path).map_err(OutputError::io(path))?;
        file.write_all(format!("{}\n", R::HEADER).as_bytes())
            .and_then(|()| file.flush())
            .map_err(OutputError::io(path))?;
        Ok(Self::over(path, file))
    }

    /// Opens an existing series to continue after a checkpoint at step `last_step`: keeps the
    /// header and the leading rows with `step ≤ last_step`, drops the rest (including a torn
    /// last line without its newline), and appends after them. A missing file, or one torn
    /// inside its header, is started afresh. A header other than [`CsvRow::HEADER`] or a
    /// complete line that does not parse is an error, and the file is left as it was.
    pub fn resume(path: &Path, last_step: u64) -> Result<Self, OutputError> {
        let text = match std::fs::read(path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::create(path),
            Err(e) => return Err(OutputError::io(path)(e)),
        };
        let Some(keep) = kept_length::<R>(path, &text, last_step)? else {
            return Self::create(path);
        };
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(OutputError::io(path))?;
        file.set_len(keep as u64)
            .and_then(|()| file.sync_all())
            .map_err(OutputError::io(path))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(OutputError::io(path))?;
        Ok(Self::over(path, file))
    }

    fn over(path: &Path, file: std::fs::File) -> Self {
        CsvWriter {
            path: path.to_path_buf(),
            file,
            line: String::new(),
            _row: std::marker::PhantomData,
        }
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends the rows of one output step with a single write, then flushes.
    pub fn write_rows(&mut self, rows: &[R]) -> Result<(), OutputError> {
        if rows.is_empty() {
            return Ok(());
        }
        self.line.clear();
        for row in rows {
            row.push_fields(&mut self.line);
            self.line.push('\n');
        }
        self.file
            .write_all(self.line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(OutputError::io(&self.path))
    }

    /// Appends one row and flushes.
    pub fn write_row(&mut self, row: &R) -> Result<(), OutputError> {
        self.write_rows(std::slice::from_ref(row))
    }
}

/// How many leading bytes of `text` to keep when resuming at `last_step`, or `None` when the
/// file has no complete header line (start afresh).
fn kept_length<R: CsvRow>(
    path: &Path,
    text: &[u8],
    last_step: u64,
) -> Result<Option<usize>, OutputError> {
    let Some(header_end) = text.iter().position(|&b| b == b'\n') else {
        return Ok(None);
    };
    let header = String::from_utf8_lossy(&text[..header_end]);
    let known = header.strip_prefix(R::HEADER);
    if !matches!(known, Some(rest) if rest.is_empty() || rest.starts_with(',')) {
        return Err(OutputError::CsvHeader {
            path: path.to_path_buf(),
            expected: R::HEADER,
            found: header.into_owned(),
        });
    }
    let mut keep = header_end + 1;
    let mut line_no = 1;
    while let Some(len) = text[keep..].iter().position(|&b| b == b'\n') {
        line_no += 1;
        let bad = |message: String| OutputError::BadLine {
            path: path.to_path_buf(),
            line: line_no,
            message,
        };
        let line = std::str::from_utf8(&text[keep..keep + len])
            .map_err(|_| bad("not UTF-8".to_string()))?;
        let row = R::parse(line).map_err(bad)?;
        if row.step() > last_step {
            break;
        }
        keep += len + 1;
    }
    Ok(Some(keep))
}

/// Reads a whole series back (for the plots at the end of a resumed run, and for tests). A
/// torn last line (no newline) is skipped; any other line that does not parse is an error.
pub fn read_rows<R: CsvRow>(path: &Path) -> Result<Vec<R>, OutputError> {
    let text = std::fs::read(path).map_err(OutputError::io(path))?;
    let Some(end) = kept_length::<R>(path, &text, u64::MAX)? else {
        return Ok(Vec::new());
    };
    let text = std::str::from_utf8(&text[..end]).expect("kept_length checked UTF-8");
    Ok(text
        .lines()
        .skip(1)
        .map(|line| R::parse(line).expect("kept_length parsed every line"))
        .collect())
}
