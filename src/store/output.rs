//! Output paths that never lose a user's file.
//!
//! Every file gaitmap writes goes through an [`Output`], checked before any work starts:
//!
//! - an output that is the same file as one of the command's inputs is refused;
//! - a regular file is replaced atomically (a temporary file beside it, fsynced, renamed over
//!   it) and keeps its permissions; a read-only one is replaced only with `--force`;
//! - a symbolic link is followed: the file it points to is replaced, the link stays;
//! - a FIFO or character device (`/dev/null`) is written through, never renamed over; map
//!   files, which are written in place and renamed, refuse them;
//! - [`Output::stdout`] (the CLI's `-`, and `/dev/stdout` however spelt or linked) is this
//!   process's standard output, written through its descriptor;
//! - any other path to a descriptor (/dev/fd/N, /proc/PID/fd/N) open on a regular file is
//!   refused, since reopening it by name and renaming over it would replace that file;
//! - folders, sockets and block devices are refused.
//!
//! Temporary files are named `.gaitmap-PID@HOST@RANDOM.tmp`. A process killed with SIGKILL
//! (or a power loss) cannot remove its own; the next gaitmap run that writes into the same
//! folder removes those whose process, on this host, no longer exists. Files of other hosts
//! (a shared cluster file system) are left alone.

use crate::{Error, Result};
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// A checked output path; see the module docs for the rules.
#[derive(Debug)]
pub struct Output {
    given: PathBuf,
    target: Target,
}

