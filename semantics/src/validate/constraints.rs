//! Constraints: user-stated quantities checked for name, unit dimension and range, then
//! converted to SI in the form's parameter order with defaults filled in.

use std::collections::BTreeMap;

use relations::ParamSpec;
use serde_json::{Map, Value};

use super::{Validator, type_name};
use crate::diagnostic::{Diagnostic, segment};
use crate::topology::Unit;

const LENGTH_LIMIT_M: f64 = 2.0;
const ANGLE_LIMIT_RAD: f64 = 2.0 * std::f64::consts::PI;

impl Validator<'_> {
    pub(super) fn constraints(
        &mut self,
        value: Option<&Value>,
        at: &str,
        params: &[ParamSpec],
        state_target: Option<f64>,
    ) -> Option<Vec<f64>> {
        let mut values: BTreeMap<&str, f64> = BTreeMap::new();
        let mut ok = true;
        if let Some(v) = value {
            let m = self.object(v, at, "`constraints`")?;
            for (name, q) in m {
                let q_at = format!("{at}/{}", segment(name));
                match self.constraint(name, q, &q_at, params) {
                    Some((spec, si)) => {
                        values.insert(spec.name, si);
                    }
                    None => ok = false,
                }
            }
        }
        if let Some(t) = state_target {
            values.entry("target").or_insert(t);
        }
        let out = self.parameter_values(&values, at, params);
        out.filter(|_| ok)
    }

    /// One stated constraint in SI units, with the parameter it sets.
    fn constraint<'p>(
        &mut self,
        name: &str,
        q: &Value,
        q_at: &str,
        params: &'p [ParamSpec],
    ) -> Option<(&'p ParamSpec, f64)> {
        let Some(spec) = params.iter().find(|p| p.name == name) else {
            let names: Vec<&str> = params.iter().map(|p| p.name).collect();
            let d = Diagnostic::error(
                "unknown-constraint",
                q_at,
                format!("this relation has no parameter `{name}`"),
            )
            .suggest(name, names.iter().copied());
            let d = if d.hint.is_none() {
                d.hint(if names.is_empty() {
                    "it takes no constraints".to_string()
                } else {
                    format!("its parameters are {}", names.join(", "))
                })
            } else {
                d
            };
            self.out.push(d);
            return None;
        };
        let qm = self.object(q, q_at, "a quantity")?;
        self.keys(
            qm,
            q_at,
            &["value", "unit"],
            &["value", "unit"],
            "a quantity",
        );
        let number = self.quantity_value(qm, q_at);
        let unit = self.quantity_unit(qm, q_at);
        let (number, unit) = (number?, unit?);
        let si = self.in_range(spec, number, unit, q_at)?;
        Some((spec, si))
    }

    fn quantity_value(&mut self, qm: &Map<String, Value>, q_at: &str) -> Option<f64> {
        match qm.get("value") {
            Some(Value::Number(n)) => n.as_f64(),
            Some(other) => {
                self.err(
                    "wrong-type",
                    format!("{q_at}/value"),
                    format!("a value must be a number, not {}", type_name(other)),
                );
                None
            }
            None => None,
        }
    }

    fn quantity_unit(&mut self, qm: &Map<String, Value>, q_at: &str) -> Option<Unit> {
        match qm.get("unit") {
            Some(Value::String(u)) => match Unit::parse(u) {
                Some(unit) => Some(unit),
                None => {
                    let d = Diagnostic::error(
                        "unknown-unit",
                        format!("{q_at}/unit"),
                        format!("`{u}` is not a unit"),
                    )
                    .suggest(u, ["m", "cm", "mm", "deg", "rad"]);
                    let d = if d.hint.is_none() {
                        d.hint("units are m, cm, mm, deg, rad")
                    } else {
                        d
                    };
                    self.out.push(d);
                    None
                }
            },
            Some(other) => {
                self.err(
                    "wrong-type",
                    format!("{q_at}/unit"),
                    format!("a unit must be a string, not {}", type_name(other)),
                );
                None
            }
            None => None,
        }
    }

    /// The value in SI units when its unit measures the parameter's quantity and it is within
    /// the limit for that quantity.
    fn in_range(&mut self, spec: &ParamSpec, number: f64, unit: Unit, q_at: &str) -> Option<f64> {
        let name = spec.name;
        if unit.quantity() != spec.quantity {
            self.err(
                "unit-dimension",
                format!("{q_at}/unit"),
                format!(
                    "`{name}` is a {}, but `{}` is a unit of {}",
                    spec.quantity,
                    unit.symbol(),
                    unit.quantity()
                ),
            )
            .hint = Some(if spec.quantity == "length" {
                "use m, cm or mm".into()
            } else {
                "use deg or rad".into()
            });
            return None;
        }
        let si = number * unit.to_si();
        let (general, in_unit) = if spec.quantity == "length" {
            (LENGTH_LIMIT_M, (1.0, "m"))
        } else {
            (ANGLE_LIMIT_RAD, (1f64.to_degrees(), "deg"))
        };
        let limit = spec.limit.unwrap_or(general);
        if !si.is_finite() || si.abs() > limit {
            let bound = format!("|{name}| ≤ {} {}", limit * in_unit.0, in_unit.1);
            let message = match spec.limit {
                Some(_) => format!(
                    "`{name}` = {number} {} is beyond what the relation's form declares: {bound}",
                    unit.symbol()
                ),
                None => format!("`{name}` = {number} is out of range ({bound})"),
            };
            self.err("value-range", format!("{q_at}/value"), message);
            return None;
        }
        Some(si)
    }

    /// Values in the form's parameter order; `None` after reporting every parameter that is
    /// neither stated nor defaulted.
    fn parameter_values(
        &mut self,
        values: &BTreeMap<&str, f64>,
        at: &str,
        params: &[ParamSpec],
    ) -> Option<Vec<f64>> {
        let mut out = Vec::new();
        let mut ok = true;
        for p in params {
            match (values.get(p.name), p.default) {
                (Some(v), _) => out.push(*v),
                (None, Some(d)) => out.push(d),
                (None, None) => {
                    self.err(
                        "missing-constraint",
                        at,
                        format!(
                            "this relation needs the user to state `{}` ({})",
                            p.name, p.quantity
                        ),
                    );
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }
}
