//! `sphview export`: a stored run's states as VTK, VTU, PLY or CSV files.

use super::progress::Progress;
use crate::drive::{Choice, SimulateWith, Source, is_stored_run};
use crate::io::export::{self, ExportFormat};
use crate::io::manifest::Manifest;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A stored run: its folder or its run.sphrun file.
    pub run: PathBuf,
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Folder for the files (default: a folder named after the format in the run's
    /// folder, e.g. RUN_DIR/vtk).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Export every K-th state only.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1, value_name = "K", value_parser = super::bounds::count::<usize>(1..=usize::MAX as u64))]
    pub every: usize,
}

pub fn export(a: &ExportArgs) -> anyhow::Result<()> {
    let not_a_run = || anyhow::anyhow!("{}: not a stored run (give its folder or its .sphrun file)", a.run.display());
    if !is_stored_run(&a.run) {
        return Err(not_a_run());
    }
    let source = Source::open(Some(&a.run))?;
    let Source::Stored { path: file, .. } = &source else {
        return Err(not_a_run());
    };
    let out = match &a.out {
        Some(o) => o.clone(),
        None => file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), PathBuf::from)
            .join(a.format.extension()),
    };
    crate::io::output::create_folder(&out)?;
    let mut manifest = Manifest::load(&out)?;
    let mut written = Vec::new();
    let mut entries = Vec::new();
    let sim = SimulateWith { choice: Choice::Auto, gpu: None };
    let count = source.states(a.every, None, sim, &mut Progress::interruptible(true), |i, _, s| {
        let path = export::state_path(&out, i, a.format);
        export::write_state(&path, s, a.format)?;
        written.push(path.clone());
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        entries.push((name.into_owned(), s.time));
        Ok(())
    });
    // An export cut short (Ctrl-C, a failed write) still lists what it wrote, so a
    // later run or export into the folder removes it.
    let count = match count {
        Ok(n) => n,
        Err(e) => {
            written.iter().for_each(|p| manifest.add(p, false));
            manifest.save()?;
            return Err(e.into());
        }
    };
    let index = export::write_index(&out, a.format, &entries)?;
    written.extend(index.clone());
    // The states of this format an earlier export wrote here and this one did not (a
    // longer run's); another format's export may share the folder.
    let ext = format!(".{}", a.format.extension());
    let is_export = |name: &str| name.starts_with("state_") && name.ends_with(&ext);
    let removed = manifest.remove_except(&written, &is_export)?;
    if removed > 0 {
        note!("note: removed {removed} files an earlier export wrote into {}", out.display());
    }
    written.iter().for_each(|p| manifest.add(p, false));
    manifest.save()?;
    // The run's own folder lists its export, which a new run into it removes.
    if a.out.is_none()
        && let Some(run_dir) = out.parent()
    {
        let mut run = Manifest::load(run_dir)?;
        run.add(&out, true);
        run.save()?;
    }
    outln!("exported   {count} states as {} to {}", a.format.extension(), out.display())?;
    if let Some(index) = index {
        outln!("index      {} (open it in ParaView)", index.display())?;
    }
    Ok(())
}
