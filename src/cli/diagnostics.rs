//! Rendering library diagnostics for people, through miette: file:line:col, the source line,
//! a caret under the fault, and what was expected there. PDDL diagnostics and scene errors are
//! drawn alike: both become a [`Fault`] first.
//!
//! miette is handed an excerpt, never the whole file: the few lines around the fault, each
//! longer than [`WINDOW_BYTES`] cut to a window around the spans on it, with `…` where it was cut.
//! That bounds what one diagnostic prints whatever the file's shape (a minified 20 MB line would
//! otherwise be repeated by every diagnostic on it), keeps miette's column arithmetic below the
//! 65,535 at which its formatting panics, and costs a binary search per span instead of the scan
//! from the file's start that miette's own `str` source does. Messages are cut too, as they may
//! quote a token of any length; and should miette still fail, the diagnostic is printed as one
//! plain line.

use apf_pddl::ast::Span;
use apf_pddl::diagnostic::{shorten, Related, MAX_MESSAGE_CHARS};
use apf_pddl::{Diagnostic, Severity, SourceFile};
use miette::{
    GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteError, MietteSpanContents,
    SourceCode, SourceSpan, SpanContents,
};
use std::fmt;
use std::io::IsTerminal;
use std::ops::Range;

/// Lines longer than this (in bytes) are cut to a window of about this size around their spans.
const WINDOW_BYTES: usize = 160;
/// How much of the window goes before the first span on the line.
const WINDOW_LEAD: usize = 40;
/// The most lines one excerpt shows; related spans farther from the fault are named in a note.
const MAX_EXCERPT_LINES: usize = 16;
/// Lines of context miette shows around a label (its default).
const CONTEXT_LINES: usize = 1;

/// The diagnostics printed per file; the rest are counted in one closing line.
pub const MAX_PER_FILE: usize = 50;

/// One line of the excerpt: where it came from and how it was cut.
struct ExcerptLine {
    /// Real byte column of the excerpt line's first byte, less the `…` put before it: adding
    /// it to a column in the excerpt gives the column in the file.
    column_shift: isize,
}

/// A contiguous run of the file's lines, each possibly cut, as miette's source.
struct Excerpt {
    name: String,
    text: String,
    /// 0-based index in the file of the excerpt's first line.
    first_line: usize,
    lines: Vec<ExcerptLine>,
}

impl SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner = self
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        // Column only means something when no context line comes first (miette's own rule).
        let line_in_excerpt = inner.line();
        let column = match self.lines.get(line_in_excerpt) {
            Some(line) if context_lines_before == 0 => {
                (inner.column() as isize + line.column_shift).max(0) as usize
            }
            _ => inner.column(),
        };
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            line_in_excerpt + self.first_line,
            column,
            // miette's own sources count line breaks from the file's start here, and merge
            // neighbouring snippets by it: shifted like the line, it merges as before.
            inner.line_count() + self.first_line,
        )))
    }
}

/// A span of the diagnostic, in the file, with its label.
struct Label {
    span: Range<usize>,
    message: String,
    primary: bool,
}

/// A located fault in a file, whatever found it: the PDDL checker or the scene reader.
pub struct Fault {
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong.
    pub headline: String,
    /// The offending text.
    pub span: Span,
    /// A short text for under the caret.
    pub label: String,
    /// An optional hint on how to fix it.
    pub help: Option<String>,
    /// Further places that explain it.
    pub related: Vec<Related>,
}

impl From<&Diagnostic> for Fault {
    fn from(diagnostic: &Diagnostic) -> Self {
        Fault {
            severity: diagnostic.severity,
            headline: diagnostic.kind.to_string(),
            span: diagnostic.span,
            label: diagnostic.label.clone(),
            help: diagnostic.help.clone(),
            related: diagnostic.related.clone(),
        }
    }
}

impl Fault {
    /// `path:line:col: severity: headline (label)`, for when miette cannot draw it.
    fn one_line(&self, source: &SourceFile) -> String {
        let location = source.location(self.span.start);
        format!(
            "{}:{}:{}: {}: {} ({})",
            source.name,
            location.line,
            location.column,
            self.severity,
            shorten(&self.headline, MAX_MESSAGE_CHARS),
            shorten(&self.label, MAX_MESSAGE_CHARS)
        )
    }
}

