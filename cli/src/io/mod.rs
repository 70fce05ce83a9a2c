//! Every file the commands read or write: written atomically ([`write_atomic`]), read within
//! bounds ([`read_text`]), outputs checked against inputs before any work ([`check_outputs`]);
//! and the CSV torque profiles and servo references ([`read_profile`], [`write_profile`],
//! [`read_references`], [`write_references`]).

mod csv;
mod files;
mod paths;

pub use csv::{
    CsvError, CsvProfile, CsvReferences, read_profile, read_references, write_profile,
    write_references,
};
pub use files::{FileError, MAX_FILE_BYTES, MAX_LINE_BYTES, read_text, write_atomic};
pub use paths::{Output, check_folder, check_outputs};
