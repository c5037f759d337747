//! Errors of the model: a parameter outside what the model (or a command) can
//! run, named as the user typed it. Every "invalid parameter" message of the
//! library and the CLI is an [`InvalidParameter`], so they all read alike:
//! ```text
//! invalid parameter NAME = VALUE: allowed RANGE
//! invalid parameter NAME = VALUE: WHY IT IS REFUSED
//! invalid parameter NAMES: allowed RANGE      (several values at fault together)
//! ```

use std::fmt;

/// What a refused value should have been, or why it is refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Requirement {
    /// The range or form a value must have; shown as `allowed {0}`.
    Allowed(String),
    /// Why the value is refused where no range says it (a file of another
    /// sweep, too little memory); shown as it is.
    Refused(String),
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Requirement::Allowed(allowed) => write!(f, "allowed {allowed}"),
            Requirement::Refused(why) => f.write_str(why),
        }
    }
}

/// Bad input: the parameter, its value and what is allowed. Displayed as
/// `invalid parameter {name} = {value}: allowed {allowed}` (see the module
/// docs for the other two forms).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct InvalidParameter {
    /// As the user names it: a flag (`--chunk`), a configuration key with its
    /// flag (`run.speed_rpm (--speed)`), an argument (`FILE`).
    pub name: String,
    /// The value as typed; `None` where several values together are at fault.
    pub value: Option<String>,
    pub requirement: Requirement,
}

impl InvalidParameter {
    /// `invalid parameter {name} = {value}: allowed {allowed}`.
    pub fn new(
        name: impl fmt::Display,
        value: impl fmt::Display,
        allowed: impl fmt::Display,
    ) -> Self {
        InvalidParameter {
            name: name.to_string(),
            value: Some(value.to_string()),
            requirement: Requirement::Allowed(allowed.to_string()),
        }
    }

    /// `invalid parameter {name} = {value}: {why}`, for a value no range
    /// describes.
    pub fn refused(
        name: impl fmt::Display,
        value: impl fmt::Display,
        why: impl fmt::Display,
    ) -> Self {
        InvalidParameter {
            name: name.to_string(),
            value: Some(value.to_string()),
            requirement: Requirement::Refused(why.to_string()),
        }
    }

    /// `invalid parameter {names}: {requirement}`, for values that are at
    /// fault together (`--members/--cycles`, the shards `IN`).
    pub fn of_several(names: impl fmt::Display, requirement: Requirement) -> Self {
        InvalidParameter {
            name: names.to_string(),
            value: None,
            requirement,
        }
    }
}

/// Characters of a typed value or a parser's message echoed on an error line
/// at most: a 10 MB string in a configuration file is not repeated whole.
pub const MAX_ECHOED_CHARS: usize = 200;

/// `text`, or its beginning and end ([`MAX_ECHOED_CHARS`] characters in all:
/// a parser's message says what it expected last) and how long it was.
pub fn shortened(text: &str) -> String {
    let length = text.chars().count();
    if length <= MAX_ECHOED_CHARS {
        return text.to_string();
    }
    let tail_chars = MAX_ECHOED_CHARS / 4;
    let head: String = text.chars().take(MAX_ECHOED_CHARS - tail_chars).collect();
    let tail: String = text.chars().skip(length - tail_chars).collect();
    format!("{head} … {tail} ({length} characters in all)")
}

impl fmt::Display for InvalidParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid parameter {}", self.name)?;
        if let Some(value) = &self.value {
            write!(f, " = {}", shortened(value))?;
        }
        write!(f, ": {}", self.requirement)
    }
}

/// An error of the model's inputs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    InvalidParameter(#[from] InvalidParameter),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_form_reads_invalid_parameter_name_value_requirement() {
        assert_eq!(
            InvalidParameter::new("--chunk", 0, ">= 1").to_string(),
            "invalid parameter --chunk = 0: allowed >= 1"
        );
        assert_eq!(
            InvalidParameter::refused("FILE", "a.mcap", "cannot read it (gone)").to_string(),
            "invalid parameter FILE = a.mcap: cannot read it (gone)"
        );
        assert_eq!(
            InvalidParameter::of_several(
                "--members/--cycles",
                Requirement::Allowed("members >= 1, cycles >= 2".to_string())
            )
            .to_string(),
            "invalid parameter --members/--cycles: allowed members >= 1, cycles >= 2"
        );
        let model: ModelError = InvalidParameter::new("gear.teeth", 7, ">= 8").into();
        assert_eq!(
            model.to_string(),
            "invalid parameter gear.teeth = 7: allowed >= 8"
        );
    }
}
