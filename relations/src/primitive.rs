//! Numeric primitives for grounding: constructed from Euclidean data, validated, moved by
//! motors. Their coefficient layouts are the ones generated code reads (see [`Kind::fields`]).

use nalgebra::{Isometry3, Point3, Quaternion, Unit, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::Kind;

/// A primitive could not be built from the data given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PrimitiveError {
    /// A direction, normal or quaternion had (near) zero length.
    #[error("{what} has zero length")]
    ZeroLength {
        /// Which vector.
        what: &'static str,
    },
    /// A coordinate was NaN or infinite.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which value.
        what: &'static str,
    },
    /// A radius was not positive.
    #[error("radius must be positive, got {0}")]
    Radius(f64),
    /// The circle's zero-angle direction is parallel to its normal.
    #[error("the circle's start direction is parallel to its normal")]
    StartParallel,
}

fn finite(v: &Vector3<f64>, what: &'static str) -> Result<(), PrimitiveError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(PrimitiveError::NotFinite { what })
    }
}

fn unit(v: Vector3<f64>, what: &'static str) -> Result<Vector3<f64>, PrimitiveError> {
    finite(&v, what)?;
    let n = v.norm();
    if n < 1e-12 {
        return Err(PrimitiveError::ZeroLength { what });
    }
    Ok(v / n)
}

/// Common interface of the numeric primitives.
pub trait Primitive: Clone + std::fmt::Debug + Send + Sync + 'static {
    /// Its kind.
    const KIND: Kind;
    /// Coefficients in [`Kind::fields`] layout, as a slice.
    fn coefficient_slice(&self) -> &[f64];
    /// The primitive moved by a rigid motion.
    fn transformed(&self, motion: &Isometry3<f64>) -> Self;
    /// The typed primitive inside an [`AnyPrimitive`], if it is of this kind.
    fn from_any(any: &AnyPrimitive) -> Option<&Self>;
    /// Wraps the primitive.
    fn into_any(self) -> AnyPrimitive;
}

macro_rules! primitive {
    ($(#[$doc:meta])* $name:ident, $n:literal) => {
        $(#[$doc])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $name {
            c: [f64; $n],
        }

        impl $name {
            /// Coefficients in [`Kind::fields`] layout.
            #[inline]
            pub fn coefficients(&self) -> [f64; $n] {
                self.c
            }

            /// Builds from a coefficient array, normalising and validating it like the
            /// constructor does.
            pub fn from_coefficients(c: &[f64]) -> Result<Self, PrimitiveError> {
                Self::from_layout(c)
            }
        }
    };
}

fn v3(c: &[f64], o: usize) -> Vector3<f64> {
    Vector3::new(c[o], c[o + 1], c[o + 2])
}

primitive!(
    /// A point.
    Point, 3
);
primitive!(
    /// A line through a point along a unit direction.
    Line, 6
);
primitive!(
    /// A plane through a point with a unit normal.
    Plane, 6
);
primitive!(
    /// A circle: centre, unit normal, radius and in-plane zero-angle direction.
    Circle, 10
);
primitive!(
    /// A sphere: centre and radius.
    Sphere, 4
);
primitive!(
    /// A free unit direction.
    Direction, 3
);
primitive!(
    /// A frame: origin and orientation (unit quaternion w, x, y, z).
    Frame, 7
);

impl Point {
    /// A point at `p`.
    pub fn new(p: Vector3<f64>) -> Result<Self, PrimitiveError> {
        finite(&p, "point")?;
        Ok(Point { c: [p.x, p.y, p.z] })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0))
    }
    /// Its position.
    pub fn position(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
}

impl Line {
    /// The line through `p` along `d`.
    pub fn new(p: Vector3<f64>, d: Vector3<f64>) -> Result<Self, PrimitiveError> {
        finite(&p, "line point")?;
        let d = unit(d, "line direction")?;
        Ok(Line {
            c: [p.x, p.y, p.z, d.x, d.y, d.z],
        })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0), v3(c, 3))
    }
    /// Its anchor point.
    pub fn point(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
    /// Its unit direction.
    pub fn direction(&self) -> Vector3<f64> {
        v3(&self.c, 3)
    }
}