/// The fault with its spans moved into an excerpt, ready for miette.
struct Report {
    severity: Severity,
    headline: String,
    help: Option<String>,
    labels: Vec<(SourceSpan, String, bool)>,
    excerpt: Excerpt,
}

impl fmt::Debug for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl std::error::Error for Report {}

impl miette::Diagnostic for Report {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.help
            .as_ref()
            .map(|help| Box::new(help) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.excerpt)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().map(
            |(span, message, primary)| {
                if *primary {
                    LabeledSpan::new_primary_with_span(Some(message.clone()), *span)
                } else {
                    LabeledSpan::new_with_span(Some(message.clone()), *span)
                }
            },
        )))
    }
}

/// The largest char boundary of `text` at or before `index`.
fn floor_boundary(text: &str, index: usize) -> usize {
    let mut index = index.min(text.len());
    while !text.is_char_boundary(index) {
        index -= 1;
    }
    index
}

/// Builds the report: picks the lines, cuts them, moves the spans into the excerpt. Related spans
/// that do not fit the excerpt are named, with their line, in the help text.
fn report(diagnostic: &Fault, source: &SourceFile) -> Report {
    let text = source.text.as_str();
    // Each span cut to its first line: a span over a thousand lines would show them all.
    let clip = |span: apf_pddl::ast::Span| -> Range<usize> {
        let start = floor_boundary(text, span.start);
        let line = source.line_bytes(source.line_index(start));
        let end = floor_boundary(text, span.end.clamp(start, line.end.max(start)));
        start..end
    };
    let mut labels = vec![Label {
        span: clip(diagnostic.span),
        message: shorten(&diagnostic.label, MAX_MESSAGE_CHARS).into_owned(),
        primary: true,
    }];
    let primary_line = source.line_index(labels[0].span.start);
    let mut notes = Vec::new();
    for related in &diagnostic.related {
        let span = clip(related.span);
        let line = source.line_index(span.start);
        let message = shorten(&related.message, MAX_MESSAGE_CHARS).into_owned();
        if line.abs_diff(primary_line) + 2 * CONTEXT_LINES < MAX_EXCERPT_LINES {
            labels.push(Label {
                span,
                message,
                primary: false,
            });
        } else {
            notes.push(format!("{message}: line {}", line + 1));
        }
    }
    let label_lines = || {
        labels
            .iter()
            .map(|label| source.line_index(label.span.start))
    };
    let first_line = label_lines()
        .min()
        .unwrap_or(0)
        .saturating_sub(CONTEXT_LINES);
    let last_line = (label_lines().max().unwrap_or(0) + CONTEXT_LINES)
        .min(source.line_count().saturating_sub(1));

    let mut excerpt = Excerpt {
        name: source.name.clone(),
        text: String::new(),
        first_line,
        lines: Vec::new(),
    };
    let mut moved: Vec<Option<Range<usize>>> = vec![None; labels.len()];
    for line_index in first_line..=last_line {
        let bytes = source.line_bytes(line_index);
        let line = &text[bytes.clone()];
        // The window: the whole line when short, else around the first span that starts on it.
        let window = if line.len() <= WINDOW_BYTES {
            0..line.len()
        } else {
            let anchor = labels
                .iter()
                .filter(|label| bytes.contains(&label.span.start) || label.span.start == bytes.end)
                .map(|label| label.span.start - bytes.start)
                .min()
                .unwrap_or(0);
            let start = floor_boundary(line, anchor.saturating_sub(WINDOW_LEAD));
            let end = floor_boundary(line, start + WINDOW_BYTES);
            start..end
        };
        let cut_before = window.start > 0;
        let cut_after = window.end < line.len();
        if line_index > first_line {
            excerpt.text.push('\n');
        }
        let prefix = if cut_before { "…" } else { "" };
        excerpt.text.push_str(prefix);
        let body_start = excerpt.text.len();
        excerpt.text.push_str(&line[window.clone()]);
        if cut_after {
            excerpt.text.push('…');
        }
        excerpt.lines.push(ExcerptLine {
            column_shift: window.start as isize - prefix.len() as isize,
        });
        let real_window = bytes.start + window.start..bytes.start + window.end;
        for (label, slot) in labels.iter().zip(moved.iter_mut()) {
            let span = &label.span;
            if slot.is_none()
                && (real_window.contains(&span.start) || span.start == real_window.end)
            {
                let start = body_start + (span.start - real_window.start);
                let end = body_start + (span.end.min(real_window.end) - real_window.start);
                *slot = Some(start..end.max(start));
            }
        }
    }

    let mut spans = Vec::new();
    for (label, slot) in labels.into_iter().zip(moved) {
        match slot {
            Some(range) => spans.push((
                SourceSpan::from((range.start, range.end - range.start)),
                label.message,
                label.primary,
            )),
            None if label.primary => {}
            None => notes.push(format!(
                "{}: line {}",
                label.message,
                source.line_index(label.span.start) + 1
            )),
        }
    }
    let mut help = diagnostic
        .help
        .as_deref()
        .map(|help| shorten(help, MAX_MESSAGE_CHARS).into_owned());
    if !notes.is_empty() {
        let notes = format!("see also: {}", notes.join("; "));
        help = Some(match help {
            Some(help) => format!("{help}\n{notes}"),
            None => notes,
        });
    }
    Report {
        severity: diagnostic.severity,
        headline: shorten(&diagnostic.headline, MAX_MESSAGE_CHARS).into_owned(),
        help,
        labels: spans,
        excerpt,
    }
}

