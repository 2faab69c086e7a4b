//! Document shape: the JSON value checks every part of a topology shares (objects, arrays,
//! strings, allowed keys) and the rule that numbers appear only as user-stated values.

use serde_json::{Map, Value};

use super::{Validator, type_name};
use crate::diagnostic::{Diagnostic, segment};

impl Validator<'_> {
    pub(super) fn err(
        &mut self,
        code: &'static str,
        at: impl Into<String>,
        msg: impl Into<String>,
    ) -> &mut Diagnostic {
        self.out.push(Diagnostic::error(code, at, msg));
        self.out.last_mut().expect("just pushed")
    }

    pub(super) fn object<'v>(
        &mut self,
        v: &'v Value,
        at: &str,
        what: &str,
    ) -> Option<&'v Map<String, Value>> {
        match v {
            Value::Object(m) => Some(m),
            other => {
                self.err(
                    "wrong-type",
                    at,
                    format!("{what} must be an object, not {}", type_name(other)),
                );
                None
            }
        }
    }

    pub(super) fn array<'v>(
        &mut self,
        v: &'v Value,
        at: &str,
        what: &str,
    ) -> Option<&'v Vec<Value>> {
        match v {
            Value::Array(a) => Some(a),
            other => {
                self.err(
                    "wrong-type",
                    at,
                    format!("{what} must be an array, not {}", type_name(other)),
                );
                None
            }
        }
    }

    pub(super) fn string<'v>(&mut self, v: &'v Value, at: &str, what: &str) -> Option<&'v str> {
        match v {
            Value::String(s) if !s.trim().is_empty() => Some(s),
            Value::String(_) => {
                self.err("empty-string", at, format!("{what} must not be empty"));
                None
            }
            other => {
                self.err(
                    "wrong-type",
                    at,
                    format!("{what} must be a string, not {}", type_name(other)),
                );
                None
            }
        }
    }

    /// Checks that only `allowed` keys appear and that `required` ones do.
    pub(super) fn keys(
        &mut self,
        m: &Map<String, Value>,
        at: &str,
        allowed: &[&str],
        required: &[&str],
        what: &str,
    ) {
        for k in m.keys() {
            if !allowed.contains(&k.as_str()) {
                let d = Diagnostic::error(
                    "unknown-field",
                    format!("{at}/{}", segment(k)),
                    format!("{what} has no field `{k}`"),
                )
                .suggest(k, allowed.iter().copied());
                let d = if d.hint.is_none() {
                    d.hint(format!("fields are {}", allowed.join(", ")))
                } else {
                    d
                };
                self.out.push(d);
            }
        }
        for r in required {
            if !m.contains_key(*r) {
                self.err("missing-field", at, format!("{what} needs `{r}`"));
            }
        }
    }

    /// Numbers may only appear as U values.
    pub(super) fn numbers_outside_u(&mut self, v: &Value, at: &str, in_u_value: bool) {
        match v {
            Value::Number(_) if !in_u_value => {
                self.err("number-outside-u", at, "numbers may only appear as user-stated distances or angles in `constraints`")
                    .hint = Some("geometry comes from the scene catalog; remove the number or state it as a constraint".into());
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    self.numbers_outside_u(x, &format!("{at}/{i}"), false);
                }
            }
            Value::Object(m) => {
                let constraints = at.ends_with("/constraints") && at.starts_with("/relations/");
                for (k, x) in m {
                    let child = format!("{at}/{}", segment(k));
                    if constraints && let Value::Object(q) = x {
                        for (qk, qv) in q {
                            self.numbers_outside_u(
                                qv,
                                &format!("{child}/{}", segment(qk)),
                                qk == "value",
                            );
                        }
                        continue;
                    }
                    self.numbers_outside_u(x, &child, false);
                }
            }
            _ => {}
        }
    }
}