impl Plane {
    /// The plane through `p` with normal `n`.
    pub fn new(p: Vector3<f64>, n: Vector3<f64>) -> Result<Self, PrimitiveError> {
        finite(&p, "plane point")?;
        let n = unit(n, "plane normal")?;
        Ok(Plane {
            c: [p.x, p.y, p.z, n.x, n.y, n.z],
        })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0), v3(c, 3))
    }
    /// Its anchor point.
    pub fn point(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
    /// Its unit normal.
    pub fn normal(&self) -> Vector3<f64> {
        v3(&self.c, 3)
    }
}

impl Circle {
    /// A circle; `start` (projected into the plane) marks angle zero. Without one, the
    /// in-plane direction nearest world x (world y when the normal is near x) is used.
    pub fn new(
        center: Vector3<f64>,
        normal: Vector3<f64>,
        radius: f64,
        start: Option<Vector3<f64>>,
    ) -> Result<Self, PrimitiveError> {
        finite(&center, "circle center")?;
        let n = unit(normal, "circle normal")?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PrimitiveError::Radius(radius));
        }
        let seed = match start {
            Some(s) => {
                finite(&s, "circle start")?;
                s
            }
            None if n.x.abs() < 0.9 => Vector3::x(),
            None => Vector3::y(),
        };
        let u = seed - n * n.dot(&seed);
        if u.norm() < 1e-9 {
            return Err(PrimitiveError::StartParallel);
        }
        let u = u.normalize();
        Ok(Circle {
            c: [
                center.x, center.y, center.z, n.x, n.y, n.z, radius, u.x, u.y, u.z,
            ],
        })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0), v3(c, 3), c[6], Some(v3(c, 7)))
    }
    /// Its centre.
    pub fn center(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
    /// Its unit normal.
    pub fn normal(&self) -> Vector3<f64> {
        v3(&self.c, 3)
    }
    /// Its radius.
    pub fn radius(&self) -> f64 {
        self.c[6]
    }
    /// Its zero-angle direction.
    pub fn start(&self) -> Vector3<f64> {
        v3(&self.c, 7)
    }
}

impl Sphere {
    /// A sphere.
    pub fn new(center: Vector3<f64>, radius: f64) -> Result<Self, PrimitiveError> {
        finite(&center, "sphere center")?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PrimitiveError::Radius(radius));
        }
        Ok(Sphere {
            c: [center.x, center.y, center.z, radius],
        })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0), c[3])
    }
    /// Its centre.
    pub fn center(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
    /// Its radius.
    pub fn radius(&self) -> f64 {
        self.c[3]
    }
}

impl Direction {
    /// A unit direction along `d`.
    pub fn new(d: Vector3<f64>) -> Result<Self, PrimitiveError> {
        let d = unit(d, "direction")?;
        Ok(Direction { c: [d.x, d.y, d.z] })
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0))
    }
    /// The unit vector.
    pub fn vector(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
}

impl Frame {
    /// A frame at `p` with orientation `q` (normalised; `q` and `−q` are the same frame).
    pub fn new(p: Vector3<f64>, q: Quaternion<f64>) -> Result<Self, PrimitiveError> {
        finite(&p, "frame position")?;
        if !q.coords.iter().all(|x| x.is_finite()) {
            return Err(PrimitiveError::NotFinite {
                what: "frame quaternion",
            });
        }
        if q.norm() < 1e-12 {
            return Err(PrimitiveError::ZeroLength {
                what: "frame quaternion",
            });
        }
        let q = UnitQuaternion::from_quaternion(q);
        Ok(Frame {
            c: [p.x, p.y, p.z, q.w, q.i, q.j, q.k],
        })
    }
    /// A frame from an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let (p, q) = (iso.translation.vector, iso.rotation);
        Frame {
            c: [p.x, p.y, p.z, q.w, q.i, q.j, q.k],
        }
    }
    fn from_layout(c: &[f64]) -> Result<Self, PrimitiveError> {
        Self::new(v3(c, 0), Quaternion::new(c[3], c[4], c[5], c[6]))
    }
    /// Its origin.
    pub fn position(&self) -> Vector3<f64> {
        v3(&self.c, 0)
    }
    /// Its orientation.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        Unit::new_unchecked(Quaternion::new(self.c[3], self.c[4], self.c[5], self.c[6]))
    }
    /// As an isometry.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(self.position().into(), self.rotation())
    }
}

fn moved_point(m: &Isometry3<f64>, p: Vector3<f64>) -> Vector3<f64> {
    m.transform_point(&Point3::from(p)).coords
}

