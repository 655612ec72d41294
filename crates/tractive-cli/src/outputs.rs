//! Output paths (`--out`, `--plot`, `--report`): checked before anything runs, written into
//! staging beside their targets, and renamed into place together at the end — a run's outputs
//! appear whole or not at all.
//!
//! The rules:
//! - **Checked first.** Every path is checked before the simulation: a folder flag must not name
//!   a file, a file flag must not name a folder, the nearest existing parent must be a folder we
//!   can create entries in, two flags must not name the same path, and the current folder (or one
//!   above it) cannot be a target. An error names the flag; exit code 1, nothing written.
//! - **Staged.** A folder is written into `.NAME.tractive-PID.tmp/` beside it, a file into
//!   `.NAME.tractive-PID.tmp`; an output inside another (`--out res --report res/r.html`) is
//!   written inside the other's staging.
//! - **Replaced whole.** At the end each staged output is renamed into place. A folder from an
//!   earlier run is first renamed aside (`.NAME.tractive-PID.old`), the new one renamed in, the old
//!   one removed: a stale `timeseries.csv` never sits beside a new `timeseries.parquet`, and a
//!   reader sees the old folder, the new one, or (between two renames) none, never a mix. Because
//!   the whole folder is replaced, an existing folder may hold only what tractive writes there
//!   (its [`Layout`], and leftover temporary files); anything else is refused before the run
//!   rather than deleted.
//! - **Removed on error or signal.** Until [`Outputs::commit`] nothing outside the staging is
//!   touched; dropping [`Outputs`] uncommitted removes the staging and any parent folders it
//!   created. SIGINT or SIGTERM ([`clean_up_on_signals`]) does the same and exits 130 or 143; a
//!   signal during the commit waits for it, so the outputs are then whole.

use std::ffi::OsStr;
use std::io;
use std::path::{Component, Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::CliError;

/// What tractive writes into a folder: the files and sub-folders it may replace.
#[derive(Debug)]
pub struct Layout {
    /// File names.
    pub names: &'static [&'static str],
    /// Any file with one of these extensions (plots, reports).
    pub extensions: &'static [&'static str],
    /// Sub-folders and their layouts.
    pub folders: &'static [(&'static str, &'static Layout)],
    /// Any sub-folder of plots only ([`PLOT_FOLDER`]: an earlier `--plot` inside this folder).
    pub plot_folders: bool,
}

/// `run` and `bench`: the time series and the summary; an earlier run's `--report` (`.html`)
/// and `--plot` folders inside it.
pub const RUN_FOLDER: Layout = Layout {
    names: &["timeseries.csv", "timeseries.parquet", "summary.json"],
    extensions: &["html"],
    folders: &[],
    plot_folders: true,
};

/// `compare`: both runs' folders and the comparison (and reports and plots, as [`RUN_FOLDER`]).
pub const COMPARE_FOLDER: Layout = Layout {
    names: &["compare.json"],
    extensions: &["html"],
    folders: &[("quasi_static", &RUN_FOLDER), ("dynamic", &RUN_FOLDER)],
    plot_folders: true,
};

/// `--plot`: an SVG and a PNG per plot.
pub const PLOT_FOLDER: Layout =
    Layout { names: &[], extensions: &["svg", "png"], folders: &[], plot_folders: false };

/// One output a command asks for.
#[derive(Debug)]
pub struct Spec<'a> {
    flag: &'static str,
    path: &'a Path,
    layout: Option<&'static Layout>,
}

impl<'a> Spec<'a> {
    /// A folder tractive fills (`--out`, `--plot`).
    pub fn folder(flag: &'static str, path: &'a Path, layout: &'static Layout) -> Self {
        Self { flag, path, layout: Some(layout) }
    }

    /// A file (`--report`).
    pub fn file(flag: &'static str, path: &'a Path) -> Self {
        Self { flag, path, layout: None }
    }
}

/// Where a planned output is: its own staging, or inside another's.
#[derive(Debug)]
enum Place {
    Top { staged: PathBuf },
    Inside { parent: usize, relative: PathBuf },
}

#[derive(Debug)]
struct Planned {
    flag: &'static str,
    shown: PathBuf,
    target: PathBuf,
    folder: bool,
    place: Place,
}

