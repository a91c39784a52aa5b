//! Why a description could not be loaded, each problem located by line and key path.

/// A problem located in the file.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct LocatedProblem {
    /// 1-based line, when the key could be found in the text.
    pub line: Option<usize>,
    /// Key path in the file (`elements.wing.span_m`).
    pub key: String,
    /// What is wrong there.
    pub message: String,
}

/// Why a description could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The file is not valid TOML.
    #[error("{source_name}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// File name or other source label.
        source_name: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// The parser’s message.
        message: String,
    },
    /// The file parses but its values are invalid.
    #[error("{}", format_problems(.source_name, .problems))]
    Invalid {
        /// File name or other source label.
        source_name: String,
        /// Every problem found, with its key.
        problems: Vec<LocatedProblem>,
    },
    /// A `PATH=VALUE` override that is malformed or names no numeric field (the command
    /// line calls them `--set`, a session file `set`).
    /// A `key=value` override does not apply.
    #[error("override {spec}: {why}")]
    Override {
        /// The override as written.
        spec: String,
        /// Why it does not apply.
        why: String,
    },
}

fn format_problems(source_name: &str, problems: &[LocatedProblem]) -> String {
    let mut out = format!("{source_name}: {} problem(s) in the aircraft description", problems.len());
    for p in problems {
        out.push_str(&format!("\n  {}", p.describe(source_name)));
    }
    out
}

impl LocatedProblem {
    /// `file:line: key: message`.
    pub fn describe(&self, source_name: &str) -> String {
        let place = match self.line {
            Some(l) => format!("{source_name}:{l}"),
            None => source_name.to_string(),
        };
        let key = if self.key.is_empty() { String::new() } else { format!("{}: ", self.key) };
        format!("{place}: {key}{}", self.message)
    }
}

impl DescriptionError {
    /// The located problems (empty for syntax and override errors).
    pub fn problems(&self) -> &[LocatedProblem] {
        match self {
            DescriptionError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}
