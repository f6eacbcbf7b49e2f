//! A stored run read back: its scene checked against its header, its states streamed
//! through the health check, or indexed so that any one is read on demand.

use super::{DriveError, Watch};
use crate::io::run_file::{Ending, Mark, RunHeader, RunReader};
use crate::scene::{Scene, init};
use crate::sim::health::{Health, Summary};
use crate::sim::params::Params;
use crate::sim::state::State;
use std::ops::ControlFlow;
use std::path::Path;

/// One indexed state: its time and step, and where its record is.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub time: f64,
    pub step: u64,
    mark: Mark,
}

/// A stored run's healthy intact states, indexed: the viewer's replay holds one state
/// in memory, not the run.
pub struct StoredStates {
    reader: RunReader,
    entries: Vec<Entry>,
}

impl StoredStates {
    /// Reads the run once (every state checked, what is wrong noted on `watch`) and
    /// keeps the place of each state before the first one that fails.
    pub fn index(path: &Path, header: &RunHeader, scene: &Scene, watch: &mut dyn Watch) -> Result<Self, DriveError> {
        let mut entries = Vec::new();
        stream(path, header, scene, watch, |s, mark, _| {
            entries.push(Entry { time: s.time, step: s.step, mark });
            Ok(ControlFlow::Continue(()))
        })?;
        if entries.is_empty() {
            return Err(DriveError::Invalid(format!("{}: no intact state", path.display())));
        }
        Ok(Self { reader: RunReader::open(path)?, entries })
    }

    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The `i`-th state, read from the file.
    pub fn read(&mut self, i: usize) -> Result<State, DriveError> {
        let e = self.entries.get(i).ok_or_else(|| DriveError::Invalid(format!("no stored state {i}")))?;
        self.reader.seek(e.mark)?;
        match self.reader.next_state()? {
            Some(s) if s.step == e.step => Ok(s),
            _ => Err(DriveError::Invalid(format!("state {i} changed in the file since it was indexed"))),
        }
    }
}

/// The scene a stored run was made from, checked against its header: the dimension,
/// and a particle count the scene can make (the cheap bound, not the count: counting
/// fills the lattice, which a crafted header's scene could make large).
pub fn run_scene(path: &Path, header: &RunHeader) -> Result<Scene, DriveError> {
    let scene = Scene::parse(&header.scene, &format!("{} (its scene)", path.display()))?;
    let dim = Params::new(&scene).dim;
    if dim != header.dim {
        return Err(DriveError::Invalid(format!(
            "{}: the header says {}D, its scene {dim}D",
            path.display(),
            header.dim
        )));
    }
    let most = init::lattice_bound(&scene);
    if header.particles > most {
        return Err(DriveError::Invalid(format!(
            "{}: the header says {} particles, its scene makes at most {most}",
            path.display(),
            header.particles
        )));
    }
    Ok(scene)
}

/// The state whose record starts at `mark` in the run file at `path`.
pub fn read_at(path: &Path, mark: Mark) -> Result<State, DriveError> {
    let mut reader = RunReader::open(path)?;
    reader.seek(mark)?;
    reader.next_state()?.ok_or_else(|| DriveError::Invalid(format!("{}: a state read before is gone", path.display())))
}

/// Reads a stored run's states in order into `visit` (with the place of each), each
/// put through the health check `sphview run` applies, until `visit` breaks or the
/// intact states end; damage, a run cut short, a state that fails the health check and
/// an unplanned ending are noted.
pub fn stream(
    path: &Path,
    header: &RunHeader,
    scene: &Scene,
    watch: &mut dyn Watch,
    mut visit: impl FnMut(&State, Mark, &mut dyn Watch) -> Result<ControlFlow<()>, DriveError>,
) -> Result<(), DriveError> {
    let mut reader = RunReader::open(path)?;
    if reader.header() != header {
        return Err(DriveError::Invalid(format!("{} changed while it was being read", path.display())));
    }
    let params = Params::new(scene);
    let health = Health::new(&params, header.particles as usize);
    let mut i = 0;
    loop {
        let mark = reader.mark();
        match reader.next_state() {
            Ok(Some(s)) => {
                if let Err(e) = health.check(&Summary::of_state(&params, &s)) {
                    watch.note(&format!(
                        "warning: state {i} fails the health check ({e}); using the {i} states before it"
                    ));
                    return Ok(());
                }
                if visit(&s, mark, watch)?.is_break() {
                    return Ok(());
                }
            }
            Ok(None) => {
                if let Some(why) = reader.cut_short() {
                    watch.note(&format!("warning: {why}"));
                }
                if let Some(end) = reader.end().filter(|e| e.ending != Ending::Planned) {
                    watch.note(&format!("note: the run {}", end.describe()));
                }
                return Ok(());
            }
            Err(e) => {
                watch.note(&format!("warning: {e}; using the {i} states before it"));
                return Ok(());
            }
        }
        i += 1;
    }
}
