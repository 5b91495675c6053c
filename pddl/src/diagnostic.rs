//! Diagnostics: what is wrong with a PDDL file, where, and what was expected there.
//!
//! Parsing and checking report [`Diagnostic`]s that point into the source by byte [`Span`]; a
//! [`SourceFile`] turns spans into `line:column` and source lines for display. The library never
//! prints: callers render diagnostics as they like (the `apf` CLI uses miette).
//!
//! ```
//! use apf_pddl::{parse, SourceFile};
//! let source = SourceFile::new("broken.pddl", "(define (domain d)\n  (:predicates (p ?x)))\n)");
//! let error = parse(&source.text).unwrap_err();
//! let location = source.location(error.span.start);
//! assert_eq!((location.line, location.column), (3, 1));
//! ```

use crate::ast::Span;
use serde::Serialize;
use std::fmt;

/// How serious a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Severity {
    /// The file is accepted, but something is off (a construct used without its requirement).
    Warning,
    /// The file is rejected.
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// What kind of fault a diagnostic reports; its `Display` is the diagnostic's headline.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, Serialize)]
pub enum DiagnosticKind {
    /// The text does not follow PDDL's grammar.
    #[error("syntax error: expected {expected}, found {found}")]
    Syntax {
        /// What the grammar allows at this point.
        expected: String,
        /// What is there instead.
        found: String,
    },
    /// A `(` that is never closed.
    #[error("unclosed parenthesis")]
    UnclosedParenthesis,
    /// A `)` that closes nothing.
    #[error("unmatched closing parenthesis")]
    UnmatchedParenthesis,
    /// Parentheses nested deeper than the parser accepts.
    #[error("parentheses nested deeper than {limit} levels")]
    TooDeep {
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// The bytes are not UTF-8 text.
    #[error("the file is not UTF-8 text")]
    InvalidUtf8,
    /// The file holds nothing but whitespace and comments.
    #[error("empty file")]
    Empty,
    /// A domain was needed and a problem was given, or the reverse.
    #[error("expected a {expected}, found a {found}")]
    WrongFileKind {
        /// `domain` or `problem`.
        expected: String,
        /// `domain` or `problem`.
        found: String,
    },
    /// A requirement flag PDDL does not define.
    #[error("unknown requirement `:{0}`")]
    UnknownRequirement(String),
    /// A requirement PDDL defines but apf does not plan with.
    #[error("requirement `:{0}` is not supported by apf")]
    UnsupportedRequirement(String),
    /// A construct used without declaring the requirement that allows it.
    #[error("{construct} used without requirement `:{requirement}`")]
    MissingRequirement {
        /// The construct, such as "negative precondition".
        construct: String,
        /// The requirement that allows it.
        requirement: String,
    },
    /// A name defined twice.
    #[error("duplicate {what} `{name}`")]
    Duplicate {
        /// What kind of thing: type, constant, object, predicate, function, action, parameter.
        what: String,
        /// The name.
        name: String,
    },
    /// A type that is not declared.
    #[error("undeclared type `{0}`")]
    UndeclaredType(String),
    /// A type that is its own ancestor.
    #[error("type `{0}` is its own ancestor")]
    TypeCycle(String),
    /// A predicate that is not declared.
    #[error("undeclared predicate `{0}`")]
    UndeclaredPredicate(String),
    /// A function that is not declared.
    #[error("undeclared function `{0}`")]
    UndeclaredFunction(String),
    /// A constant (in a domain) or object (in a problem) that is not declared.
    #[error("undeclared {what} `{name}`")]
    UndeclaredObject {
        /// `constant` or `object or constant`.
        what: String,
        /// The name.
        name: String,
    },
    /// A variable not bound by the action's parameters or an enclosing quantifier.
    #[error("free variable `?{0}`")]
    FreeVariable(String),
    /// A predicate or function applied to the wrong number of arguments.
    #[error("`{name}` takes {expected} argument{plural}, found {found}", plural = if *expected == 1 { "" } else { "s" })]
    WrongArity {
        /// The predicate or function.
        name: String,
        /// How many it takes.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// An argument whose type does not fit the parameter.
    #[error("`{argument}` of type `{found}` is not a `{expected}`")]
    WrongType {
        /// The argument as written.
        argument: String,
        /// The parameter's type.
        expected: String,
        /// The argument's type.
        found: String,
    },
    /// A problem that names a domain other than the one it is checked against.
    #[error("problem is for domain `{found}`, not `{expected}`")]
    DomainMismatch {
        /// The domain's name.
        expected: String,
        /// The name the problem gives.
        found: String,
    },
    /// A derived predicate whose head also appears in an action effect.
    #[error("derived predicate `{0}` is changed by an action effect")]
    DerivedInEffect(String),
    /// A derived predicate listed among the initial facts.
    #[error("derived predicate `{0}` is listed in `:init`")]
    DerivedInInit(String),
    /// A number PDDL cannot hold (overflow to infinity).
    #[error("number `{0}` is out of range")]
    NumberOutOfRange(String),
}

/// A secondary location that explains a diagnostic ("first defined here").
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Related {
    /// Where.
    pub span: Span,
    /// What is there.
    pub message: String,
}

/// One fault found in a PDDL file: what, where, and what was expected instead.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong; its `Display` is the headline.
    pub kind: DiagnosticKind,
    /// The offending text.
    pub span: Span,
    /// A short text for under the caret: usually what was expected there.
    pub label: String,
    /// An optional hint on how to fix it.
    pub help: Option<String>,
    /// Further locations in the same file that explain it.
    pub related: Vec<Related>,
}

impl Diagnostic {
    /// An error at `span`, with `label` under the caret.
    pub fn error(kind: DiagnosticKind, span: Span, label: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            kind,
            span,
            label: label.into(),
            help: None,
            related: Vec::new(),
        }
    }

