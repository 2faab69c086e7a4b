//! Units the DSL accepts, converted to SI (metres, radians).

/// What a parameter or bound measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    /// Metres.
    Length,
    /// Radians.
    Angle,
    /// No unit.
    None,
}

/// The dimension and SI factor of a unit name.
pub fn unit(name: &str) -> Option<(Dimension, f64)> {
    Some(match name {
        "m" => (Dimension::Length, 1.0),
        "cm" => (Dimension::Length, 1e-2),
        "mm" => (Dimension::Length, 1e-3),
        "rad" => (Dimension::Angle, 1.0),
        "deg" => (Dimension::Angle, std::f64::consts::PI / 180.0),
        _ => return None,
    })
}

/// Whether a word is a unit.
pub fn is_unit(name: &str) -> bool {
    unit(name).is_some()
}

impl Dimension {
    /// The dimension a parameter declaration names (`length`, `angle`).
    pub fn of_quantity(name: &str) -> Option<Dimension> {
        match name {
            "length" => Some(Dimension::Length),
            "angle" => Some(Dimension::Angle),
            _ => None,
        }
    }

    /// A lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Dimension::Length => "length",
            Dimension::Angle => "angle",
            Dimension::None => "dimensionless",
        }
    }
}
