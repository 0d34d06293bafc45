//! The error type of the case crate.

use std::path::PathBuf;

/// Where to look for a correct case file, appended to schema errors.
pub const SCHEMA_FIX: &str = "see cases/elliptic_patch.ron for the schema";

/// Everything that can be wrong with a case. Every message names where (origin, and the line
/// and column or the field path), the offending value, what is wrong and how to fix it:
/// ``"<origin>: `<field>` = <value>: <what is wrong>; <fix>"``.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The case file could not be read.
    #[error("{origin}: cannot read the case file: {message}; {fix}")]
    Read {
        /// The path given.
        origin: String,
        /// The operating-system message.
        message: String,
        /// What to do.
        fix: String,
    },
    /// Malformed RON (a syntax error).
    #[error("{origin}:{line}:{column}: {message}; {fix}")]
    Syntax {
        /// File or label of the text.
        origin: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// ron's message.
        message: String,
        /// What to do.
        fix: String,
    },
    /// Well-formed RON that does not follow the schema: unknown or missing field, wrong type,
    /// unknown variant. ron's message names the field.
    #[error("{origin}:{line}:{column}: {message}; {fix}")]
    Schema {
        /// File or label of the text.
        origin: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// ron's message (it names the field and the accepted ones).
        message: String,
        /// What to do.
        fix: String,
    },
    /// A value out of its physical or numerical range, or inconsistent with another one.
    #[error("{origin}: `{field}` = {value}: {problem}; {fix}")]
    Invalid {
        /// File or label of the case.
        origin: String,
        /// Field path, e.g. `numerics.h_over_dx` or `fluid[2]`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What is wrong.
        problem: String,
        /// What to change.
        fix: String,
    },
    /// A formula that does not parse, uses an unknown variable or does not evaluate to a
    /// finite number.
    #[error("{origin}: `{field}` = {value}: {problem}; {fix}")]
    Formula {
        /// File or label of the case.
        origin: String,
        /// Field path, e.g. `initial.velocity.0`.
        field: String,
        /// The formula text (quoted).
        value: String,
        /// What is wrong.
        problem: String,
        /// What to change.
        fix: String,
    },
    /// A `--set key=value` override with an unknown key or a value that does not parse.
    #[error("{origin}: `--set {key}={value}`: {problem}; {fix}")]
    Set {
        /// File or label of the case.
        origin: String,
        /// The key given.
        key: String,
        /// The value given.
        value: String,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// The output folder cannot be created or written.
    #[error("`output.dir` = {dir:?}: {problem}; {fix}")]
    Output {
        /// The folder.
        dir: PathBuf,
        /// What failed (with the operating-system message).
        problem: String,
        /// What to do.
        fix: String,
    },
    /// The fluid crate refused the scene (should not happen after [`crate::Case::check`]).
    #[error("{origin}: the fluid solver refused the scene: {message}; {fix}")]
    Fluid {
        /// File or label of the case.
        origin: String,
        /// The fluid crate's message.
        message: String,
        /// What to do.
        fix: String,
    },
}

impl CaseError {
    /// The field path (or `--set` key, or `output.dir`) the error is about, where there is one.
    pub fn field(&self) -> Option<&str> {
        match self {
            CaseError::Invalid { field, .. } | CaseError::Formula { field, .. } => Some(field),
            CaseError::Set { key, .. } => Some(key),
            CaseError::Output { .. } => Some("output.dir"),
            _ => None,
        }
    }

    /// A short name of the kind of error: `read`, `syntax`, `schema`, `invalid`, `formula`,
    /// `set`, `output` or `fluid`.
    pub fn kind(&self) -> &'static str {
        match self {
            CaseError::Read { .. } => "read",
            CaseError::Syntax { .. } => "syntax",
            CaseError::Schema { .. } => "schema",
            CaseError::Invalid { .. } => "invalid",
            CaseError::Formula { .. } => "formula",
            CaseError::Set { .. } => "set",
            CaseError::Output { .. } => "output",
            CaseError::Fluid { .. } => "fluid",
        }
    }

    /// Converts ron's error into [`CaseError::Syntax`] or [`CaseError::Schema`], keeping its
    /// position and wording. `text` is the parsed text: a number with a fraction where a
    /// whole number is expected (ron stops at its `.`) is reported as such, with its field.
    pub(crate) fn from_ron(origin: &str, text: &str, e: ron::error::SpannedError) -> Self {
        use ron::Error as E;
        let (line, column) = (e.span.start.line, e.span.start.col);
        if !matches!(e.code, E::Message(_))
            && let Some((field, value)) = fraction_at(text, line, column)
        {
            return CaseError::Schema {
                origin: origin.to_string(),
                line,
                column,
                message: format!("`{field}` takes a whole number, got {value}"),
                fix: format!(
                    "write `{field}` without a fraction, e.g. {}",
                    value.split('.').next().unwrap_or("1")
                ),
            };
        }
        let message = e.code.to_string();
        let schema = matches!(
            e.code,
            E::Message(_)
                | E::NoSuchStructField { .. }
                | E::MissingStructField { .. }
                | E::DuplicateStructField { .. }
                | E::NoSuchEnumVariant { .. }
                | E::InvalidValueForType { .. }
                | E::ExpectedDifferentLength { .. }
                | E::ExpectedDifferentStructName { .. }
                | E::ExpectedNamedStructLike(_)
                | E::ExpectedStructName(_)
                | E::ExpectedOption
                | E::IntegerOutOfBounds
        );
        let origin = origin.to_string();
        if schema {
            CaseError::Schema {
                origin,
                line,
                column,
                message,
                fix: SCHEMA_FIX.to_string(),
            }
        } else {
            CaseError::Syntax {
                origin,
                line,
                column,
                message,
                fix: format!(
                    "fix the RON syntax at this position (brackets, commas, quotes); {SCHEMA_FIX}"
                ),
            }
        }
    }
}

/// The field and the number when ron stopped (1-based `line`, `column`) at the `.` of a
/// number with a fraction written for `field: 10.5` (a whole-number field: ron reads `10`, then
/// expects a comma).
fn fraction_at(text: &str, line: usize, column: usize) -> Option<(String, String)> {
    let l: Vec<char> = text.lines().nth(line.checked_sub(1)?)?.chars().collect();
    let at = column.checked_sub(1)?;
    if l.get(at) != Some(&'.') {
        return None;
    }
    let start = (0..at)
        .rev()
        .find(|&k| !l[k].is_ascii_digit())
        .map_or(0, |k| k + 1);
    let end = (at + 1..l.len())
        .find(|&k| !(l[k].is_ascii_digit() || matches!(l[k], 'e' | 'E' | '-' | '+')))
        .unwrap_or(l.len());
    if start == at || end == at + 1 {
        return None;
    }
    let before: String = l[..start].iter().collect();
    let before = before.trim_end().strip_suffix(':')?.trim_end();
    let name: String = before
        .chars()
        .rev()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    if name.is_empty() {
        return None;
    }
    Some((name, l[start..end].iter().collect()))
}

/// Shorthand for [`CaseError::Invalid`].
pub(crate) fn invalid(
    origin: &str,
    field: impl Into<String>,
    value: impl std::fmt::Display,
    problem: impl Into<String>,
    fix: impl Into<String>,
) -> CaseError {
    CaseError::Invalid {
        origin: origin.to_string(),
        field: field.into(),
        value: value.to_string(),
        problem: problem.into(),
        fix: fix.into(),
    }
}