/// The outputs of one run: checked, staged, committed together. See the module header.
#[derive(Debug)]
pub struct Outputs {
    planned: Vec<Planned>,
    /// Staging created so far, removed on drop unless committed.
    created: Vec<PathBuf>,
    /// Parent folders created for the targets, removed on drop (if still empty) unless committed.
    parents: Vec<PathBuf>,
    committed: bool,
}

/// The staging of every [`Outputs`] of the process, for the signal handler; the commit holds it.
static IN_FLIGHT: Mutex<InFlight> =
    Mutex::new(InFlight { staged: Vec::new(), parents: Vec::new(), committed: false, resumable: None });

struct InFlight {
    staged: Vec<PathBuf>,
    parents: Vec<PathBuf>,
    committed: bool,
    /// What a signal leaves of a command that writes resumably (`sweep`), said instead.
    resumable: Option<String>,
}

/// Tells the signal handler that this command's output is written whole file by file and
/// resumes (`sweep`): a signal then says `note` instead of the staging's fate.
pub fn resumable_on_signal(note: String) {
    in_flight().resumable = Some(note);
}

fn in_flight() -> MutexGuard<'static, InFlight> {
    IN_FLIGHT.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes a staged folder, or a staged file and the temporary file it is written through.
fn remove_staged(c: &Path) {
    // Clean-up after an error or a signal: a failure here has nowhere to go.
    if c.is_dir() {
        // The main thread may still be writing into it: try again if something new appeared.
        for _ in 0..3 {
            if std::fs::remove_dir_all(c).is_ok() || !c.exists() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    } else {
        let _ = std::fs::remove_file(c);
        if let Some(name) = c.file_name() {
            let _ = std::fs::remove_file(c.with_file_name(format!(
                ".{}.{}.tmp",
                name.to_string_lossy(),
                std::process::id()
            )));
        }
    }
}

/// On SIGINT or SIGTERM, at any moment: removes every output's staging, says where the run
/// stopped, and exits 130 or 143 (128 + the signal, as a shell reports it).
pub fn clean_up_on_signals() -> io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let g = in_flight();
            for c in &g.staged {
                remove_staged(c);
            }
            for p in g.parents.iter().rev() {
                let _ = std::fs::remove_dir(p);
            }
            let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
            let at = crate::position::describe();
            let line = match (at, g.committed, g.staged.is_empty()) {
                // A sweep folder keeps its finished parts: the same command resumes it.
                (at, _, _) if g.resumable.is_some() => {
                    let note = g.resumable.as_deref().unwrap_or_default();
                    match at {
                        Some(at) => format!("stopped by {name} {at}; {note}"),
                        None => format!("stopped by {name}; {note}"),
                    }
                }
                (Some(at), true, _) => format!("stopped by {name} {at}: the outputs written whole"),
                (Some(at), false, true) => format!("stopped by {name} {at}: nothing written"),
                (Some(at), false, false) => {
                    format!("stopped by {name} {at}: nothing written, any earlier outputs as they were")
                }
                (None, true, _) => format!("stopped by {name} after writing the outputs"),
                (None, false, true) => format!("stopped by {name} before writing any output"),
                (None, false, false) => format!(
                    "stopped by {name} while writing the outputs: none written, any earlier ones as they were"
                ),
            };
            crate::print::note(&line);
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}

/// A planned output, by its position in the specs given to [`Outputs::check`].
pub type Slot = usize;

fn fail(flag: &str, shown: &Path, message: impl std::fmt::Display) -> CliError {
    CliError::Other(format!("{flag} {}: {message}", shown.display()))
}

/// `p` absolute, with `.` and `..` resolved lexically.
fn absolute(p: &Path) -> io::Result<PathBuf> {
    let mut out = PathBuf::new();
    for c in std::env::current_dir()?.join(p).components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    Ok(out)
}

/// Whether `name` is a temporary file tractive leaves only when killed (`.x.PID.tmp`, `.x.tmp.png`).
fn temporary(name: &str) -> bool {
    name.starts_with('.') && (name.ends_with(".tmp") || name.contains(".tmp."))
}