#[derive(Debug)]
enum Target {
    /// A regular file (or a new path) replaced by rename; `mode` is the file's once written:
    /// that of the file it replaces, or for a new file what the umask allows.
    Replace { path: PathBuf, mode: u32 },
    /// A FIFO or character device, written through.
    Stream { path: PathBuf, what: &'static str },
    /// `-`: this process's standard output, written through whatever it is (a pipe, a
    /// terminal, a file the shell opened).
    Stdout,
}

/// The name of standard output in errors; a closed pipe there is a quiet stop (the CLI).
pub const STDOUT: &str = "<stdout>";

impl Output {
    /// Check `given` as the output of a command that reads `inputs`; `force` allows replacing
    /// a read-only file.
    pub fn new(given: &Path, inputs: &[&Path], force: bool) -> Result<Output> {
        let bad = |msg: String| Error::Input { path: given.to_path_buf(), msg };
        if let Some(d) = descriptor(given) {
            // Reopening a descriptor's file by name and renaming over it would replace a
            // redirected file (`-o /dev/stdout >> log`) instead of writing to it.
            let whose = if d.own { String::new() } else { format!(" of process {}", d.pid) };
            match (d.fd, std::fs::metadata(given)) {
                (Some(1), _) if d.own => return Self::stdout_named(given, inputs),
                (Some(fd), Ok(m)) if m.is_file() => {
                    return Err(bad(format!(
                        "is descriptor {fd}{whose}, open on a regular file, which gaitmap would replace \
                         rather than write to; name the file itself"
                    )));
                }
                // A pipe, terminal or device: written through below.
                (Some(_), Ok(_)) => {}
                (fd, _) => {
                    let fd = fd.map_or_else(|| "a descriptor".to_string(), |fd| format!("descriptor {fd}"));
                    return Err(bad(format!("names {fd}{whose} that is not open")));
                }
            }
        }
        if given.as_os_str().to_string_lossy().ends_with('/') {
            return Err(bad("names a folder; give a file name".into()));
        }
        // A FIFO or device reached through links the kernel resolves itself (/dev/stderr →
        // /proc/self/fd/2 → a pipe) is written through the given path.
        if let Some(what @ ("a FIFO" | "a character device")) =
            std::fs::metadata(given).ok().and_then(|m| special_kind(&m))
        {
            let out = Output { given: given.to_path_buf(), target: Target::Stream { path: given.to_path_buf(), what } };
            out.check_not_input(inputs)?;
            return Ok(out);
        }
        let path = resolve_links(given)?;
        let target = match std::fs::metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let dir = parent_of(&path);
                if !dir.is_dir() {
                    return Err(bad(format!("the folder {} does not exist", dir.display())));
                }
                takes_files(dir).map_err(bad)?;
                Target::Replace { path, mode: 0o666 & !umask() }
            }
            Err(e) => return Err(Error::io(given, e)),
            Ok(m) => {
                let kind = special_kind(&m);
                match kind {
                    Some(what @ ("a FIFO" | "a character device")) => Target::Stream { path, what },
                    Some(what) => return Err(bad(format!("is {what}; refusing to write to it"))),
                    None if m.is_dir() => return Err(bad("is a folder; give a file name".into())),
                    None => {
                        takes_files(parent_of(&path)).map_err(bad)?;
                        if !writable(&path, &m) && !force {
                            return Err(bad("is read-only; pass --force to replace it".into()));
                        }
                        Target::Replace { path, mode: mode_of(&m) }
                    }
                }
            }
        };
        let out = Output { given: given.to_path_buf(), target };
        out.check_not_input(inputs)?;
        Ok(out)
    }

    /// This process's standard output, whatever it is (the CLI's `-`, and `/dev/stdout`):
    /// written through its descriptor, so `>> log` appends; never the same file as an input
    /// (`-o - >> input` is refused); refused by map files.
    pub fn stdout(inputs: &[&Path]) -> Result<Output> {
        Self::stdout_named(Path::new("-"), inputs)
    }

    /// [`Output::stdout`] as the user named it (`-`, or a spelling of /dev/stdout).
    fn stdout_named(given: &Path, inputs: &[&Path]) -> Result<Output> {
        let out = Output { given: given.to_path_buf(), target: Target::Stdout };
        out.check_not_input(inputs)?;
        Ok(out)
    }

    /// Whether standard output can be written: one opened for reading only (`1< file`) takes
    /// nothing, and Rust's own stdout would report that as success; nor does one that was
    /// closed when the process started ([`record_stdout_at_start`]).
    fn check_stdout_writable(&self) -> Result<()> {
        if STDOUT_CLOSED.load(Ordering::Relaxed) {
            return Err(Error::Input {
                path: self.given.clone(),
                msg: "is closed (>&-); nothing could be written".into(),
            });
        }
        #[cfg(unix)]
        if rustix::fs::fcntl_getfl(std::io::stdout())
            .is_ok_and(|f| f & rustix::fs::OFlags::ACCMODE == rustix::fs::OFlags::RDONLY)
        {
            return Err(Error::Input { path: self.given.clone(), msg: "is open for reading only".into() });
        }
        Ok(())
    }

    /// Whether this is [`Output::stdout`].
    pub fn is_stdout(&self) -> bool {
        matches!(self.target, Target::Stdout)
    }

    /// Refuse two outputs of one command that name the same file (the second would silently
    /// replace the first), or that are both standard output (the two would be interleaved
    /// there); FIFOs and devices may be shared.
    pub fn check_distinct(outputs: &[&Output]) -> Result<()> {
        let mut stdout = outputs.iter().filter(|o| o.is_stdout());
        if let (Some(first), Some(second)) = (stdout.next(), stdout.next()) {
            return Err(Error::Input {
                path: second.given.clone(),
                msg: format!("is standard output, as is the output {}; give one of them a file", first.given.display()),
            });
        }
        let files: Vec<&Output> = outputs.iter().copied().filter(|o| !o.is_stream()).collect();
        for (i, a) in files.iter().enumerate() {
            for b in &files[..i] {
                let (pa, pb) = (a.target_path(), b.target_path());
                let same = same_file(pa, pb) || absolute(pa).ok() == absolute(pb).ok();
                if same {
                    return Err(Error::Input {
                        path: a.given.clone(),
                        msg: format!("is also the output {}; give each output its own path", b.given.display()),
                    });
                }
            }
        }
        Ok(())
    }

    /// Whether the output is a FIFO, a device or standard output, written through without a
    /// temporary file.
    pub fn is_stream(&self) -> bool {
        matches!(self.target, Target::Stream { .. } | Target::Stdout)
    }

    /// The file written: standard output by what it is open on (Linux names it /dev/stdout).
    fn target_path(&self) -> &Path {
        match &self.target {
            Target::Replace { path, .. } | Target::Stream { path, .. } => path,
            Target::Stdout => Path::new("/dev/stdout"),
        }
    }

    /// Refuse an output that would lose what is written to it or through it: standard output
    /// that cannot be written, a file that standard output is open on too (`-o plan.json >>
    /// plan.json` would take the printed lines into the file it replaces), or an input.
    fn check_not_input(&self, inputs: &[&Path]) -> Result<()> {
        let path = self.target_path();
        match self.target {
            Target::Stdout => self.check_stdout_writable()?,
            Target::Replace { .. } if same_file(path, Path::new("/dev/stdout")) => {
                return Err(Error::Input {
                    path: self.given.clone(),
                    msg: "is also where standard output goes; redirect standard output elsewhere or choose another \
                          output"
                        .into(),
                });
            }
            _ => {}
        }
        for input in inputs {
            if same_file(path, input) {
                return Err(Error::Input {
                    path: self.given.clone(),
                    msg: format!("is the same file as the input {}; choose another output", input.display()),
                });
            }
        }
        Ok(())
    }

    /// Write `bytes` as the whole output.
    pub fn write(&self, bytes: &[u8]) -> Result<()> {
        match &self.target {
            Target::Stream { path, .. } => {
                let mut f = OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
                f.write_all(bytes).map_err(|e| Error::io(path, e))
            }
            Target::Stdout => {
                let mut out = std::io::stdout().lock();
                out.write_all(bytes).and_then(|()| out.flush()).map_err(|e| Error::io(STDOUT, e))
            }
            Target::Replace { path, mode } => {
                let tmp = temp_file_in(parent_of(path), *mode)?;
                let io = |e| Error::io(path, e);
                tmp.as_file().write_all(bytes).map_err(io)?;
                self.publish(tmp)
            }
        }
    }

    /// A temporary file beside the destination, for writers that stream and seek; refuses
    /// FIFOs and devices. Publish it with [`Output::publish`].
    pub fn temp_file(&self) -> Result<tempfile::NamedTempFile> {
        match &self.target {
            Target::Replace { path, mode } => temp_file_in(parent_of(path), *mode),
            Target::Stream { what, .. } => Err(self.not_a_file(what)),
            Target::Stdout => Err(self.not_a_file("standard output")),
        }
    }

    /// Why a map file cannot go to a FIFO or device.
    fn not_a_file(&self, what: &str) -> Error {
        Error::Input {
            path: self.given.clone(),
            msg: format!("is {what}; a map file is written in place and renamed, so give a regular file"),
        }
    }

    /// Rename a complete temporary file from [`Output::temp_file`] over the destination.
    pub fn publish(&self, tmp: tempfile::NamedTempFile) -> Result<()> {
        let Target::Replace { path, mode } = &self.target else {
            unreachable!("temp_file refuses streams");
        };
        let io = |e| Error::io(tmp.path(), e);
        set_mode(tmp.path(), *mode).map_err(io)?;
        tmp.as_file().sync_all().map_err(io)?;
        tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
        Ok(())
    }

    /// The partial file and journal of a resumable writer, beside the destination
    /// (`NAME.partial`, `NAME.journal`); refuses FIFOs and devices as [`Output::temp_file`]
    /// does. They keep their names across runs, so a killed run can be continued.
    pub fn partial_paths(&self) -> Result<(PathBuf, PathBuf)> {
        match &self.target {
            Target::Replace { path, .. } => {
                let with = |ext: &str| {
                    let mut name = path.file_name().unwrap_or_default().to_os_string();
                    name.push(ext);
                    path.with_file_name(name)
                };
                Ok((with(".partial"), with(".journal")))
            }
            Target::Stream { what, .. } => Err(self.not_a_file(what)),
            Target::Stdout => Err(self.not_a_file("standard output")),
        }
    }

    /// Rename the complete partial file `partial` (open as `file`) over the destination, with
    /// the destination's mode, after syncing it; the folder is synced too, so the rename
    /// survives a power loss.
    pub fn publish_partial(&self, partial: &Path, file: &std::fs::File) -> Result<()> {
        let Target::Replace { path, mode } = &self.target else {
            unreachable!("partial_paths refuses streams");
        };
        file.sync_all().map_err(|e| Error::io(partial, e))?;
        // The name must still be this file's: another program may have put a file there.
        if !same_inode(partial, file) {
            return Err(Error::Input {
                path: partial.to_path_buf(),
                msg: "was replaced by another file while gaitmap wrote it; nothing was published".into(),
            });
        }
        std::fs::rename(partial, path).map_err(|e| Error::io(path, e))?;
        // The final mode only once renamed (a partial file stays writable for --resume), and
        // on the open file, not by a path that might have been swapped.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(*mode)).map_err(|e| Error::io(path, e))?;
        }
        #[cfg(not(unix))]
        let _ = mode;
        sync_folder(parent_of(path));
        Ok(())
    }

    /// Refuse, before any work, an output of `bytes` that the destination's file system
    /// cannot hold.
    pub fn ensure_space(&self, bytes: u64) -> Result<()> {
        let Target::Replace { path, .. } = &self.target else { return Ok(()) };
        check_space(&self.given, parent_of(path), bytes)
    }
}

