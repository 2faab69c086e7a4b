//! Rewriting one part of a description file in place, so a regenerated part (the fitted
//! spheres) leaves the rest of the file as its author laid it out.

use crate::description::Collision;

/// `text` (a description file) with its top-level `collision` value replaced by `collision`;
/// an error says why the value could not be found.
pub fn with_collision(text: &str, collision: &Collision) -> Result<String, String> {
    let (start, end) = top_level_value(text, "collision")
        .ok_or("no top-level `collision` object to replace (is this a robot description?)")?;
    let spheres: Vec<String> = collision
        .spheres
        .iter()
        .map(|s| {
            format!(
                "      {{ \"center\": {}, \"radius\": {} }}",
                json(&s.center.to_vec()),
                json(&s.radius)
            )
        })
        .collect();
    let links = collision.links.as_ref().map_or(String::new(), |links| {
        let spheres: Vec<String> = links
            .spheres
            .iter()
            .map(|s| {
                format!(
                    "        {{ \"body\": {}, \"center\": {}, \"radius\": {} }}",
                    json(&s.body),
                    json(&s.center.to_vec()),
                    json(&s.radius)
                )
            })
            .collect();
        format!(
            ",\n    \"links\": {{\n      \"count\": {},\n      \"overhang\": {},\n      \"coverage\": {},\n      \"bulk\": {},\n      \"spheres\": [\n{}\n      ]\n    }}",
            links.count,
            json(&links.overhang),
            json(&links.coverage),
            json(&links.bulk),
            spheres.join(",\n")
        )
    });
    let block = format!(
        "{{\n    \"geometry\": {},\n    \"count\": {},\n    \"overhang\": {},\n    \"coverage\": {},\n    \"bulk\": {},\n    \"spheres\": [\n{}\n    ]{links}\n  }}",
        json(&collision.geometry),
        collision.count,
        json(&collision.overhang),
        json(&collision.coverage),
        json(&collision.bulk),
        spheres.join(",\n")
    );
    let written = format!("{}{block}{}", &text[..start], &text[end..]);
    serde_json::from_str::<serde_json::Value>(&written).map_err(|e| e.to_string())?;
    Ok(written)
}

/// A value as compact JSON; a list with a space after each comma, as the shipped files are
/// laid out.
fn json(value: &impl serde::Serialize) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Array(items)) => format!(
            "[{}]",
            items
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Ok(v) => v.to_string(),
        Err(_) => "null".into(),
    }
}

/// The byte range of the object that is `key`'s value in the top-level object of `text`.
fn top_level_value(text: &str, key: &str) -> Option<(usize, usize)> {
    let bytes = text.as_bytes();
    let (mut depth, mut i, mut string_start) = (0usize, 0usize, None);
    let mut key_seen = false;
    let mut value_start = None;
    while i < bytes.len() {
        let b = bytes[i];
        if let Some(s) = string_start {
            match b {
                b'\\' => i += 1,
                b'"' => {
                    string_start = None;
                    key_seen = depth == 1 && &text[s + 1..i] == key && value_start.is_none();
                }
                _ => {}
            }
        } else {
            match b {
                b'"' => string_start = Some(i),
                b'{' | b'[' => {
                    depth += 1;
                    if key_seen && depth == 2 && b == b'{' {
                        value_start = Some(i);
                    }
                    key_seen = false;
                }
                b'}' | b']' => {
                    depth = depth.checked_sub(1)?;
                    if depth == 1
                        && let Some(start) = value_start
                    {
                        return Some((start, i + 1));
                    }
                }
                b':' | b' ' | b'\n' | b'\t' | b'\r' => {}
                _ => key_seen = false,
            }
        }
        i += 1;
    }
    None
}