/// The first entry of `dir` (recursively, as `sub/name`) that `layout` does not cover and no
/// nested output claims.
fn foreign(dir: &Path, layout: &Layout, claimed: &[&OsStr]) -> io::Result<Option<String>> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let text = name.to_string_lossy();
        if claimed.contains(&name.as_os_str()) || temporary(&text) {
            continue;
        }
        let kind = entry.file_type()?;
        if kind.is_dir() {
            let sub = match layout.folders.iter().find(|(n, _)| *n == text) {
                Some((_, sub)) => sub,
                None if layout.plot_folders => &PLOT_FOLDER,
                None => return Ok(Some(format!("{text}/"))),
            };
            if let Some(f) = foreign(&entry.path(), sub, &[])? {
                return Ok(Some(format!("{text}/{f}")));
            }
            continue;
        }
        let by_name = layout.names.contains(&text.as_ref());
        let by_extension = Path::new(&name)
            .extension()
            .is_some_and(|e| layout.extensions.iter().any(|x| OsStr::new(x) == e));
        if !(kind.is_file() && (by_name || by_extension)) {
            return Ok(Some(text.into_owned()));
        }
    }
    Ok(None)
}

/// A sibling of `target` named `.NAME.tractive-PID.SUFFIX`.
fn sibling(target: &Path, suffix: &str) -> PathBuf {
    let name = target.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!(".{name}.tractive-{}.{suffix}", std::process::id()))
}