/// A folder written as a whole: checked by [`OutputDir::new`] before any work, then
/// [`OutputDir::begin`] stages files in a temporary folder beside `dest`, which
/// [`StagedDir::publish`] swaps into place once complete.
pub struct OutputDir {
    dest: PathBuf,
    /// Mode of the folder it replaces.
    mode: Option<u32>,
}

impl OutputDir {
    /// Check `dest`: a new path, or with `force` an existing folder that holds nothing but
    /// files `owned` says this command writes (so `--force` never deletes anything else).
    /// `keep` are the command's inputs and other outputs: a folder holding one of them is never
    /// replaced, and neither is the current folder or one above it.
    pub fn new(dest: &Path, keep: &[&Path], force: bool, owned: fn(&str) -> bool) -> Result<OutputDir> {
        let bad = |msg: String| Error::Input { path: dest.to_path_buf(), msg };
        // Without trailing slashes, so that `link/` and `link` mean the same.
        let dest = &dest.components().collect::<PathBuf>();
        let mode = match std::fs::symlink_metadata(dest) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(Error::io(dest, e)),
            Ok(m) if m.file_type().is_symlink() => {
                return Err(bad("is a symbolic link; give the folder's own path".into()));
            }
            Ok(m) if m.is_dir() && force => Some(mode_of(&m)),
            Ok(m) if m.is_dir() => return Err(bad("already exists; remove it or pass --force to replace it".into())),
            Ok(_) => return Err(bad("exists and is not a folder; give a new folder name".into())),
        };
        let dest = absolute(dest).map_err(|e| Error::io(dest, e))?;
        let bad = |msg: String| Error::Input { path: dest.clone(), msg };
        if std::env::current_dir().is_ok_and(|cwd| cwd.starts_with(&dest)) {
            return Err(bad("is the current folder or holds it; give a new folder name".into()));
        }
        for path in keep {
            let Ok(kept) = absolute(path) else { continue };
            if kept == dest {
                return Err(bad(format!("is also the output {}; give each output its own path", path.display())));
            }
            if kept.starts_with(&dest) {
                return Err(bad(format!(
                    "holds {}, which replacing the folder would delete; give another folder",
                    path.display()
                )));
            }
        }
        if mode.is_some() {
            let entries = std::fs::read_dir(&dest).map_err(|e| Error::io(&dest, e))?;
            for entry in entries {
                let entry = entry.map_err(|e| Error::io(&dest, e))?;
                let name = entry.file_name().to_string_lossy().into_owned();
                let file = entry.file_type().is_ok_and(|t| t.is_file());
                if !file || !owned(&name) {
                    return Err(bad(format!(
                        "holds {name}, which this command does not write; --force replaces only a folder of its own \
                         output (remove it yourself)"
                    )));
                }
            }
        }
        let parent = parent_of(&dest);
        if !parent.is_dir() {
            return Err(bad(format!("the folder {} does not exist", parent.display())));
        }
        takes_files(parent).map_err(bad)?;
        Ok(OutputDir { dest, mode })
    }

    /// Start writing: a temporary folder beside the destination.
    pub fn begin(&self) -> Result<StagedDir<'_>> {
        let parent = parent_of(&self.dest);
        sweep_stale(parent);
        let tmp = temp_builder(|b| b.tempdir_in(parent)).map_err(|e| Error::io(parent, e))?;
        Ok(StagedDir { out: self, tmp })
    }
}

