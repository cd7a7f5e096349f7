//! Result folders that never lose a user's files.
//!
//! Every command writes its results into a fresh hidden folder beside the target,
//! `.NAME.partial-PID-K`, and only then puts it in place. The rules (see docs/outputs.md):
//!
//! - **Ownership.** Every result folder holds a marker file, [`MARKER`], with the program's
//!   version and the list of files it wrote. A folder is replaced only if it is empty, or if it
//!   has a marker and holds nothing but the files the marker lists. Anything else is refused
//!   before the run starts ([`OutputError::Foreign`]), as is a folder that holds one of the
//!   run's input files, the current folder or one of its parents, a symbolic link or a file.
//! - **Atomic swap.** On Linux the new folder and the old one are exchanged in one
//!   `renameat2(RENAME_EXCHANGE)` call, so at every instant the target holds either the
//!   complete old results or the complete new ones; the old ones are then deleted. Where the
//!   file system cannot exchange, the old folder is renamed aside first (`.NAME.old-PID-K`),
//!   the new one renamed in, the old one deleted; a run killed between the two renames leaves
//!   the old results aside, and the next run into the same place puts them back.
//! - **Interrupts.** [`remove_partials`] deletes the partial folders of this process; the
//!   binary calls it on SIGINT and SIGTERM. Partial and set-aside folders of processes that no
//!   longer exist are removed (or restored) by the next run into the same place.
//! - **Concurrency.** Two runs into one folder each stage their own partial folder; whichever
//!   commits second wins, whole; neither fails because of the other.

use serde::{Deserialize, Serialize};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use thiserror::Error;

/// Name of the marker file in every result folder.
pub const MARKER: &str = ".retarder-results.json";

/// What the marker file holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Marker {
    /// Always `"retarder"`.
    pub written_by: String,
    /// The program's version.
    pub version: String,
    /// Every file the program wrote into the folder, relative to it, `/`-separated.
    pub files: Vec<String>,
}

/// Why a result folder cannot be used or written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The folder holds files this program did not write.
    #[error("--out {dir} holds files not written by retarder ({}); choose an empty or new folder", listing(.files))]
    Foreign {
        /// The folder.
        dir: String,
        /// Some of the foreign files (relative paths).
        files: Vec<String>,
    },
    /// The folder holds an input of this run.
    #[error("--out {dir} holds the input file {input}; choose another folder")]
    HoldsInput {
        /// The folder.
        dir: String,
        /// The input file.
        input: String,
    },
    /// The folder is the current folder or one of its parents.
    #[error("--out {dir} is the current folder or one of its parents; choose a new folder inside it")]
    Ancestor {
        /// The folder.
        dir: String,
    },
    /// The path exists and is not a folder (or is a symbolic link).
    #[error("--out {dir} is {what}, not a folder; choose a new folder")]
    NotAFolder {
        /// The path.
        dir: String,
        /// "a file", "a symbolic link".
        what: &'static str,
    },
    /// The folder cannot be made or written here (permissions, a read-only file system, a
    /// file in the way).
    #[error("--out {dir} cannot be written: {reason}; choose a folder you can write to")]
    Unwritable {
        /// The folder.
        dir: String,
        /// What failed.
        reason: String,
    },
    /// A file-system operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The path involved.
        path: String,
        /// The cause.
        source: io::Error,
    },
}

impl OutputError {
    /// Whether the folder was refused (bad input: exit code 2) rather than a write failing.
    pub fn is_refusal(&self) -> bool {
        !matches!(self, OutputError::Io { .. })
    }
}

fn listing(files: &[String]) -> String {
    const SHOW: usize = 4;
    let mut s = files.iter().take(SHOW).cloned().collect::<Vec<_>>().join(", ");
    if files.len() > SHOW {
        s.push_str(&format!(", … {} more", files.len() - SHOW));
    }
    s
}

/// The folder a target is made in, and the target's name.
fn parent_and_name(target: &Path) -> (PathBuf, String) {
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    (parent, name)
}

/// A failure to make a folder in `parent` for `target`, named by the user's folder.
fn unwritable<'a>(target: &'a Path, parent: &'a Path) -> impl FnOnce(io::Error) -> OutputError + 'a {
    move |e| OutputError::Unwritable {
        dir: target.display().to_string(),
        reason: format!("cannot make a folder in {}: {e}", parent.display()),
    }
}