macro_rules! impl_primitive {
    ($name:ident, $variant:ident, |$s:ident, $m:ident| $body:expr) => {
        impl Primitive for $name {
            const KIND: Kind = Kind::$variant;
            fn coefficient_slice(&self) -> &[f64] {
                &self.c
            }
            fn transformed(&self, $m: &Isometry3<f64>) -> Self {
                let $s = self;
                $body
            }
            fn from_any(any: &AnyPrimitive) -> Option<&Self> {
                match any {
                    AnyPrimitive::$variant(p) => Some(p),
                    _ => None,
                }
            }
            fn into_any(self) -> AnyPrimitive {
                AnyPrimitive::$variant(self)
            }
        }
    };
}

impl_primitive!(Point, Point, |s, m| Point {
    c: moved_point(m, s.position()).into()
});
impl_primitive!(Line, Line, |s, m| {
    let (p, d) = (moved_point(m, s.point()), m.rotation * s.direction());
    Line {
        c: [p.x, p.y, p.z, d.x, d.y, d.z],
    }
});
impl_primitive!(Plane, Plane, |s, m| {
    let (p, n) = (moved_point(m, s.point()), m.rotation * s.normal());
    Plane {
        c: [p.x, p.y, p.z, n.x, n.y, n.z],
    }
});
impl_primitive!(Circle, Circle, |s, m| {
    let (c, n, u) = (
        moved_point(m, s.center()),
        m.rotation * s.normal(),
        m.rotation * s.start(),
    );
    Circle {
        c: [c.x, c.y, c.z, n.x, n.y, n.z, s.radius(), u.x, u.y, u.z],
    }
});
impl_primitive!(Sphere, Sphere, |s, m| {
    let c = moved_point(m, s.center());
    Sphere {
        c: [c.x, c.y, c.z, s.radius()],
    }
});
impl_primitive!(Direction, Direction, |s, m| Direction {
    c: (m.rotation * s.vector()).into()
});
impl_primitive!(Frame, Frame, |s, m| Frame::from_isometry(
    &(m * s.isometry())
));

/// A primitive of any kind.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum AnyPrimitive {
    /// A point.
    Point(Point),
    /// A line.
    Line(Line),
    /// A plane.
    Plane(Plane),
    /// A circle.
    Circle(Circle),
    /// A sphere.
    Sphere(Sphere),
    /// A direction.
    Direction(Direction),
    /// A frame.
    Frame(Frame),
}

impl AnyPrimitive {
    /// Its kind.
    pub fn kind(&self) -> Kind {
        match self {
            AnyPrimitive::Point(_) => Kind::Point,
            AnyPrimitive::Line(_) => Kind::Line,
            AnyPrimitive::Plane(_) => Kind::Plane,
            AnyPrimitive::Circle(_) => Kind::Circle,
            AnyPrimitive::Sphere(_) => Kind::Sphere,
            AnyPrimitive::Direction(_) => Kind::Direction,
            AnyPrimitive::Frame(_) => Kind::Frame,
        }
    }

    /// Coefficients in layout order.
    pub fn coefficients(&self) -> &[f64] {
        match self {
            AnyPrimitive::Point(p) => p.coefficient_slice(),
            AnyPrimitive::Line(p) => p.coefficient_slice(),
            AnyPrimitive::Plane(p) => p.coefficient_slice(),
            AnyPrimitive::Circle(p) => p.coefficient_slice(),
            AnyPrimitive::Sphere(p) => p.coefficient_slice(),
            AnyPrimitive::Direction(p) => p.coefficient_slice(),
            AnyPrimitive::Frame(p) => p.coefficient_slice(),
        }
    }

    /// Builds a primitive of `kind` from layout coefficients.
    pub fn from_coefficients(kind: Kind, c: &[f64]) -> Result<Self, PrimitiveError> {
        Ok(match kind {
            Kind::Point => AnyPrimitive::Point(Point::from_coefficients(c)?),
            Kind::Line => AnyPrimitive::Line(Line::from_coefficients(c)?),
            Kind::Plane => AnyPrimitive::Plane(Plane::from_coefficients(c)?),
            Kind::Circle => AnyPrimitive::Circle(Circle::from_coefficients(c)?),
            Kind::Sphere => AnyPrimitive::Sphere(Sphere::from_coefficients(c)?),
            Kind::Direction => AnyPrimitive::Direction(Direction::from_coefficients(c)?),
            Kind::Frame => AnyPrimitive::Frame(Frame::from_coefficients(c)?),
        })
    }

