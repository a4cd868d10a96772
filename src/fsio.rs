//! Atomic output files: every file is written to a temporary sibling and renamed into place,
//! so a failed or interrupted run never leaves a half-written result behind; and output sets
//! ([`OutputSet`]) that appear complete or not at all.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically (temp file in the same directory + fsync + rename).
/// Parent directories are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if ABORTING.load(std::sync::atomic::Ordering::SeqCst) {
        // The signal handler is removing the staging folder: do not recreate it.
        return Err(io::Error::new(
            io::ErrorKind::Interrupted,
            "interrupted by a signal",
        ));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir)?;
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name")
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// [`write_atomic`] for text.
pub fn write_atomic_str(path: &Path, text: &str) -> io::Result<()> {
    write_atomic(path, text.as_bytes())
}

/// Error type for output writing that keeps the path.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: io::Error,
}

/// [`write_atomic`] with the path attached to the error.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic(path, bytes).map_err(|source| WriteError {
        path: path.to_path_buf(),
        source,
    })
}

/// File name of the manifest that marks a complete output set (written last, inside the set).
pub const MANIFEST: &str = "manifest.json";

/// Format tag of [`MANIFEST`].
pub const MANIFEST_FORMAT: &str = "gearfe-output-set/1";

/// Why an output folder cannot be used, found before any work is done.
#[derive(Debug, thiserror::Error)]
pub enum OutputSetError {
    #[error("cannot use --out {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
    #[error(
        "--out {path} holds {what} that no earlier gearfe run wrote ({first}); gearfe replaces \
         its output folder as a whole, so it only replaces a new, empty or gearfe-written folder: \
         choose another --out or remove that folder"
    )]
    Foreign {
        path: PathBuf,
        what: String,
        first: String,
    },
}

impl From<WriteError> for OutputSetError {
    fn from(e: WriteError) -> Self {
        OutputSetError::Io {
            path: e.path,
            source: e.source,
        }
    }
}

/// A set of output files that appears complete or not at all.
///
/// Every file is written into a staging folder beside the final one
/// (`.NAME.gearfe-staging-PID`); [`OutputSet::commit`] writes [`MANIFEST`] into it last and
/// then swaps the staging folder with the final one in one `renameat2(RENAME_EXCHANGE)` (Linux),
/// so a reader sees either the earlier set, untouched, or the complete new one; never a mix. An
/// interrupted run leaves the earlier set and at most a staging folder (removed on SIGINT/SIGTERM
/// by [`install_signal_cleanup`], on an error by `Drop`, after a SIGKILL by the next run).
#[derive(Debug)]
pub struct OutputSet {
    final_dir: PathBuf,
    staging: PathBuf,
    command: String,
    committed: bool,
}

/// Set by the signal handler: writers stop creating files from then on.
static ABORTING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Staging folders of this process, removed by the signal handler.
static ACTIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn lock_active() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    ACTIVE.lock().unwrap_or_else(|p| p.into_inner())
}

