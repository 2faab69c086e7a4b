//! Collision avoidance: spheres on robot links (or on objects the hand holds) kept clear of
//! scene geometry — planes, spheres, capsules, infinite lines and boxes — by barrier leaves.
//!
//! For a sphere centre c and obstacle distance d(c) with unit normal n, the margin is
//! x = d(c) − r, J = nᵀ J_v(c), and b = nᵀ (Ȧq̇)_v + κ(ċ), where κ is the distance's second
//! derivative along ċ (zero for planes and box faces, |ċ⊥|²/ρ for spheres, capsules and lines).

use nalgebra::{Isometry3, Point3, SMatrix, Vector3};
use relations::primitive::AnyPrimitive;

use crate::ground::{GroundError, Holds, Observation};
use crate::leaf::Carrier;
use crate::rmp::{Barrier, Root};
use crate::robot::{BodyId, DOF, Joints, Robot};
use semantics::catalog::{Catalog, EntityKind};
use semantics::validate::{TypedAction, TypedRelation};

/// A sphere on a robot body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionSphere {
    /// The body.
    pub body: BodyId,
    /// Centre in the body frame.
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

/// Scene geometry, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    /// A half-space boundary: point and unit normal toward free space.
    Plane {
        /// A point on the plane.
        point: Vector3<f64>,
        /// Unit normal to the free side.
        normal: Vector3<f64>,
    },
    /// A ball.
    Sphere {
        /// Centre.
        center: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
    /// A segment with a radius.
    Capsule {
        /// One end.
        a: Vector3<f64>,
        /// The other end.
        b: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
    /// An infinite line (a pole's axis) with a radius.
    Line {
        /// A point on it.
        point: Vector3<f64>,
        /// Unit direction.
        direction: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
    /// An oriented box.
    Box {
        /// Pose of its centre.
        pose: Isometry3<f64>,
        /// Half extents along its axes.
        half: Vector3<f64>,
    },
}

/// Distance, outward normal and curvature radius ρ (∞ for flat) from a point to an obstacle.
fn closest(o: &Obstacle, c: &Vector3<f64>) -> (f64, Vector3<f64>, f64, Option<Vector3<f64>>) {
    let radial = |p: Vector3<f64>, axis: Option<Vector3<f64>>, r: f64| {
        let d = c - p;
        let rho = d.norm();
        let n = if rho > 1e-12 { d / rho } else { Vector3::z() };
        (rho - r, n, rho, axis)
    };
    match *o {
        Obstacle::Plane { point, normal } => {
            (normal.dot(&(c - point)), normal, f64::INFINITY, None)
        }
        Obstacle::Sphere { center, radius } => radial(center, None, radius),
        Obstacle::Capsule { a, b, radius } => {
            let ab = b - a;
            let t = ((c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let interior = (0.0..1.0).contains(&t) && t > 0.0;
            radial(a + ab * t, interior.then(|| ab.normalize()), radius)
        }
        Obstacle::Line {
            point,
            direction,
            radius,
        } => {
            let p = point + direction * (c - point).dot(&direction);
            radial(p, Some(direction), radius)
        }
        Obstacle::Box { pose, half } => {
            let local = pose.inverse_transform_point(&Point3::from(*c)).coords;
            let q = local.abs() - half;
            let outside = q.map(|v| v.max(0.0));
            if outside.norm() > 0.0 {
                let clamped = local.zip_map(&half, |v, h| v.clamp(-h, h));
                let d = local - clamped;
                // Nearest a face: flat; an edge: a cylinder about it; a corner: a ball. Counted
                // in place: this runs in the control step, which allocates nothing.
                let free = (0..3).filter(|&i| q[i] <= 0.0);
                let (rho, axis) = match (free.clone().count(), free.max()) {
                    (2, _) => (f64::INFINITY, None),
                    (1, Some(i)) => (d.norm(), Some(pose.rotation * Vector3::ith(i, 1.0))),
                    _ => (d.norm(), None),
                };
                (d.norm(), pose.rotation * d.normalize(), rho, axis)
            } else {
                // Inside: the nearest face.
                let (axis, depth) =
                    (0..3)
                        .map(|i| (i, q[i]))
                        .fold((0, f64::NEG_INFINITY), |best, cur| {
                            if cur.1 > best.1 { cur } else { best }
                        });
                let mut n = Vector3::zeros();
                n[axis] = local[axis].signum();
                (depth, pose.rotation * n, f64::INFINITY, None)
            }
        }
    }
}

impl Obstacle {
    /// Signed distance from `c` to the surface and the unit normal pointing away from it.
    pub fn distance(&self, c: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (d, n, _, _) = closest(self, c);
        (d, n)
    }

    /// d̈ − n·c̈ along the velocity `u` of c: the curvature of the distance.
    pub fn curvature(&self, c: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
        let (_, n, rho, axis) = closest(self, c);
        if !rho.is_finite() || rho < 1e-9 {
            return 0.0;
        }
        let mut tangential = u - n * n.dot(u);
        if let Some(a) = axis {
            tangential -= a * a.dot(&tangential);
        }
        tangential.norm_squared() / rho
    }

    /// The obstacle a primitive stands for: planes, spheres, points (radius 0), lines.
    pub fn from_primitive(p: &AnyPrimitive) -> Option<Obstacle> {
        let c = p.coefficients();
        let v = |o: usize| Vector3::new(c[o], c[o + 1], c[o + 2]);
        Some(match p {
            AnyPrimitive::Plane(_) => Obstacle::Plane {
                point: v(0),
                normal: v(3),
            },
            AnyPrimitive::Sphere(_) => Obstacle::Sphere {
                center: v(0),
                radius: c[3],
            },
            AnyPrimitive::Point(_) => Obstacle::Sphere {
                center: v(0),
                radius: 0.0,
            },
            AnyPrimitive::Line(_) => Obstacle::Line {
                point: v(0),
                direction: v(3),
                radius: 0.0,
            },
            _ => return None,
        })
    }

    /// The obstacle moved by a rigid motion.
    pub fn transformed(&self, m: &Isometry3<f64>) -> Obstacle {
        let p = |x: &Vector3<f64>| m.transform_point(&Point3::from(*x)).coords;
        match *self {
            Obstacle::Plane { point, normal } => Obstacle::Plane {
                point: p(&point),
                normal: m.rotation * normal,
            },
            Obstacle::Sphere { center, radius } => Obstacle::Sphere {
                center: p(&center),
                radius,
            },
            Obstacle::Capsule { a, b, radius } => Obstacle::Capsule {
                a: p(&a),
                b: p(&b),
                radius,
            },
            Obstacle::Line {
                point,
                direction,
                radius,
            } => Obstacle::Line {
                point: p(&point),
                direction: m.rotation * direction,
                radius,
            },
            Obstacle::Box { pose, half } => Obstacle::Box {
                pose: m * pose,
                half,
            },
        }
    }
}

/// The linear rows of a sphere centre's kinematics: J_v, (Ȧq̇)_v and ċ.
struct CentreMotion {
    jv: SMatrix<f64, 3, DOF>,
    bias: Vector3<f64>,
    velocity: Vector3<f64>,
}

impl CentreMotion {
    fn of(robot: &impl Robot, body: BodyId, c: &Vector3<f64>, qd: &Joints) -> CentreMotion {
        let jv = robot.jacobian(body, c).fixed_rows::<3>(3).into_owned();
        CentreMotion {
            bias: robot.bias(body, c).fixed_rows::<3>(3).into_owned(),
            velocity: jv * qd,
            jv,
        }
    }
}

/// Adds barrier leaves for every sphere against every obstacle; returns the smallest margin.
pub fn pull_collisions(
    spheres: &[CollisionSphere],
    obstacles: &[Obstacle],
    barrier: &Barrier,
    robot: &impl Robot,
    qd: &Joints,
    root: &mut Root,
) -> f64 {
    let mut closest_margin = f64::INFINITY;
    for s in spheres {
        let c = robot.pose(s.body).transform_point(&s.center.into()).coords;
        // Most spheres are far from everything: a barrier beyond its activation margin is
        // zero whatever the velocity, so the centre's Jacobian is only taken when one is near.
        let mut motion = None;
        for o in obstacles {
            let (d, n) = o.distance(&c);
            let margin = d - s.radius;
            closest_margin = closest_margin.min(margin);
            if margin > barrier.activation {
                continue;
            }
            let k = motion.get_or_insert_with(|| CentreMotion::of(robot, s.body, &c, qd));
            let (f, w) = barrier.policy(margin, n.dot(&k.velocity));
            if w == 0.0 {
                continue;
            }
            let b = n.dot(&k.bias) + o.curvature(&c, &k.velocity);
            root.add_row(&k.jv.tr_mul(&n), w, f - w * b);
        }
    }
    closest_margin
}

/// An AVOID_COLLISION relation: the subject's spheres against the reference's geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct AvoidLeaf {
    /// Relation id.
    pub id: String,
    /// Spheres that move with the robot.
    pub spheres: Vec<CollisionSphere>,
    /// The obstacle in its carrier's frame.
    pub obstacle: Obstacle,
    /// Its carrier.
    pub carrier: Carrier,
    /// Smallest margin at the last step (m).
    pub margin: f64,
}

impl AvoidLeaf {
    /// Adds the leaf's barriers to the root.
    pub fn pull(&mut self, barrier: &Barrier, robot: &impl Robot, qd: &Joints, root: &mut Root) {
        let world = match &self.carrier {
            Carrier::Static(pose) | Carrier::Moving(pose, _) => self.obstacle.transformed(pose),
            Carrier::Robot(body) => self.obstacle.transformed(&robot.pose(*body)),
        };
        self.margin = pull_collisions(
            &self.spheres,
            std::slice::from_ref(&world),
            barrier,
            robot,
            qd,
            root,
        );
    }
}

fn collision_feature(catalog: &Catalog, name: &str, feature: Option<&str>) -> Option<AnyPrimitive> {
    let e = catalog.entities.get(name)?;
    e.feature_primitive(feature.or(e.features.contains_key("collision").then_some("collision")))
}

/// Grounds an AVOID_COLLISION relation. A robot-link subject uses the robot's spheres on that
/// link; an object subject uses its `collision` sphere (or the bound feature), carried by the
/// hand when held. The reference's bound feature (or its `collision` feature) is the obstacle.
pub fn ground_avoidance(
    relation: &TypedRelation,
    catalog: &Catalog,
    obs: &impl Observation,
    holds: &Holds,
    robot: &impl Robot,
    robot_spheres: &[CollisionSphere],
) -> Result<AvoidLeaf, GroundError> {
    let (TypedAction::AvoidCollision, Some(s), Some(r)) =
        (&relation.action, &relation.subject, &relation.reference)
    else {
        return Err(GroundError::NotGeometric(relation.id.clone()));
    };
    let entry = catalog
        .entities
        .get(&s.catalog)
        .ok_or_else(|| GroundError::Operand(s.entity.clone(), "not in the catalog".into()))?;
    let spheres = if entry.kind == EntityKind::RobotLink {
        let body = entry
            .body
            .as_deref()
            .and_then(|b| robot.body(b))
            .ok_or_else(|| {
                GroundError::Operand(s.entity.clone(), "not a body of this robot".into())
            })?;
        let on_link: Vec<CollisionSphere> = robot_spheres
            .iter()
            .copied()
            .filter(|c| c.body == body)
            .collect();
        if on_link.is_empty() {
            return Err(GroundError::Operand(
                s.entity.clone(),
                "the robot has no collision spheres on this link".into(),
            ));
        }
        on_link
    } else {
        let Some(AnyPrimitive::Sphere(sphere)) =
            collision_feature(catalog, &s.catalog, s.feature.as_deref())
        else {
            return Err(GroundError::Operand(
                s.entity.clone(),
                "needs a `collision` sphere feature (or a bound Sphere feature)".into(),
            ));
        };
        let Some((link, object_in_link)) = holds.0.get(&s.catalog) else {
            return Err(GroundError::Operand(
                s.entity.clone(),
                "is not moved by the robot (not held) in this phase".into(),
            ));
        };
        let body = robot.body(link).ok_or_else(|| {
            GroundError::Operand(
                s.entity.clone(),
                format!("held by `{link}`, which is not a robot body"),
            )
        })?;
        vec![CollisionSphere {
            body,
            center: object_in_link
                .transform_point(&sphere.center().into())
                .coords,
            radius: sphere.radius(),
        }]
    };
    let geometry =
        collision_feature(catalog, &r.catalog, r.feature.as_deref()).ok_or_else(|| {
            GroundError::Operand(r.entity.clone(), "has no collision geometry".into())
        })?;
    let obstacle = Obstacle::from_primitive(&geometry).ok_or_else(|| {
        GroundError::Operand(
            r.entity.clone(),
            format!(
                "a {} is not collision geometry (use a Plane, Sphere, Line or Point)",
                geometry.kind()
            ),
        )
    })?;
    let reference = catalog
        .entities
        .get(&r.catalog)
        .ok_or_else(|| GroundError::Operand(r.entity.clone(), "not in the catalog".into()))?;
    let carrier = match reference.body.as_deref() {
        None => Carrier::Static(Isometry3::identity()),
        Some(b) => match robot.body(b) {
            Some(id) => Carrier::Robot(id),
            None => Carrier::Static(
                obs.pose(b)
                    .ok_or_else(|| GroundError::Unobserved(b.to_string()))?,
            ),
        },
    };
    Ok(AvoidLeaf {
        id: relation.id.clone(),
        spheres,
        obstacle,
        carrier,
        margin: f64::INFINITY,
    })
}