    /// The primitive moved by a rigid motion.
    pub fn transformed(&self, m: &Isometry3<f64>) -> Self {
        match self {
            AnyPrimitive::Point(p) => AnyPrimitive::Point(p.transformed(m)),
            AnyPrimitive::Line(p) => AnyPrimitive::Line(p.transformed(m)),
            AnyPrimitive::Plane(p) => AnyPrimitive::Plane(p.transformed(m)),
            AnyPrimitive::Circle(p) => AnyPrimitive::Circle(p.transformed(m)),
            AnyPrimitive::Sphere(p) => AnyPrimitive::Sphere(p.transformed(m)),
            AnyPrimitive::Direction(p) => AnyPrimitive::Direction(p.transformed(m)),
            AnyPrimitive::Frame(p) => AnyPrimitive::Frame(p.transformed(m)),
        }
    }

    /// The anchor, for kinds that have one.
    pub fn anchor(&self) -> Option<Vector3<f64>> {
        let f = self.kind().anchor()?;
        Some(v3(self.coefficients(), f.offset))
    }

    /// Parses the JSON form used by the CLI and catalogs, e.g.
    /// `{"line":{"point":[0,0,0],"direction":[0,0,1]}}`.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let json: PrimitiveJson =
            serde_json::from_str(text).map_err(|e| format!("invalid primitive JSON: {e}"))?;
        json.build().map_err(|e| e.to_string())
    }
}

/// The JSON description of a primitive.
#[derive(Clone, Debug, Deserialize, serde::Serialize, PartialEq, schemars::JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum PrimitiveJson {
    /// `{"point": [x, y, z]}`.
    Point([f64; 3]),
    /// `{"line": {"point": [..], "direction": [..]}}`.
    Line {
        /// A point on the line.
        point: [f64; 3],
        /// Its direction.
        direction: [f64; 3],
    },
    /// `{"plane": {"point": [..], "normal": [..]}}`.
    Plane {
        /// A point on the plane.
        point: [f64; 3],
        /// Its normal.
        normal: [f64; 3],
    },
    /// `{"circle": {"center": [..], "normal": [..], "radius": r, "start": [..]?}}`.
    Circle {
        /// Centre.
        center: [f64; 3],
        /// Normal.
        normal: [f64; 3],
        /// Radius in metres.
        radius: f64,
        /// Optional zero-angle direction.
        #[serde(default)]
        start: Option<[f64; 3]>,
    },
    /// `{"sphere": {"center": [..], "radius": r}}`.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius in metres.
        radius: f64,
    },
    /// `{"direction": [x, y, z]}`.
    Direction([f64; 3]),
    /// `{"frame": {"position": [..], "quaternion": [w, x, y, z]}}`.
    Frame {
        /// Origin.
        position: [f64; 3],
        /// Orientation as w, x, y, z.
        quaternion: [f64; 4],
    },
}

impl PrimitiveJson {
    /// Validates and builds the primitive.
    pub fn build(&self) -> Result<AnyPrimitive, PrimitiveError> {
        let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
        Ok(match self {
            PrimitiveJson::Point(p) => AnyPrimitive::Point(Point::new(v(p))?),
            PrimitiveJson::Line { point, direction } => {
                AnyPrimitive::Line(Line::new(v(point), v(direction))?)
            }
            PrimitiveJson::Plane { point, normal } => {
                AnyPrimitive::Plane(Plane::new(v(point), v(normal))?)
            }
            PrimitiveJson::Circle {
                center,
                normal,
                radius,
                start,
            } => AnyPrimitive::Circle(Circle::new(
                v(center),
                v(normal),
                *radius,
                start.as_ref().map(v),
            )?),
            PrimitiveJson::Sphere { center, radius } => {
                AnyPrimitive::Sphere(Sphere::new(v(center), *radius)?)
            }
            PrimitiveJson::Direction(d) => AnyPrimitive::Direction(Direction::new(v(d))?),
            PrimitiveJson::Frame {
                position,
                quaternion: q,
            } => AnyPrimitive::Frame(Frame::new(
                v(position),
                Quaternion::new(q[0], q[1], q[2], q[3]),
            )?),
        })
    }
}