/// Whether a result folder can be made at `target`: [`check_target`], then its parent made
/// (as the run would) and a folder made and removed in it, so that a folder that cannot be
/// written is refused before anything runs.
pub fn check_writable(target: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
    check_target(target, inputs)?;
    let (parent, name) = parent_and_name(target);
    fs::create_dir_all(&parent).map_err(unwritable(target, &parent))?;
    let probe = parent.join(format!(".{name}.probe-{}", std::process::id()));
    fs::create_dir(&probe).map_err(unwritable(target, &parent))?;
    fs::remove_dir(&probe).map_err(io_err(&probe))
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.display().to_string(), source }
}

/// All files below `dir`, relative, `/`-separated, sorted (symbolic links count as files).
fn files_below(dir: &Path) -> io::Result<Vec<String>> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) -> io::Result<()> {
        for entry in fs::read_dir(dir)? {
            let entry = entry?;
            let ty = entry.file_type()?;
            let path = entry.path();
            if ty.is_dir() {
                walk(root, &path, out)?;
            } else {
                let rel = path.strip_prefix(root).unwrap_or(&path);
                out.push(rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/"));
            }
        }
        Ok(())
    }
    let mut out = vec![];
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

/// The marker of a folder, if it has a readable one.
pub fn read_marker(dir: &Path) -> Option<Marker> {
    let text = fs::read_to_string(dir.join(MARKER)).ok()?;
    let m: Marker = serde_json::from_str(&text).ok()?;
    (m.written_by == "retarder").then_some(m)
}

/// Checks that `target` may receive a command's results (see the module docs); `inputs` are
/// the files the run reads (scenario, route, signal tables).
pub fn check_target(target: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
    let shown = target.display().to_string();
    let meta = match fs::symlink_metadata(target) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        // A file in the way of its path, a folder that may not be read: not a folder to use.
        Err(e) => return Err(OutputError::Unwritable { dir: shown, reason: e.to_string() }),
        Ok(m) => m,
    };
    if meta.file_type().is_symlink() {
        return Err(OutputError::NotAFolder { dir: shown, what: "a symbolic link" });
    }
    if !meta.is_dir() {
        return Err(OutputError::NotAFolder { dir: shown, what: "a file" });
    }
    let canon = fs::canonicalize(target).map_err(io_err(target))?;
    let present = files_below(target).map_err(io_err(target))?;
    let marker = read_marker(target);
    let foreign: Vec<String> =
        present.into_iter().filter(|f| !marker.as_ref().is_some_and(|m| f == MARKER || m.files.contains(f))).collect();
    if !foreign.is_empty() {
        return Err(OutputError::Foreign { dir: shown, files: foreign });
    }
    for input in inputs {
        if let Ok(c) = fs::canonicalize(input) {
            if c.starts_with(&canon) {
                return Err(OutputError::HoldsInput { dir: shown, input: input.display().to_string() });
            }
        }
    }
    // Replacing the current folder would leave the user's shell in a deleted folder.
    if let Ok(cwd) = std::env::current_dir().and_then(fs::canonicalize) {
        if cwd.starts_with(&canon) {
            return Err(OutputError::Ancestor { dir: shown });
        }
    }
    Ok(())
}

/// Partial folders of this process, removed on an interrupt; also held while committing so
/// that an interrupt never lands between the renames.
static PARTIALS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn lock_partials() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PARTIALS.lock().unwrap_or_else(|p| p.into_inner())
}

/// Deletes every partial folder of this process (call from a signal handler, then exit).
/// Waits for a commit in progress to finish, so the target stays whole.
pub fn remove_partials() {
    let mut list = lock_partials();
    for p in list.drain(..) {
        let _ = fs::remove_dir_all(&p);
    }
}

/// Whether process `pid` still exists (assumed alive where this cannot be told).
fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        // kill(pid, 0) sends nothing; it fails with ESRCH when there is no such process.
        let Some(p) = i32::try_from(pid).ok().and_then(rustix::process::Pid::from_raw) else { return true };
        !matches!(rustix::process::test_kill_process(p), Err(rustix::io::Errno::SRCH))
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// The kind and owner of a hidden sibling `.NAME.partial-PID-K` / `.NAME.old-PID-K`.
fn sibling_owner(file_name: &str, name: &str) -> Option<(bool, u32)> {
    let rest = file_name.strip_prefix('.')?.strip_prefix(name)?.strip_prefix('.')?;
    let (old, rest) =
        if let Some(r) = rest.strip_prefix("partial-") { (false, r) } else { (true, rest.strip_prefix("old-")?) };
    let pid = rest.split('-').next()?.parse().ok()?;
    Some((old, pid))
}