impl Outputs {
    /// Checks every output before anything runs (see the module header).
    pub fn check(specs: &[Spec<'_>]) -> Result<Self, CliError> {
        let cwd = std::env::current_dir()
            .and_then(|d| d.canonicalize())
            .map_err(|e| CliError::Other(format!("the current folder: {e}")))?;
        let mut planned: Vec<Planned> = Vec::with_capacity(specs.len());
        for s in specs {
            let err = |m: String| fail(s.flag, s.path, m);
            let mut target = absolute(s.path).map_err(|e| err(e.to_string()))?;
            // An existing target by its real path (a concurrent run may swap it away meanwhile).
            if let Ok(real) = target.canonicalize() {
                target = real;
            }
            if target.file_name().is_none() || cwd.starts_with(&target) {
                return Err(err("is the current folder or above it; name a folder inside it".into()));
            }
            if let Some(other) = planned.iter().find(|p| p.target == target) {
                return Err(err(format!("is also given to {}", other.flag)));
            }
            if let Some(other) = planned.iter().find(|p| p.target.starts_with(&target)) {
                return Err(err(format!(
                    "contains {} {}; nest them the other way round, or apart",
                    other.flag,
                    other.shown.display()
                )));
            }
            match std::fs::metadata(&target) {
                Ok(m) if s.layout.is_some() && !m.is_dir() => {
                    return Err(err("is a file, not a folder".into()));
                }
                Ok(m) if s.layout.is_none() && m.is_dir() => {
                    return Err(err(format!(
                        "is a folder; give a file name, e.g. {}",
                        s.path.join("report.html").display()
                    )));
                }
                Ok(m) if s.layout.is_none() && !m.is_file() => {
                    return Err(err("is not a regular file".into()));
                }
                _ => {}
            }
            let outer = planned.iter().position(|p| p.folder && target.starts_with(&p.target));
            let place = match outer {
                Some(i) => Place::Inside {
                    parent: i,
                    relative: target.strip_prefix(&planned[i].target).unwrap_or(&target).to_owned(),
                },
                None => {
                    let parent = target.parent().unwrap_or(Path::new("/"));
                    if s.layout.is_none() && !parent.is_dir() {
                        let shown =
                            s.path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
                        return Err(err(format!("the folder {} does not exist", shown.display())));
                    }
                    probe(parent).map_err(err)?;
                    Place::Top { staged: sibling(&target, "tmp") }
                }
            };
            planned.push(Planned {
                flag: s.flag,
                shown: s.path.to_owned(),
                target,
                folder: s.layout.is_some(),
                place,
            });
        }
        // An existing folder may hold only what tractive writes there and the outputs nested in it.
        for (i, (p, s)) in planned.iter().zip(specs).enumerate() {
            let Some(layout) = s.layout else { continue };
            if !p.target.is_dir() {
                continue;
            }
            let claimed: Vec<&OsStr> = planned
                .iter()
                .filter_map(|q| match &q.place {
                    Place::Inside { parent, relative } if *parent == i => relative.iter().next(),
                    _ => None,
                })
                .collect();
            match foreign(&p.target, layout, &claimed) {
                Ok(None) => {}
                // Swapped away by a concurrent run meanwhile: nothing of anyone's to lose.
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Ok(Some(name)) => {
                    return Err(fail(
                        p.flag,
                        &p.shown,
                        format!(
                            "holds `{name}`, which tractive does not write there; the folder is replaced whole, so move it away or give a new folder"
                        ),
                    ));
                }
                Err(e) => return Err(fail(p.flag, &p.shown, e)),
            }
        }
        Ok(Self { planned, created: Vec::new(), parents: Vec::new(), committed: false })
    }

    /// Where to write output `slot` now: its staging (created, with any missing parents), or
    /// the place inside its outer output's staging.
    pub fn path(&mut self, slot: Slot) -> Result<PathBuf, CliError> {
        let p = &self.planned[slot];
        let (flag, shown, folder, target) = (p.flag, p.shown.clone(), p.folder, p.target.clone());
        let place = match &p.place {
            Place::Top { staged } => Err(staged.clone()),
            Place::Inside { parent, relative } => Ok((*parent, relative.clone())),
        };
        let err = |e: io::Error| fail(flag, &shown, e);
        match place {
            Err(staged) => {
                if !self.created.contains(&staged) {
                    self.create_parents(target.parent().unwrap_or(Path::new("/"))).map_err(err)?;
                    // Created and registered at once: a signal sees it, or it is not there yet.
                    let mut g = in_flight();
                    if folder {
                        std::fs::create_dir(&staged).map_err(err)?;
                    }
                    g.staged.push(staged.clone());
                    self.created.push(staged.clone());
                }
                Ok(staged)
            }
            Ok((parent, relative)) => {
                let staged = self.path(parent)?.join(relative);
                let dir = if folder { staged.as_path() } else { staged.parent().unwrap_or(Path::new("/")) };
                std::fs::create_dir_all(dir).map_err(err)?;
                Ok(staged)
            }
        }
    }

    fn create_parents(&mut self, dir: &Path) -> io::Result<()> {
        let mut missing = Vec::new();
        let mut d = dir;
        while !d.exists() {
            missing.push(d.to_owned());
            d = d.parent().unwrap_or(Path::new("/"));
        }
        for m in missing.into_iter().rev() {
            let mut g = in_flight();
            std::fs::create_dir(&m)?;
            g.parents.push(m.clone());
            self.parents.push(m);
        }
        Ok(())
    }

    /// Renames every staged output into place (see the module header).
    pub fn commit(mut self) -> Result<(), CliError> {
        // Held to the end: a signal meanwhile waits for the outputs to be whole.
        let mut g = in_flight();
        let planned = std::mem::take(&mut self.planned);
        for p in &planned {
            let Place::Top { staged } = &p.place else { continue };
            if !self.created.contains(staged) {
                continue;
            }
            let err = |e: io::Error| fail(p.flag, &p.shown, e);
            if !p.folder {
                std::fs::rename(staged, &p.target).map_err(err)?;
                self.created.retain(|c| c != staged);
                g.staged.retain(|c| c != staged);
                continue;
            }
            let old = sibling(&p.target, "old");
            let moved = match std::fs::rename(&p.target, &old) {
                Ok(()) => true,
                Err(e) if e.kind() == io::ErrorKind::NotFound => false,
                Err(e) => return Err(err(e)),
            };
            if let Err(e) = std::fs::rename(staged, &p.target) {
                if p.target.exists() {
                    // Another run put its whole folder there in between: it stands; this run's
                    // staging goes (on drop), and so does the earlier folder moved aside.
                    if moved {
                        let _ = std::fs::remove_dir_all(&old);
                    }
                    return Err(err(io::Error::other(format!(
                        "another run wrote it at the same time ({e})"
                    ))));
                }
                // Put the earlier run back; if even that fails, say where it is.
                if moved && let Err(back) = std::fs::rename(&old, &p.target) {
                    let m = format!("{e}; the earlier folder is at {} ({back})", old.display());
                    return Err(err(io::Error::other(m)));
                }
                return Err(err(e));
            }
            self.created.retain(|c| c != staged);
            g.staged.retain(|c| c != staged);
            if moved && let Err(e) = std::fs::remove_dir_all(&old) {
                crate::print::note(&format!(
                    "warning: cannot remove the earlier run's folder {}: {e}",
                    old.display()
                ));
            }
        }
        self.committed = true;
        g.committed = true;
        g.parents.retain(|p| !self.parents.contains(p));
        Ok(())
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        let mut g = in_flight();
        for c in &self.created {
            remove_staged(c);
        }
        for p in self.parents.iter().rev() {
            // Only if still empty; nowhere to report a failure of this clean-up.
            let _ = std::fs::remove_dir(p);
        }
        g.staged.retain(|c| !self.created.contains(c));
        g.parents.retain(|p| !self.parents.contains(p));
    }
}

/// Checks that entries can be created in `dir`, the nearest existing folder on the way to a
/// target, by creating and removing one.
fn probe(target_parent: &Path) -> Result<(), String> {
    let mut d = target_parent;
    while !d.exists() {
        d = d.parent().unwrap_or(Path::new("/"));
    }
    if !d.is_dir() {
        return Err(format!("{} is a file, not a folder", d.display()));
    }
    let p = d.join(format!(".tractive-{}.probe", std::process::id()));
    std::fs::create_dir(&p).map_err(|e| format!("cannot create a folder in {}: {e}", d.display()))?;
    std::fs::remove_dir(&p).map_err(|e| format!("{}: {e}", p.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn an_uncommitted_run_leaves_the_earlier_folder_and_no_staging() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("res");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("timeseries.csv"), "old").unwrap();
        std::fs::create_dir(dir.path().join("new")).unwrap();
        {
            let mut o = Outputs::check(&[Spec::folder("--out", &out, &RUN_FOLDER)]).unwrap();
            let staged = o.path(0).unwrap();
            std::fs::write(staged.join("timeseries.parquet"), "new").unwrap();
            // Dropped: an error after the simulation.
        }
        assert_eq!(names(dir.path()), ["new", "res"]);
        assert_eq!(names(&out), ["timeseries.csv"]);
        // Parent folders created for the staging are removed again too.
        let deep = dir.path().join("new/deeper/res");
        {
            let mut o = Outputs::check(&[Spec::folder("--out", &deep, &RUN_FOLDER)]).unwrap();
            assert!(o.path(0).unwrap().is_dir());
        }
        assert_eq!(names(dir.path()), ["new", "res"]);
        assert!(names(&dir.path().join("new")).is_empty());
    }

    #[test]
    fn a_committed_run_replaces_the_folder_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("res");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("timeseries.csv"), "old").unwrap();
        std::fs::write(out.join("summary.json"), "old").unwrap();
        let report = out.join("r.html");
        let mut o =
            Outputs::check(&[Spec::folder("--out", &out, &RUN_FOLDER), Spec::file("--report", &report)])
                .unwrap();
        std::fs::write(o.path(0).unwrap().join("timeseries.parquet"), "new").unwrap();
        std::fs::write(o.path(1).unwrap(), "report").unwrap();
        o.commit().unwrap();
        assert_eq!(names(dir.path()), ["res"], "no staging or old folder left");
        assert_eq!(names(&out), ["r.html", "timeseries.parquet"], "the stale CSV and summary are gone");
        // A file tractive does not write is refused, and left alone.
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = Outputs::check(&[Spec::folder("--out", &out, &RUN_FOLDER)]).unwrap_err();
        let CliError::Other(m) = e else { panic!() };
        assert!(m.contains("holds `notes.txt`, which tractive does not write there"), "{m}");
        // … and so is one inside a plot folder, but an earlier run's report and plots are not.
        std::fs::remove_file(out.join("notes.txt")).unwrap();
        std::fs::create_dir(out.join("plots")).unwrap();
        std::fs::write(out.join("plots/speed.svg"), "").unwrap();
        assert!(Outputs::check(&[Spec::folder("--out", &out, &RUN_FOLDER)]).is_ok());
        std::fs::write(out.join("plots/notes.txt"), "").unwrap();
        let Err(CliError::Other(m)) = Outputs::check(&[Spec::folder("--out", &out, &RUN_FOLDER)]) else {
            panic!()
        };
        assert!(m.contains("holds `plots/notes.txt`"), "{m}");
    }
}
