//! Every input bounded, as a rule (issue 20, item 2): each number on the command line
//! is finite and in its range, or a one-line usage error; each scene array has the
//! arity its field documents; every derived size is checked against a stated limit
//! before the work starts.

use crate::support::cli::*;
use clap::{CommandFactory, Parser};
use std::any::TypeId;

/// Options whose value is a number.
fn numeric(a: &clap::Arg) -> bool {
    let t = a.get_value_parser().type_id();
    [TypeId::of::<f64>(), TypeId::of::<f32>(), TypeId::of::<u32>(), TypeId::of::<u64>(), TypeId::of::<usize>()]
        .iter()
        .any(|id| t == *id)
}

/// Every (sub)command with its path of names.
fn commands(cmd: &clap::Command, path: Vec<String>, out: &mut Vec<(Vec<String>, clap::Command)>) {
    for sub in cmd.get_subcommands() {
        let mut p = path.clone();
        p.push(sub.get_name().to_string());
        if sub.has_subcommands() {
            commands(sub, p, out);
        } else {
            out.push((p, sub.clone()));
        }
    }
}

/// The command's required arguments, filled with some value clap accepts.
fn required(cmd: &clap::Command) -> Vec<String> {
    let mut args = Vec::new();
    for a in cmd.get_arguments().filter(|a| a.is_required_set()) {
        let value = a.get_possible_values().first().map_or("x".to_string(), |v| v.get_name().to_string());
        match a.get_long() {
            Some(long) => args.extend([format!("--{long}"), value]),
            None => args.push(value),
        }
    }
    args
}

#[test]
fn no_number_on_the_command_line_may_be_non_finite() {
    let mut all = Vec::new();
    commands(&sphview::cli::Cli::command(), vec!["sphview".into()], &mut all);
    let mut checked = 0;
    for (path, cmd) in &all {
        for a in cmd.get_arguments().filter(|a| numeric(a)) {
            let long = format!("--{}", a.get_long().expect("numbers are options"));
            for bad in ["nan", "NaN", "inf", "-inf", "1e400", "-1e400", "", "1x"] {
                let mut args = path.clone();
                args.extend(required(cmd));
                args.extend([long.clone(), bad.to_string()]);
                let e = sphview::cli::Cli::try_parse_from(&args).expect_err(&format!("{args:?} was accepted"));
                // clap reads "-inf" as an option, not as a number: refused all the same.
                use clap::error::ErrorKind::{UnknownArgument, ValueValidation};
                assert!(matches!(e.kind(), ValueValidation | UnknownArgument), "{args:?}: {e}");
            }
            checked += 1;
        }
    }
    // The count keeps the test honest: the walk found the options.
    assert!(checked >= 30, "only {checked} numeric options found");
}

#[test]
fn a_number_out_of_range_is_one_line_naming_the_option_and_the_range() {
    for (args, wants) in [
        (&["surface", "--cell", "nan"][..], "--cell"),
        (&["surface", "--iso", "1e-30"], "[1e-6, 1)"),
        (&["surface", "--at", "-1"], "a time ≥ 0 s, got -1"),
        (&["snapshot", "--out", "x.png", "--at", "inf"], "--at"),
        (&["run", "--until", "NaN"], "--until"),
        (&["run", "--threads", "0"], "1..=4096"),
        (&["validate", "--until", "0"], "must be > 0"),
        (&["view", "--particles", "0"], "--particles"),
        (&["render", "run", "--antialias", "-0.5"], "[0, 3]"),
        (&["study", "error", "--spacing-factors", "0.5"], "[1, 16]"),
        (&["snapshot"], "--out"),
        (&["run", "--no-such-option"], "--no-such-option"),
    ] {
        let o = sphview(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(wants), "{args:?}: wanted {wants:?} in {err}");
    }
}