/// The files of an [`OutputDir`] being written.
pub struct StagedDir<'a> {
    out: &'a OutputDir,
    tmp: tempfile::TempDir,
}

impl StagedDir<'_> {
    /// Refuse, before any work, a folder of `bytes` that the file system cannot hold.
    pub fn ensure_space(&self, bytes: u64) -> Result<()> {
        check_space(&self.out.dest, self.tmp.path(), bytes)
    }

    /// Where to write the file `name` of the folder (inside the temporary folder).
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp.path().join(name)
    }

    /// The final path of the file `name`, for messages.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.out.dest.join(name)
    }

    /// Swap the complete folder into place. An old folder is exchanged atomically where the
    /// system can (Linux), so the destination never goes missing, and removed afterwards.
    pub fn publish(self) -> Result<()> {
        let dest = &self.out.dest;
        // The final mode (the replaced folder's, or what the umask allows) only now: a
        // read-only folder can be staged and still be replaced.
        let mode = self.out.mode.unwrap_or(0o777 & !umask());
        set_mode(self.tmp.path(), mode).map_err(|e| Error::io(dest, e))?;
        let staged = self.tmp.keep();
        match swap_in(&staged, dest) {
            Ok(Some(old)) => {
                // The replaced folder may be read-only; its owner may still empty it.
                let _ = set_mode(&old, 0o700);
                if let Err(e) = std::fs::remove_dir_all(&old) {
                    let warning =
                        format!("gaitmap: warning: could not remove the replaced folder {}: {e}\n", old.display());
                    let _ = std::io::Write::write_all(&mut std::io::stderr(), warning.as_bytes());
                }
                Ok(())
            }
            Ok(None) => Ok(()),
            Err(e) => {
                let _ = std::fs::remove_dir_all(&staged);
                Err(Error::io(dest, e))
            }
        }
    }
}

