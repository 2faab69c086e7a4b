//! How a relation's output is used: what the vocabulary declares per relation type and a
//! form declares per `sense` item.

/// How a relation's output is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// Drive the output to zero.
    Equality,
    /// Keep the output non-negative (a margin).
    Inequality,
}

impl Sense {
    /// The keyword in `.rel` files.
    pub fn name(self) -> &'static str {
        match self {
            Sense::Equality => "equality",
            Sense::Inequality => "inequality",
        }
    }
}
