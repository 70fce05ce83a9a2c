//! Diagnostics: every problem with a robot file, each naming the file, the field and what would
//! be valid, collected so that a user sees all of them at once.

use std::fmt;

/// One problem found in a robot description.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// The field path, e.g. `links[2].counterweight.mass` (empty for the file as a whole).
    pub field: String,
    /// 1-based line and column, where the YAML parser gives one.
    pub location: Option<(usize, usize)>,
    /// What is wrong and what would be valid.
    pub message: String,
}

/// Everything wrong with one robot file.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// The file as the user named it (relative paths stay relative).
    pub file: String,
    /// The problems, in the order they were found (at least one).
    pub diagnostics: Vec<Diagnostic>,
}

impl Error {
    /// An error with a single diagnostic.
    pub fn single(
        file: &str,
        field: &str,
        location: Option<(usize, usize)>,
        message: String,
    ) -> Self {
        Error {
            file: file.to_string(),
            diagnostics: vec![Diagnostic {
                field: field.to_string(),
                location,
                message,
            }],
        }
    }
}

/// One diagnostic is one line: line breaks quoted from the input are shown escaped.
fn one_line(s: &str) -> String {
    s.replace('\r', "\\r").replace('\n', "\\n")
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}", one_line(&self.message))
        } else {
            write!(f, "{}: {}", one_line(&self.field), one_line(&self.message))
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            match d.location {
                Some((line, column)) => {
                    write!(f, "{}:{}:{}: {}", one_line(&self.file), line, column, d)?
                }
                None => write!(f, "{}: {}", one_line(&self.file), d)?,
            }
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

/// Collects diagnostics for one file, in the manner of serde_derive's `Ctxt`.
#[derive(Debug, Default)]
pub(crate) struct Collector {
    diagnostics: Vec<Diagnostic>,
}

impl Collector {
    /// Records a problem with `field`.
    pub(crate) fn push(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.diagnostics.push(Diagnostic {
            field: field.into(),
            location: None,
            message: message.into(),
        });
    }

    /// `Ok(())` if nothing was recorded, else every recorded problem.
    pub(crate) fn finish(self, file: &str) -> Result<(), Error> {
        if self.diagnostics.is_empty() {
            Ok(())
        } else {
            Err(Error {
                file: file.to_string(),
                diagnostics: self.diagnostics,
            })
        }
    }
}
