//! Primitive kinds, their coefficient layouts, and how local displacements move them.

/// A geometric primitive a relation form takes as subject or reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// A point `p`.
    Point,
    /// A line through `p` along `d`.
    Line,
    /// A plane through `p` with normal `n`.
    Plane,
    /// A circle with centre `c`, normal `n`, radius `r` and zero-angle direction `u`.
    Circle,
    /// A sphere with centre `c` and radius `r`.
    Sphere,
    /// A free direction `d`.
    Direction,
    /// A frame: origin `p` and unit quaternion `q = (w, x, y, z)`.
    Frame,
}

/// How a group of coefficients responds to a local displacement (ω, v) about the anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The anchor itself: moves with `v`.
    Anchor,
    /// A direction: turns with `ω × d`.
    Direction,
    /// A length: unchanged.
    Scalar,
    /// A unit quaternion: `q̇ = ½ (0, ω) ⊗ q`.
    Rotor,
}

/// A named group of coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// Name in the layout (`p`, `d`, `n`, `r`, `u`, `q`, `c`).
    pub name: &'static str,
    /// How it moves.
    pub role: Role,
    /// Offset in the coefficient array.
    pub offset: usize,
    /// Number of coefficients.
    pub len: usize,
}

const fn field(name: &'static str, role: Role, offset: usize, len: usize) -> Field {
    Field {
        name,
        role,
        offset,
        len,
    }
}

const POINT: &[Field] = &[field("p", Role::Anchor, 0, 3)];
const DIRECTION: &[Field] = &[field("d", Role::Direction, 0, 3)];
const LINE: &[Field] = &[
    field("p", Role::Anchor, 0, 3),
    field("d", Role::Direction, 3, 3),
];
const PLANE: &[Field] = &[
    field("p", Role::Anchor, 0, 3),
    field("n", Role::Direction, 3, 3),
];
const CIRCLE: &[Field] = &[
    field("c", Role::Anchor, 0, 3),
    field("n", Role::Direction, 3, 3),
    field("r", Role::Scalar, 6, 1),
    field("u", Role::Direction, 7, 3),
];
const SPHERE: &[Field] = &[
    field("c", Role::Anchor, 0, 3),
    field("r", Role::Scalar, 3, 1),
];
const FRAME: &[Field] = &[
    field("p", Role::Anchor, 0, 3),
    field("q", Role::Rotor, 3, 4),
];

impl Kind {
    /// All kinds, in declaration order.
    pub const ALL: [Kind; 7] = [
        Kind::Point,
        Kind::Line,
        Kind::Plane,
        Kind::Circle,
        Kind::Sphere,
        Kind::Direction,
        Kind::Frame,
    ];

    /// The kind a name denotes.
    pub fn parse(name: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The name used in `.rel` files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Point => "Point",
            Kind::Line => "Line",
            Kind::Plane => "Plane",
            Kind::Circle => "Circle",
            Kind::Sphere => "Sphere",
            Kind::Direction => "Direction",
            Kind::Frame => "Frame",
        }
    }

    /// The coefficient layout.
    pub fn fields(self) -> &'static [Field] {
        match self {
            Kind::Point => POINT,
            Kind::Direction => DIRECTION,
            Kind::Line => LINE,
            Kind::Plane => PLANE,
            Kind::Circle => CIRCLE,
            Kind::Sphere => SPHERE,
            Kind::Frame => FRAME,
        }
    }

    /// Number of coefficients.
    pub fn len(self) -> usize {
        self.fields().iter().map(|f| f.len).sum()
    }

    /// Whether the layout is empty (never).
    pub fn is_empty(self) -> bool {
        false
    }

    /// The field with a given name.
    pub fn field(self, name: &str) -> Option<Field> {
        self.fields().iter().copied().find(|f| f.name == name)
    }

    /// The anchor field, if the primitive has a location.
    pub fn anchor(self) -> Option<Field> {
        self.fields()
            .iter()
            .copied()
            .find(|f| f.role == Role::Anchor)
    }

    /// The direction of the primitive's axis (`d` of a line, `n` of a plane or circle).
    pub fn axis_direction(self) -> Option<Field> {
        match self {
            Kind::Line => self.field("d"),
            Kind::Plane | Kind::Circle => self.field("n"),
            _ => None,
        }
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Euclidean cross product.
pub fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean dot product.
pub fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
