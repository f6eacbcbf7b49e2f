//! Messages that say what happened (issue 20, item 5): a run file cut short, a
//! validation that cannot compare.

use crate::support::cli::*;
use sphview::io::run_file;

#[test]
fn a_run_file_cut_inside_its_header_is_called_cut_short() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tiny_run(tmp.path(), &["--backend", "cpu"]);
    let file = dir.join(run_file::FILE_NAME);
    let bytes = std::fs::read(&file).unwrap();
    // Inside the fixed part (the magic whole, or only begun) and inside the texts.
    for cut in [0, 5, 8, 20, 40] {
        std::fs::write(&file, &bytes[..cut]).unwrap();
        let o = sphview(&["replay", path(&dir)]);
        assert_clean_failure(&o, "run file");
        let err = stderr(&o);
        assert!(!err.contains("not a sphview run file"), "cut at {cut}: {err}");
        assert!(err.contains("cut short") || err.contains("truncated"), "cut at {cut}: {err}");
    }
}

#[test]
fn validate_writes_a_plot_only_when_asked_and_reads_both_scenes_first() {
    // A default plot name would replace a file of that name in the working directory.
    let help = stdout(&sphview(&["validate", "--help"]));
    assert!(help.contains("--plot <PLOT>") && !help.contains("dam-break-front"), "{help}");
    // A missing tank file fails before the dam break runs (it took seconds), and
    // nothing is written.
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no-tank.toml");
    let o = command().current_dir(tmp.path()).args(["validate", "--tank", path(&missing)]).output().unwrap();
    assert_clean_failure(&o, "no-tank.toml");
    assert!(!stdout(&o).contains("dam break"), "the dam break ran first: {}", stdout(&o));
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0, "a file was written in the working directory");
}

#[test]
fn validate_refuses_a_run_too_short_to_compare_and_a_3d_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let plot = tmp.path().join("front.png");
    // T = 0.01 reaches no data point: the RMS was NaN, with exit 0.
    let o = sphview(&["validate", "--until", "0.01", "--plot", path(&plot)]);
    assert_clean_failure(&o, "must run to T ≥ 0.832");
    assert!(!stdout(&o).contains("NaN"), "{}", stdout(&o));
    let o = sphview(&["validate", "--dam-break", path(&tiny_scene(tmp.path())), "--plot", path(&plot)]);
    assert_clean_failure(&o, "the 2D experiment of Martin & Moyce; this scene is 3D");
    assert!(!plot.exists());
}