/// Put `staged` at `dest`; returns where the replaced folder now is, if there was one.
fn swap_in(staged: &Path, dest: &Path) -> std::io::Result<Option<PathBuf>> {
    if !dest.exists() {
        return std::fs::rename(staged, dest).map(|()| None);
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        renameat_with(CWD, staged, CWD, dest, RenameFlags::EXCHANGE)?;
        Ok(Some(staged.to_path_buf()))
    }
    #[cfg(not(target_os = "linux"))]
    {
        let old = staged.with_extension("old.tmp");
        std::fs::rename(dest, &old)?;
        if let Err(e) = std::fs::rename(staged, dest) {
            let _ = std::fs::rename(&old, dest);
            return Err(e);
        }
        Ok(Some(old))
    }
}

/// Open `path` with `options`, never blocking on a FIFO and, unless `follow_links`, never
/// through a symbolic link; `None` when it is not a regular file. The one way gaitmap opens
/// the files it keeps beside an output (partial files, journals) and the parts it merges.
pub(crate) fn open_regular(
    path: &Path,
    options: &mut OpenOptions,
    follow_links: bool,
) -> std::io::Result<Option<std::fs::File>> {
    #[cfg(unix)]
    {
        use rustix::fs::OFlags;
        use std::os::unix::fs::OpenOptionsExt;
        let flags = if follow_links { OFlags::NONBLOCK } else { OFlags::NONBLOCK | OFlags::NOFOLLOW };
        options.custom_flags(flags.bits() as i32);
    }
    #[cfg(not(unix))]
    let _ = follow_links;
    let file = options.open(path)?;
    Ok(file.metadata()?.is_file().then_some(file))
}

