//! Diagnostics with byte spans, rendered as `file:line:col` snippets with a caret.

use std::fmt;

/// A byte range `[start, end)` of the `.rel` source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end`.
    pub fn new(start: usize, end: usize) -> Self {
        Self { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// One problem found in a `.rel` file.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// What is wrong, in one sentence.
    pub message: String,
    /// Where.
    pub span: Span,
    /// A short label printed under the caret.
    pub label: String,
    /// An optional hint on how to fix it.
    pub note: Option<String>,
}

impl Diagnostic {
    /// A diagnostic at `span`.
    pub fn new(span: Span, message: impl Into<String>, label: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            span,
            label: label.into(),
            note: None,
        }
    }

    /// Adds a hint.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }

    /// Renders the diagnostic against the source it points into.
    pub fn render(&self, file: &str, source: &str) -> String {
        let mut out = format!("error: {}\n", self.message);
        out.push_str(&snippet(self.span, &self.label, file, source));
        if let Some(note) = &self.note {
            let gutter = " ".repeat(line_of(source, self.span.start).to_string().len());
            out.push_str(&format!("\n{gutter} = note: {note}"));
        }
        out
    }
}

fn line_of(source: &str, at: usize) -> usize {
    source[..at.min(source.len())].matches('\n').count() + 1
}

/// `--> file:line:col`, the source line and a caret under `span` with `label`.
pub fn snippet(span: Span, label: &str, file: &str, source: &str) -> String {
    let start = span.start.min(source.len());
    let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = source[start..]
        .find('\n')
        .map_or(source.len(), |i| start + i);
    let line_no = line_of(source, start);
    let col = source[line_start..start].chars().count() + 1;
    let text = &source[line_start..line_end];
    let width = source[start..span.end.clamp(start, line_end)]
        .chars()
        .count()
        .max(1);
    let gutter = " ".repeat(line_no.to_string().len());
    format!(
        "{gutter}--> {file}:{line_no}:{col}\n{gutter} |\n{line_no} | {text}\n{gutter} | {}{} {label}",
        " ".repeat(col - 1),
        "^".repeat(width),
    )
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} (bytes {}..{})",
            self.message, self.span.start, self.span.end
        )
    }
}

/// Several diagnostics, in source order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Renders all diagnostics.
    pub fn render(&self, file: &str, source: &str) -> String {
        self.0
            .iter()
            .map(|d| d.render(file, source))
            .collect::<Vec<_>>()
            .join("\n\n")
    }
}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Diagnostics(vec![d])
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.0 {
            writeln!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

pub use relations_core::suggest::closest;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_line_column_and_caret() {
        let src = "form a(S: Line, R: Line) {\n    rank 7;\n}\n";
        let at = src.find('7').unwrap();
        let d = Diagnostic::new(Span::new(at, at + 1), "rank mismatch", "declared here");
        let text = d.render("forms/a.rel", src);
        assert!(text.contains("--> forms/a.rel:2:10"), "{text}");
        assert!(text.contains("|          ^ declared here"), "{text}");
    }
}