impl OutputSet {
    /// Check that `dir` can take a new set (creatable, writable, and new, empty or written by
    /// an earlier gearfe run) and create the staging folder. Call it before any work so a bad
    /// `--out` costs nothing.
    pub fn begin(dir: &Path, command: &str) -> Result<OutputSet, OutputSetError> {
        let io_err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| OutputSetError::Io { path, source }
        };
        let name = dir
            .file_name()
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| OutputSetError::Io {
                path: dir.to_path_buf(),
                source: io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "the output folder needs a name of its own (not `.`, `..` or a root)",
                ),
            })?
            .to_string_lossy()
            .to_string();
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(io_err(&parent))?;
        if dir.exists() {
            if !dir.is_dir() {
                return Err(OutputSetError::Io {
                    path: dir.to_path_buf(),
                    source: io::Error::new(io::ErrorKind::AlreadyExists, "it is a file"),
                });
            }
            check_replaceable(dir)?;
        }
        remove_stale_staging(&parent, &name);
        let staging = parent.join(format!(".{name}.gearfe-staging-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(io_err(&staging))?;
        }
        fs::create_dir(&staging).map_err(io_err(&staging))?;
        // A probe file: a read-only folder fails here, not after the solve.
        let probe = staging.join(".probe");
        fs::write(&probe, b"").map_err(io_err(&staging))?;
        let _ = fs::remove_file(&probe);
        lock_active().push(staging.clone());
        Ok(OutputSet {
            final_dir: dir.to_path_buf(),
            staging,
            command: command.to_string(),
            committed: false,
        })
    }

    /// [`begin`](Self::begin) for `gearfe COMMAND INPUT [--out OUT]`: OUT, or by default
    /// `out/<command>/<input stem>`.
    pub fn for_command(
        out: Option<&Path>,
        command: &str,
        input: &Path,
    ) -> Result<OutputSet, OutputSetError> {
        let dir = out.map_or_else(|| default_out(command, input), Path::to_path_buf);
        OutputSet::begin(&dir, &format!("gearfe {command} {}", input.display()))
    }

    /// Where the files of this set are written until [`commit`](Self::commit).
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where the set will be once committed.
    pub fn final_dir(&self) -> &Path {
        &self.final_dir
    }

    /// A path inside the staging folder as the user will find it once committed.
    pub fn shown(&self, p: &Path) -> PathBuf {
        p.strip_prefix(&self.staging)
            .map_or_else(|_| p.to_path_buf(), |r| self.final_dir.join(r))
    }

    /// Write the manifest and put the set in place of any earlier one. Returns the file list
    /// (relative paths, sorted).
    pub fn commit(mut self) -> Result<Vec<String>, WriteError> {
        let mut files = Vec::new();
        list_files(&self.staging, Path::new(""), &mut files).map_err(|source| WriteError {
            path: self.staging.clone(),
            source,
        })?;
        files.retain(|f| f != MANIFEST);
        files.sort();
        let manifest = serde_json::json!({
            "format": MANIFEST_FORMAT,
            "command": self.command,
            "gearfe_version": env!("CARGO_PKG_VERSION"),
            "completed": true,
            "files": files,
        });
        let text = serde_json::to_string_pretty(&manifest).unwrap_or_default();
        write_file(&self.staging.join(MANIFEST), text.as_bytes())?;
        // Held through the swap: a signal arriving now waits, then removes only the staging
        // path, which holds the earlier set once swapped.
        let mut active = lock_active();
        let swapped = if self.final_dir.exists() {
            exchange(&self.staging, &self.final_dir)
        } else {
            fs::rename(&self.staging, &self.final_dir).map(|_| false)
        };
        let res = match swapped {
            Ok(true) => {
                let _ = fs::remove_dir_all(&self.staging);
                Ok(())
            }
            Ok(false) => Ok(()),
            Err(source) => Err(WriteError {
                path: self.final_dir.clone(),
                source,
            }),
        };
        active.retain(|p| p != &self.staging);
        drop(active);
        self.committed = res.is_ok();
        if res.is_err() {
            let _ = fs::remove_dir_all(&self.staging);
            self.committed = true;
        }
        res.map(|_| files)
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
            lock_active().retain(|p| p != &self.staging);
        }
    }
}

/// `dir` may be replaced: empty, or every entry is listed in its manifest.
fn check_replaceable(dir: &Path) -> Result<(), OutputSetError> {
    let io_err = |source| OutputSetError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut present = Vec::new();
    list_files(dir, Path::new(""), &mut present).map_err(io_err)?;
    if present.is_empty() {
        return Ok(());
    }
    let listed: Vec<String> = fs::read_to_string(dir.join(MANIFEST))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .filter(|v| v["format"] == MANIFEST_FORMAT)
        .and_then(|v| {
            v["files"].as_array().map(|a| {
                a.iter()
                    .filter_map(|f| f.as_str().map(str::to_string))
                    .collect()
            })
        })
        .ok_or_else(|| OutputSetError::Foreign {
            path: dir.to_path_buf(),
            what: format!("{} file(s)", present.len()),
            first: format!("no {MANIFEST}; e.g. {}", present[0]),
        })?;
    let foreign: Vec<&String> = present
        .iter()
        .filter(|f| f.as_str() != MANIFEST && !listed.contains(f))
        .collect();
    match foreign.first() {
        None => Ok(()),
        Some(f) => Err(OutputSetError::Foreign {
            path: dir.to_path_buf(),
            what: format!("{} file(s)", foreign.len()),
            first: format!("not in its {MANIFEST}: {f}"),
        }),
    }
}