/// Removes partial folders left by dead processes next to `target`, and puts back old results
/// set aside by a run that died between its two renames (the target is then missing).
fn clean_stale(parent: &Path, name: &str, target: &Path) -> Result<(), OutputError> {
    let Ok(entries) = fs::read_dir(parent) else { return Ok(()) };
    let own = std::process::id();
    let mut stale = vec![];
    for e in entries.flatten() {
        let fname = e.file_name().to_string_lossy().into_owned();
        if let Some((old, pid)) = sibling_owner(&fname, name) {
            let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
            if is_dir && pid != own && !process_alive(pid) {
                stale.push((old, e.path()));
            }
        }
    }
    for (old, path) in stale {
        if old && !target.exists() && read_marker(&path).is_some() {
            fs::rename(&path, target).map_err(io_err(target))?;
        } else {
            fs::remove_dir_all(&path).map_err(io_err(&path))?;
        }
    }
    Ok(())
}

/// Exchanges two existing paths atomically (Linux); `Ok(false)` when the file system or the
/// platform cannot.
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        use rustix::io::Errno;
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => Ok(true),
            Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => Ok(false),
            Err(e) => Err(e.into()),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (a, b);
        Ok(false)
    }
}

fn is_taken(e: &io::Error) -> bool {
    // rename onto an existing non-empty folder.
    e.kind() == io::ErrorKind::AlreadyExists
        || e.kind() == io::ErrorKind::DirectoryNotEmpty
        || cfg!(unix) && e.raw_os_error() == Some(39)
}

/// A result folder being written; [`Staging::commit`] puts it in place.
pub struct Staging {
    tmp: PathBuf,
    target: PathBuf,
    parent: PathBuf,
    name: String,
    inputs: Vec<PathBuf>,
}