    /// A warning at `span`, with `label` under the caret.
    pub fn warning(kind: DiagnosticKind, span: Span, label: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(kind, span, label)
        }
    }

    /// The same diagnostic with a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// The same diagnostic with a secondary location.
    pub fn with_related(mut self, span: Span, message: impl Into<String>) -> Self {
        self.related.push(Related {
            span,
            message: message.into(),
        });
        self
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// `path:line:col: severity: headline (label)`, one line, as compilers print; headline and
    /// label are cut to [`MAX_MESSAGE_CHARS`] each, as they may quote a token of any length.
    pub fn one_line(&self, source: &SourceFile) -> String {
        let location = source.location(self.span.start);
        format!(
            "{}:{}:{}: {}: {} ({})",
            source.name,
            location.line,
            location.column,
            self.severity,
            shorten(&self.kind.to_string(), MAX_MESSAGE_CHARS),
            shorten(&self.label, MAX_MESSAGE_CHARS)
        )
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} ({})", self.severity, self.kind, self.label)
    }
}

impl std::error::Error for Diagnostic {}

/// The most characters of a message (headline, label, help) worth showing: messages quote the
/// offending token, and a token may be megabytes long.
pub const MAX_MESSAGE_CHARS: usize = 200;

/// `text` cut to at most `max_chars` characters, the cut marked with `…`.
///
/// ```
/// assert_eq!(apf_pddl::diagnostic::shorten("abcdef", 4), "abc…");
/// assert_eq!(apf_pddl::diagnostic::shorten("abc", 4), "abc");
/// ```
pub fn shorten(text: &str, max_chars: usize) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(max_chars) {
        None => std::borrow::Cow::Borrowed(text),
        Some(_) => {
            let keep = max_chars.saturating_sub(1);
            let end = text.char_indices().nth(keep).map_or(text.len(), |(i, _)| i);
            std::borrow::Cow::Owned(format!("{}…", &text[..end]))
        }
    }
}

/// A 1-based line and column (counted in characters) in a source text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

/// A named source text with a line index, for turning spans into locations.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The name shown in diagnostics, usually the path.
    pub name: String,
    /// The text.
    pub text: String,
    line_starts: Vec<usize>,
}

impl SourceFile {
    /// A source named `name` holding `text`.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(index, _)| index + 1))
            .collect();
        SourceFile {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// A source from raw bytes; bytes that are not UTF-8 are an error located at the first bad byte.
    pub fn from_bytes(name: impl Into<String>, bytes: Vec<u8>) -> Result<Self, (Self, Diagnostic)> {
        let name = name.into();
        match String::from_utf8(bytes) {
            Ok(text) => Ok(SourceFile::new(name, text)),
            Err(error) => {
                let valid = error.utf8_error().valid_up_to();
                // Keep the readable part so the diagnostic can show the line it is on.
                // The valid prefix is unchanged by the lossy conversion, so `valid` is also the
                // offset of the replacement character standing for the first bad byte.
                let readable = String::from_utf8_lossy(error.as_bytes()).into_owned();
                let end = valid + char::REPLACEMENT_CHARACTER.len_utf8();
                let diagnostic = Diagnostic::error(
                    DiagnosticKind::InvalidUtf8,
                    Span::new(valid, end),
                    format!(
                        "byte {valid} (0x{:02X}) is not valid UTF-8",
                        error.as_bytes()[valid]
                    ),
                )
                .with_help("PDDL files are plain text; save the file as UTF-8 (or ASCII)");
                Err((SourceFile::new(name, readable), diagnostic))
            }
        }
    }

    /// The line and column of byte `offset` (clamped to the text).
    pub fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let line_index = self.line_starts.partition_point(|&start| start <= offset) - 1;
        let line_start = self.line_starts[line_index];
        let column = self
            .text
            .get(line_start..offset)
            .map_or(offset - line_start, |prefix| prefix.chars().count())
            + 1;
        Location {
            line: line_index + 1,
            column,
        }
    }

    /// How many lines the text has (a final line break starts an empty last line).
    pub fn line_count(&self) -> usize {
        self.line_starts.len()
    }

    /// The 0-based index of the line holding byte `offset` (clamped to the text), found by
    /// binary search: renderers ask this per span, so it must not scan the text.
    pub fn line_index(&self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        self.line_starts.partition_point(|&start| start <= offset) - 1
    }

    /// The byte range of 0-based line `index`, without its line break (`\n` or `\r\n`);
    /// empty past the last line.
    pub fn line_bytes(&self, index: usize) -> std::ops::Range<usize> {
        let Some(&start) = self.line_starts.get(index) else {
            return self.text.len()..self.text.len();
        };
        let end = self
            .line_starts
            .get(index + 1)
            .map_or(self.text.len(), |&next| next - 1);
        let end = if end > start && self.text.as_bytes()[end - 1] == b'\r' {
            end - 1
        } else {
            end
        };
        start..end
    }

    /// The text of 1-based line `line`, without its line break.
    pub fn line_text(&self, line: usize) -> &str {
        let Some(&start) = self.line_starts.get(line.wrapping_sub(1)) else {
            return "";
        };
        let end = self
            .line_starts
            .get(line)
            .map_or(self.text.len(), |&next| next - 1);
        self.text[start..end].trim_end_matches('\r')
    }
}