/// Relative paths of every file below `dir` (folders recursed, `/`-separated).
fn list_files(dir: &Path, rel: &Path, out: &mut Vec<String>) -> io::Result<()> {
    for e in fs::read_dir(dir.join(rel))? {
        let e = e?;
        let r = rel.join(e.file_name());
        if e.file_type()?.is_dir() {
            list_files(dir, &r, out)?;
        } else {
            out.push(r.to_string_lossy().replace('\\', "/"));
        }
    }
    Ok(())
}

/// Staging folders for `name` left by runs that were killed (their process is gone).
fn remove_stale_staging(parent: &Path, name: &str) {
    let prefix = format!(".{name}.gearfe-staging-");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let f = e.file_name().to_string_lossy().to_string();
        let Some(pid) = f.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

#[cfg(target_os = "linux")]
fn process_alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

#[cfg(not(target_os = "linux"))]
fn process_alive(_pid: u32) -> bool {
    // Without /proc a stale folder is kept (it is only a marker).
    true
}

/// Swap `a` and `b` atomically; returns true when swapped. Where the kernel or file system
/// cannot (non-Linux, EINVAL), `b` is moved aside first: a kill between the two renames then
/// leaves the earlier set in the staging path and no final folder, never a mix.
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let ca = CString::new(a.as_os_str().as_bytes())?;
        let cb = CString::new(b.as_os_str().as_bytes())?;
        // SAFETY: two valid NUL-terminated paths; renameat2 only reads them.
        let rc = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        if rc == 0 {
            return Ok(true);
        }
        let e = io::Error::last_os_error();
        if !matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
            return Err(e);
        }
    }
    let old = a.with_file_name(format!(
        "{}.old",
        a.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default()
    ));
    fs::rename(b, &old)?;
    fs::rename(a, b)?;
    fs::rename(&old, a)?;
    Ok(true)
}

/// Remove this process' staging folders on SIGINT, SIGTERM or SIGHUP, then exit with 128 +
/// the signal number, as a shell reports it. For binaries: call once at start-up.
pub fn install_signal_cleanup() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                ABORTING.store(true, std::sync::atomic::Ordering::SeqCst);
                // Held until exit: no commit can start. A writer that passed the ABORTING
                // check just before may still add a file, so removal is retried.
                let active = lock_active();
                for p in active.iter() {
                    for _ in 0..10 {
                        let _ = fs::remove_dir_all(p);
                        if !p.exists() {
                            break;
                        }
                        std::thread::sleep(std::time::Duration::from_millis(10));
                    }
                }
                eprintln!(
                    "gearfe: interrupted by signal {sig}; the unfinished output set was discarded"
                );
                std::process::exit(128 + sig);
            }
        });
    }
}

/// The default output folder: `out/<command>/<input stem>`, never inside the input's folder.
pub fn default_out(command: &str, input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "input".into());
    PathBuf::from("out").join(command).join(stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("gearfe-fsio-{}", std::process::id()));
        let p = dir.join("sub/out.txt");
        write_atomic_str(&p, "first").unwrap();
        write_atomic_str(&p, "second").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "second");
        let n = fs::read_dir(p.parent().unwrap()).unwrap().count();
        assert_eq!(n, 1, "temporary file left behind");
        let _ = fs::remove_dir_all(&dir);
    }
}