/// Whether `path` (not followed if a link) names the open `file`.
#[cfg(unix)]
fn same_inode(path: &Path, file: &std::fs::File) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::symlink_metadata(path), file.metadata()) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &std::fs::File) -> bool {
    true
}

/// Make a rename in `dir` durable (best effort: some file systems refuse to sync a folder).
pub(crate) fn sync_folder(dir: &Path) {
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// The process umask (from /proc on Linux; 022 where it cannot be read).
fn umask() -> u32 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find_map(|l| l.strip_prefix("Umask:").map(|v| v.trim().to_string())))
        .and_then(|v| u32::from_str_radix(&v, 8).ok())
        .unwrap_or(0o022)
}

/// Set the permission bits of a file or folder.
#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
}

#[cfg(not(unix))]
fn set_mode(_: &Path, _: u32) -> std::io::Result<()> {
    Ok(())
}

/// `path` made absolute and free of `.`, `..` and links as far as it exists (the rest is
/// appended as given), so that containment can be compared.
fn absolute(path: &Path) -> std::io::Result<PathBuf> {
    let path = std::path::absolute(path)?;
    let mut existing = path.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(real) = existing.canonicalize() {
            return Ok(rest.iter().rev().fold(real, |acc, part| acc.join(part)));
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                existing = parent;
            }
            _ => return Ok(path),
        }
    }
}

/// Refuse `bytes` more in `dir` (for the output `shown`) when its file system has less free.
/// A replaced file's blocks are freed only after the rename, so new output needs room of its
/// own.
fn check_space(shown: &Path, dir: &Path, bytes: u64) -> Result<()> {
    match free_bytes(dir) {
        Some(free) if bytes > free => Err(Error::Input {
            path: shown.to_path_buf(),
            msg: format!(
                "needs {} ({bytes} bytes) but its file system has {} free",
                indicatif::HumanBytes(bytes),
                indicatif::HumanBytes(free)
            ),
        }),
        _ => Ok(()),
    }
}

/// Follow symbolic links to the file they name (which need not exist yet).
fn resolve_links(given: &Path) -> Result<PathBuf> {
    let mut path = given.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&path).map_err(|e| Error::io(&path, e))?;
                path = if to.is_absolute() { to } else { parent_of(&path).join(to) };
            }
            _ => return Ok(path),
        }
    }
    Err(Error::Input { path: given.to_path_buf(), msg: "too many levels of symbolic links".into() })
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(unix)]
fn special_kind(m: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = m.file_type();
    if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_char_device() {
        Some("a character device")
    } else if t.is_block_device() {
        Some("a block device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        None
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::Metadata) -> Option<&'static str> {
    None
}

/// Whether the user may write `path`: by its mode bits (root included, who may write anything)
/// and by the system's own check for this user.
fn writable(path: &Path, m: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    let allowed = rustix::fs::access(path, rustix::fs::Access::WRITE_OK).is_ok();
    #[cfg(not(unix))]
    let allowed = {
        let _ = path;
        true
    };
    allowed && !m.permissions().readonly()
}

#[cfg(unix)]
fn mode_of(m: &std::fs::Metadata) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    m.permissions().mode() & 0o7777
}

