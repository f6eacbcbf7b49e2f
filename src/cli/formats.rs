//! The `--format` values of `run` and `export`: io's file formats as clap values,
//! implemented here so that clap stays in the command line. Each is named by its file
//! extension, as the derive named them (`bin`, `vtk`, `csv`; `vtk`, `vtu`, `ply`, `csv`).

use crate::io::export::ExportFormat;
use crate::io::state_file::Format;
use clap::ValueEnum;
use clap::builder::PossibleValue;

impl ValueEnum for Format {
    fn value_variants<'a>() -> &'a [Self] {
        &Format::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.extension()))
    }
}

impl ValueEnum for ExportFormat {
    fn value_variants<'a>() -> &'a [Self] {
        &ExportFormat::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.extension()))
    }
}
