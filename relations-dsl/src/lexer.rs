//! Tokens of the relation DSL.

use crate::diagnostic::{Diagnostic, Span};

/// A token kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// An identifier or keyword.
    Ident(String),
    /// A number literal.
    Number(f64),
    /// A doc comment line (`/// text`).
    Doc(String),
    /// Punctuation: `( ) { } [ ] , ; : = + - * / ^ | ~ < > <= >= ..`.
    Punct(&'static str),
}

/// A token with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    /// What it is.
    pub tok: Tok,
    /// Where it is.
    pub span: Span,
}

const PUNCT: [&str; 22] = [
    "..", "<=", ">=", "<", ">", "(", ")", "{", "}", "[", "]", ",", ";", ":", "=", "+", "-", "*",
    "/", "^", "|", "~",
];

/// Splits the source into tokens; `//` comments are dropped, `///` doc lines kept.
pub fn lex(source: &str) -> Result<Vec<Token>, Diagnostic> {
    let bytes = source.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if source[i..].starts_with("//") {
            let end = source[i..].find('\n').map_or(source.len(), |n| i + n);
            if source[i..].starts_with("///") {
                let text = source[i + 3..end].trim().to_string();
                tokens.push(Token {
                    tok: Tok::Doc(text),
                    span: Span::new(i, end),
                });
            }
            i = end;
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token {
                tok: Tok::Ident(source[start..i].to_string()),
                span: Span::new(start, i),
            });
            continue;
        }
        if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            // A `.` followed by a digit continues the number; `..` is a range.
            if i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit() {
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'-' || bytes[j] == b'+') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    i = j;
                    while i < bytes.len() && bytes[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text = &source[start..i];
            let value = text.parse::<f64>().map_err(|_| {
                Diagnostic::new(
                    Span::new(start, i),
                    format!("`{text}` is not a number"),
                    "here",
                )
            })?;
            tokens.push(Token {
                tok: Tok::Number(value),
                span: Span::new(start, i),
            });
            continue;
        }
        match PUNCT.iter().find(|p| source[i..].starts_with(**p)) {
            Some(p) => {
                tokens.push(Token {
                    tok: Tok::Punct(p),
                    span: Span::new(i, i + p.len()),
                });
                i += p.len();
            }
            None => {
                let ch = source[i..].chars().next().unwrap_or('?');
                return Err(Diagnostic::new(
                    Span::new(i, i + ch.len_utf8()),
                    format!("unexpected character `{ch}`"),
                    "not part of the relation language",
                ));
            }
        }
    }
    Ok(tokens)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_ranges_and_docs() {
        let toks = lex("/// doc\nx[0..3] 0.5 deg 1e-3 // c").unwrap();
        let kinds: Vec<_> = toks.iter().map(|t| t.tok.clone()).collect();
        assert_eq!(kinds[0], Tok::Doc("doc".into()));
        assert_eq!(kinds[3], Tok::Number(0.0));
        assert_eq!(kinds[4], Tok::Punct(".."));
        assert_eq!(kinds[5], Tok::Number(3.0));
        assert_eq!(kinds[7], Tok::Number(0.5));
        assert_eq!(kinds[9], Tok::Number(1e-3));
        assert_eq!(kinds.len(), 10);
    }
}