#[cfg(not(unix))]
fn mode_of(_: &std::fs::Metadata) -> u32 {
    0o644
}

#[cfg(unix)]
fn free_bytes(dir: &Path) -> Option<u64> {
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(s.f_bavail.saturating_mul(s.f_frsize))
}

#[cfg(not(unix))]
fn free_bytes(_: &Path) -> Option<u64> {
    None
}

fn host() -> String {
    #[cfg(unix)]
    {
        rustix::system::uname().nodename().to_string_lossy().replace(['/', '@'], "_")
    }
    #[cfg(not(unix))]
    {
        "localhost".to_string()
    }
}

fn temp_prefix() -> String {
    format!(".gaitmap-{}@{}@", std::process::id(), host())
}

/// Run `make` with a builder of this process's temporary names.
fn temp_builder<T>(make: impl FnOnce(&tempfile::Builder) -> std::io::Result<T>) -> std::io::Result<T> {
    let prefix = temp_prefix();
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    make(&builder)
}

/// A new temporary file in `dir` for an output of final mode `mode`, after removing stale
/// temporary files of dead processes there.
pub(crate) fn temp_file_in(dir: &Path, mode: u32) -> Result<tempfile::NamedTempFile> {
    sweep_stale(dir);
    let tmp = temp_builder(|b| b.tempfile_in(dir)).map_err(|e| Error::io(dir, e))?;
    // Writable by the owner until it is complete; [`Output::publish`] sets `mode`.
    set_mode(tmp.path(), mode | 0o200).map_err(|e| Error::io(tmp.path(), e))?;
    Ok(tmp)
}

/// Whether a temporary file can be made in `dir`, as the rename needs: tried before any work
/// (a folder of a read-only mount, or of /proc or /sys, fails here rather than after the
/// work); why not otherwise.
fn takes_files(dir: &Path) -> std::result::Result<(), String> {
    match temp_builder(|b| b.tempfile_in(dir)) {
        Ok(_probe) => Ok(()),
        Err(e) => {
            // The kind alone: tempfile's error adds the probe's own name.
            let why = std::io::Error::from(e.kind());
            Err(format!("cannot be written: no file can be made in its folder {} ({why})", dir.display()))
        }
    }
}

/// The pid of a temporary file or folder this host's gaitmap left, from its name.
fn stale_pid(name: &str, host: &str) -> Option<u32> {
    let rest = name.strip_prefix(".gaitmap-")?.strip_suffix(".tmp")?;
    let (pid, rest) = rest.split_once('@')?;
    let (h, _) = rest.rsplit_once('@')?;
    (h == host).then(|| pid.parse().ok()).flatten()
}

/// Remove temporary files in `dir` whose process, on this host, has died.
fn sweep_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let host = host();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = stale_pid(&name.to_string_lossy(), &host) else { continue };
        if pid == std::process::id() || alive(pid) {
            continue;
        }
        let path = entry.path();
        let removed = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        if removed.is_ok() {
            let note = format!("gaitmap: removed {}, left by process {pid}, which has ended\n", path.display());
            let _ = std::io::Write::write_all(&mut std::io::stderr(), note.as_bytes());
        }
    }
}

#[cfg(unix)]
fn alive(pid: u32) -> bool {
    let Some(pid) = i32::try_from(pid).ok().and_then(rustix::process::Pid::from_raw) else { return false };
    // EPERM means the process exists but belongs to someone else.
    !matches!(rustix::process::test_kill_process(pid), Err(rustix::io::Errno::SRCH))
}