impl Staging {
    /// Starts writing a result folder that will replace `target` (checked by
    /// [`check_target`] with no input files; the binary checks with its inputs before a run).
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        Self::with_inputs(target, &[])
    }

    /// As [`Staging::new`], refusing a target that holds any of `inputs`.
    pub fn with_inputs(target: &Path, inputs: &[PathBuf]) -> Result<Self, OutputError> {
        check_target(target, inputs)?;
        let (parent, name) = parent_and_name(target);
        fs::create_dir_all(&parent).map_err(unwritable(target, &parent))?;
        clean_stale(&parent, &name, target)?;
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = parent.join(format!(".{name}.partial-{}-{k}", std::process::id()));
        let mut list = lock_partials();
        fs::create_dir(&tmp).map_err(unwritable(target, &parent))?;
        list.push(tmp.clone());
        drop(list);
        Ok(Self { tmp, target: target.to_path_buf(), parent, name, inputs: inputs.to_vec() })
    }

    /// Path of a file inside the staging folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// The staging folder (for writers that make their own file names).
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// Writes the marker and replaces the target with the staged folder (module docs).
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        let files = files_below(&self.tmp).map_err(io_err(&self.tmp))?;
        let marker = Marker { written_by: "retarder".into(), version: env!("CARGO_PKG_VERSION").into(), files };
        crate::write::write_json(&self.tmp.join(MARKER), &marker).map_err(io_err(&self.tmp))?;
        let mut list = lock_partials();
        // The target may have changed while this run worked: check it again.
        check_target(&self.target, &self.inputs)?;
        let result = self.swap();
        list.retain(|p| p != &self.tmp);
        if self.tmp.exists() {
            let _ = fs::remove_dir_all(&self.tmp);
        }
        drop(list);
        result.map(|()| self.target.clone())
    }

    fn swap(&self) -> Result<(), OutputError> {
        let id = std::process::id();
        for attempt in 0..64 {
            if !self.target.exists() {
                match fs::rename(&self.tmp, &self.target) {
                    Ok(()) => return Ok(()),
                    // Another run committed in between: go round and replace its results.
                    Err(e) if is_taken(&e) => continue,
                    Err(e) => return Err(io_err(&self.target)(e)),
                }
            }
            match exchange(&self.tmp, &self.target) {
                // The old results now sit at the partial path; commit() deletes them.
                Ok(true) => return Ok(()),
                Ok(false) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                Err(e) => return Err(io_err(&self.target)(e)),
            }
            let aside = self.parent.join(format!(".{}.old-{id}-{attempt}", self.name));
            match fs::rename(&self.target, &aside) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                Err(e) => return Err(io_err(&self.target)(e)),
            }
            match fs::rename(&self.tmp, &self.target) {
                Ok(()) => {
                    let _ = fs::remove_dir_all(&aside);
                    return Ok(());
                }
                Err(e) if is_taken(&e) => {
                    let _ = fs::remove_dir_all(&aside);
                    continue;
                }
                Err(e) => {
                    let _ = fs::rename(&aside, &self.target);
                    return Err(io_err(&self.target)(e));
                }
            }
        }
        Err(OutputError::Io {
            path: self.target.display().to_string(),
            source: io::Error::other("other runs kept replacing the folder; gave up after 64 attempts"),
        })
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Not committed (an error on the way): remove the partial folder.
        let mut list = lock_partials();
        if list.contains(&self.tmp) {
            let _ = fs::remove_dir_all(&self.tmp);
            list.retain(|p| p != &self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stage(target: &Path, files: &[(&str, &str)]) -> Result<PathBuf, OutputError> {
        let s = Staging::new(target)?;
        for (n, body) in files {
            fs::write(s.file(n), body).unwrap();
        }
        s.commit()
    }

    #[test]
    fn a_users_file_is_never_replaced() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        let e = stage(&dir, &[("a.csv", "1")]).unwrap_err();
        assert!(e.is_refusal() && e.to_string().contains("notes.txt"), "{e}");
        assert_eq!(fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
        // No partial folder is left behind.
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_result_folder_is_replaced_whole_and_a_file_added_by_hand_protects_it() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        stage(&dir, &[("a.csv", "old"), ("b.json", "old")]).unwrap();
        assert_eq!(read_marker(&dir).unwrap().files, vec!["a.csv", "b.json"]);
        stage(&dir, &[("a.csv", "new")]).unwrap();
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "new");
        assert!(!dir.join("b.json").exists(), "the old run's files go with it");
        fs::write(dir.join("mine.txt"), "x").unwrap();
        let e = stage(&dir, &[("a.csv", "newer")]).unwrap_err();
        assert!(e.to_string().contains("mine.txt"), "{e}");
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "new");
    }

    #[test]
    fn inputs_ancestors_files_and_links_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        stage(&dir, &[("a.csv", "1")]).unwrap();
        let input = dir.join("a.csv");
        let e = check_target(&dir, &[input]).unwrap_err();
        assert!(matches!(e, OutputError::HoldsInput { .. }), "{e}");
        let e = check_target(&dir.join("a.csv"), &[]).unwrap_err();
        assert!(matches!(e, OutputError::NotAFolder { what: "a file", .. }), "{e}");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&dir, tmp.path().join("link")).unwrap();
            let e = check_target(&tmp.path().join("link"), &[]).unwrap_err();
            assert!(matches!(e, OutputError::NotAFolder { what: "a symbolic link", .. }), "{e}");
        }
    }

    #[test]
    fn stale_partials_of_dead_processes_are_removed_and_set_aside_results_restored() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        // PID 2^22 + 7 is above Linux's default pid_max (2^22): no such process.
        let dead = 4_194_311u32;
        let partial = tmp.path().join(format!(".res.partial-{dead}-0"));
        fs::create_dir(&partial).unwrap();
        fs::write(partial.join("big.csv"), "x").unwrap();
        // A run that died between its two renames: the old results are aside, res is missing.
        stage(&tmp.path().join("elsewhere"), &[("a.csv", "old results")]).unwrap();
        let aside = tmp.path().join(format!(".res.old-{dead}-0"));
        fs::rename(tmp.path().join("elsewhere"), &aside).unwrap();
        let s = Staging::new(&dir).unwrap();
        assert!(!partial.exists(), "the dead run's partial folder is gone");
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "old results", "restored before the new run");
        drop(s);
        // A live process's partial folder (this one's PID, another counter) is left alone.
        let live = tmp.path().join(format!(".res.partial-{}-999999", std::process::id()));
        fs::create_dir(&live).unwrap();
        let _s = Staging::new(&dir).unwrap();
        assert!(live.exists());
    }

    #[test]
    fn concurrent_commits_leave_one_whole_result() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("res");
        let threads: Vec<_> = (0..8)
            .map(|k| {
                let dir = dir.clone();
                std::thread::spawn(move || {
                    let body = format!("run {k}");
                    stage(&dir, &[("a.csv", &body), ("b.csv", &body)]).unwrap();
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        let a = fs::read_to_string(dir.join("a.csv")).unwrap();
        assert_eq!(a, fs::read_to_string(dir.join("b.csv")).unwrap(), "both files from the same run");
        let left: Vec<_> = fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 1, "only the result folder remains: {left:?}");
    }
}
