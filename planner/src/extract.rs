//! The JSON document inside a model's reply: the whole reply, a fenced code block, or the
//! first balanced `{…}` in surrounding prose, whichever parses first.

use serde_json::Value;

/// Why a reply holds no JSON document.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExtractError {
    /// The reply is empty.
    #[error("the reply is empty")]
    Empty,
    /// Nothing in it parses as a JSON object.
    #[error("no JSON object in the reply: {0}")]
    NoObject(String),
}

/// Extracts the JSON object a model replied with.
pub fn json_object(reply: &str) -> Result<Value, ExtractError> {
    let text = reply.trim();
    if text.is_empty() {
        return Err(ExtractError::Empty);
    }
    let whole = serde_json::from_str::<Value>(text);
    if let Ok(v @ Value::Object(_)) = whole {
        return Ok(v);
    }
    for block in fenced_blocks(text) {
        if let Ok(v @ Value::Object(_)) = serde_json::from_str::<Value>(block.trim()) {
            return Ok(v);
        }
    }
    let mut from = 0;
    while let Some(offset) = text[from..].find('{') {
        let start = from + offset;
        if let Some(end) = balanced_end(&text[start..])
            && let Ok(v @ Value::Object(_)) =
                serde_json::from_str::<Value>(&text[start..start + end])
        {
            return Ok(v);
        }
        from = start + 1;
    }
    Err(ExtractError::NoObject(match whole {
        Err(e) => format!("line {}, column {}: {e}", e.line(), e.column()),
        Ok(_) => "the reply is JSON but not an object".into(),
    }))
}

/// Bodies of ``` fenced blocks, in order (an info string such as `json` is skipped).
fn fenced_blocks(text: &str) -> Vec<&str> {
    let mut blocks = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find("```") {
        let after = &rest[open + 3..];
        let body_start = after.find('\n').map_or(after.len(), |n| n + 1);
        let body = &after[body_start..];
        let Some(close) = body.find("```") else { break };
        blocks.push(&body[..close]);
        rest = &body[close + 3..];
    }
    blocks
}

/// Byte length of the balanced object starting at `text[0] == '{'`, skipping braces in strings.
fn balanced_end(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (i, c) in text.char_indices() {
        if in_string {
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_string = true,
            '{' => depth += 1,
            '}' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(i + 1);
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_object_in_each_wrapping() {
        let expect = serde_json::json!({"a": "}{"});
        assert_eq!(json_object(r#" {"a": "}{"} "#).unwrap(), expect);
        assert_eq!(
            json_object("Here:\n```json\n{\"a\": \"}{\"}\n```\nDone.").unwrap(),
            expect
        );
        assert_eq!(
            json_object("Sure! {\"a\": \"}{\"} hope this helps {").unwrap(),
            expect
        );
    }

    #[test]
    fn rejects_what_holds_no_object() {
        assert_eq!(json_object("  "), Err(ExtractError::Empty));
        assert!(matches!(
            json_object("[1, 2]"),
            Err(ExtractError::NoObject(_))
        ));
        assert!(matches!(
            json_object("{\"a\": 1"),
            Err(ExtractError::NoObject(_))
        ));
        assert!(matches!(
            json_object("no braces at all"),
            Err(ExtractError::NoObject(_))
        ));
    }
}