#[cfg(not(unix))]
fn alive(_: u32) -> bool {
    true
}

/// Whether two paths name one file (device and inode, links followed), found from their
/// metadata: opening them, as the `same-file` crate does, would block on a FIFO until another
/// process opens its other end.
#[cfg(unix)]
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// A path that names a process's file descriptor ([`descriptor`]).
struct Descriptor {
    /// Its number; `None` for a name in a descriptor folder that is not one.
    fd: Option<u32>,
    pid: u32,
    /// Whether the process is this one.
    own: bool,
}

/// Whether `given` names a file descriptor (/dev/stdout, /dev/fd/N, /proc/self/fd/N,
/// /proc/PID/task/TID/fd/N, however spelt and through however many links): each link is
/// followed one hop at a time, and each hop's folder is asked whether it is a descriptor
/// folder of /proc, before the kernel's own link from there to the open file (which names the
/// redirected file itself) is followed. `None` where /proc is not mounted.
fn descriptor(given: &Path) -> Option<Descriptor> {
    let mut path = given.to_path_buf();
    for _ in 0..40 {
        if let Some(d) = descriptor_entry(&path) {
            return Some(d);
        }
        if !std::fs::symlink_metadata(&path).ok()?.file_type().is_symlink() {
            return None;
        }
        let to = std::fs::read_link(&path).ok()?;
        path = if to.is_absolute() { to } else { parent_of(&path).join(to) };
    }
    None
}

/// [`descriptor`] for one path, not following it: its folder, links resolved, is
/// /proc/PID/fd or /proc/PID/task/TID/fd.
fn descriptor_entry(path: &Path) -> Option<Descriptor> {
    let folder = std::fs::canonicalize(parent_of(path)).ok()?;
    let parts: Vec<&str> = folder.iter().filter_map(|c| c.to_str()).collect();
    let number = |s: &str| -> Option<u32> { s.bytes().all(|b| b.is_ascii_digit()).then(|| s.parse().ok()).flatten() };
    let pid = match parts.as_slice() {
        ["/", "proc", pid, "fd"] | ["/", "proc", pid, "task", _, "fd"] => number(pid)?,
        _ => return None,
    };
    let fd = path.file_name().and_then(|n| n.to_str()).and_then(number);
    Some(Descriptor { fd, pid, own: pid == std::process::id() })
}

/// Whether two paths name one file.
#[cfg(not(unix))]
fn same_file(a: &Path, b: &Path) -> bool {
    same_file::is_same_file(a, b).unwrap_or(false)
}

/// Whether this process started with standard output closed (`>&-`).
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Record whether descriptor 1 is open. Rust's runtime opens /dev/null on a closed standard
/// output before `main`, so that every line printed would vanish without an error; the command
/// line calls this earlier, from the executable's initialisers, so that outputs to standard
/// output can be refused instead. It makes one system call and touches nothing else.
pub fn record_stdout_at_start() {
    #[cfg(unix)]
    {
        // SAFETY: fcntl(F_GETFD) on a descriptor number only reads its flags, and fails with
        // EBADF when it is closed; no memory is passed and nothing is kept (a raw call, since
        // Rust's descriptor types promise an open descriptor).
        let flags = unsafe { libc::fcntl(1, libc::F_GETFD) };
        STDOUT_CLOSED.store(flags == -1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::stale_pid;

    #[test]
    fn temp_names_carry_pid_and_host() {
        assert_eq!(stale_pid(".gaitmap-123@node-1.cluster@AbC9x.tmp", "node-1.cluster"), Some(123));
        assert_eq!(stale_pid(".gaitmap-123@node-2@AbC9x.tmp", "node-1"), None);
        assert_eq!(stale_pid(".gaitmap-AbC9x.tmp", "node-1"), None);
        assert_eq!(stale_pid("part.gmap", "node-1"), None);
    }
}
