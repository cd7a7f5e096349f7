//! Writing results: `timeseries.csv`, `summary.json`, `scenario.json`, all or nothing.
//!
//! Files are written into a fresh temporary folder beside the target, which then replaces
//! the target folder, so an interrupted or failed write never leaves half a result.

use retarder_core::sim::TimeSeries;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes a time series as CSV (header row of column names, one row per output time).
pub fn write_csv(path: &Path, s: &TimeSeries) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 16, fs::File::create(path)?);
    writeln!(w, "{}", s.columns.join(","))?;
    let mut line = String::with_capacity(32 * s.columns.len());
    for i in 0..s.len() {
        line.clear();
        for (j, v) in s.row(i).iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            use std::fmt::Write as _;
            // Shortest representation that round-trips; outputs never hold NaN (the solver
            // refuses non-finite states), infinities are written as such.
            let _ = write!(line, "{v}");
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}

/// Writes a JSON value, pretty-printed.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    serde_json::to_writer_pretty(&mut w, value).map_err(io::Error::other)?;
    writeln!(w)?;
    w.flush()
}

/// A folder being written; `commit` moves it into place.
pub struct Staging {
    tmp: PathBuf,
    target: PathBuf,
}

impl Staging {
    /// Starts writing a result folder that will replace `target`.
    pub fn new(target: &Path) -> io::Result<Self> {
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        fs::create_dir_all(parent)?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(&tmp)?;
        Ok(Self { tmp, target: target.to_path_buf() })
    }

    /// Path of a file inside the staging folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Replaces the target folder with the staged one.
    pub fn commit(self) -> io::Result<PathBuf> {
        if self.target.exists() {
            fs::remove_dir_all(&self.target)?;
        }
        fs::rename(&self.tmp, &self.target)?;
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Not committed (an error on the way): remove the partial folder.
        if self.tmp.exists() {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}