/// The diagnostic as miette draws it: colour on a terminal, plain Unicode otherwise; one plain
/// line should miette fail.
pub fn render(diagnostic: &Diagnostic, source: &SourceFile) -> String {
    render_fault(&Fault::from(diagnostic), source)
}

/// A fault as miette draws it, as [`render`] does a diagnostic.
pub fn render_fault(diagnostic: &Fault, source: &SourceFile) -> String {
    let theme = if std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none() {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let report = report(diagnostic, source);
    let mut out = String::new();
    let handler = GraphicalReportHandler::new_themed(theme).with_width(100);
    if handler.render_report(&mut out, &report).is_err() {
        out = diagnostic.one_line(source) + "\n";
    }
    out
}

/// The line closing a file's diagnostics when more than [`MAX_PER_FILE`] were found.
pub fn more_line(source: &SourceFile, left_out: &[Diagnostic]) -> String {
    let errors = left_out.iter().filter(|d| d.is_error()).count();
    let warnings = left_out.len() - errors;
    format!(
        "{}: {} more diagnostic{} not shown ({errors} error{}, {warnings} warning{}); the first {MAX_PER_FILE} are above\n",
        source.name,
        left_out.len(),
        if left_out.len() == 1 { "" } else { "s" },
        if errors == 1 { "" } else { "s" },
        if warnings == 1 { "" } else { "s" },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use apf_pddl::DiagnosticKind;

    #[test]
    fn a_fault_far_along_a_line_is_shown_in_a_window_with_its_real_column() {
        let text = format!("{}(undeclared ?x)", " ".repeat(100_000));
        let source = SourceFile::new("long.pddl", text);
        let diagnostic = Diagnostic::error(
            DiagnosticKind::UndeclaredPredicate("undeclared".into()),
            Span::new(100_001, 100_011),
            "expected a declared predicate",
        );
        let out = render(&diagnostic, &source);
        assert!(out.contains("[long.pddl:1:100002]"), "{out}");
        assert!(out.contains("…"), "{out}");
        assert!(out.len() < 1_500, "{} bytes:\n{out}", out.len());
    }

    #[test]
    fn related_places_far_away_are_named_not_drawn() {
        let text = "(a)\n".repeat(1_000);
        let source = SourceFile::new("far.pddl", text);
        let diagnostic = Diagnostic::error(
            DiagnosticKind::Duplicate {
                what: "action".into(),
                name: "a".into(),
            },
            Span::new(3_997, 3_998),
            "defined again here",
        )
        .with_related(Span::new(1, 2), "first defined here");
        let out = render(&diagnostic, &source);
        assert!(
            out.contains("see also: first defined here: line 1"),
            "{out}"
        );
        assert!(out.lines().count() < 15, "{out}");
    }
}
