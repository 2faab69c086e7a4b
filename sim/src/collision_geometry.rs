//! A robot's collision geometry as solids in its hand's frame, and uniform samples of their
//! volume: what [`crate::sphere_fit`] covers with spheres.

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use relations_core::sample::Sampler;

/// The shape of one collision geom, in the geom's own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Half extents (m).
    Box(Vector3<f64>),
    /// Radius (m).
    Sphere(f64),
    /// Radius and half length of the axis along z (m).
    Capsule(f64, f64),
    /// Radius and half height along z (m).
    Cylinder(f64, f64),
    /// Semi-axes (m).
    Ellipsoid(Vector3<f64>),
    /// A mesh as its convex hull (how MuJoCo collides it).
    Mesh(Hull),
}

/// A convex hull's triangles, the volumes of the cones they span from its centroid added up
/// (sampling a triangle by its cone's volume and a point in that cone is uniform in the
/// hull), and each triangle's outward plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Hull {
    triangles: Vec<[Point3<f64>; 3]>,
    cumulative: Vec<f64>,
    planes: Vec<(Vector3<f64>, f64)>,
    centroid: Point3<f64>,
}

/// One geom's solid, placed in the hand's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// The geom's name, or its index when it has none.
    pub geom: String,
    /// The geom's pose in the hand's frame.
    pub pose: Isometry3<f64>,
    /// Its shape.
    pub shape: Shape,
}

/// The geoms on body `b` that take part in contacts.
pub fn of_body(model: &MjModel, b: usize) -> impl Iterator<Item = usize> + '_ {
    (0..model.ffi().ngeom as usize).filter(move |&g| {
        model.geom_bodyid()[g] as usize == b
            && (model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0)
    })
}

/// The collision solids of `bodies` in the frame of body `hand`, where the model's reference
/// posture (`qpos0`) puts them. An error names a geom whose type has no volume.
pub fn solids(model: &MjModel, hand: usize, bodies: &[usize]) -> Result<Vec<Solid>, String> {
    let mut data = model.make_data();
    data.forward();
    let frame = |pos: [f64; 3], mat: [f64; 9]| {
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&mat));
        Isometry3::from_parts(
            Translation3::new(pos[0], pos[1], pos[2]),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    };
    let hand_pose = frame(data.xpos()[hand], data.xmat()[hand]);
    let mut out = Vec::new();
    for &b in bodies {
        for g in of_body(model, b) {
            let geom = model
                .id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                .map(str::to_string)
                .or_else(|| {
                    let body = model.id_to_name(MjtObjBase::mjOBJ_BODY, b)?;
                    Some(format!("{body}'s {}", kind(model.geom_type()[g])))
                })
                .unwrap_or_else(|| format!("geom {g}"));
            let shape = shape(model, g).ok_or_else(|| {
                format!(
                    "`{geom}` is a {}, which has no volume to cover",
                    kind(model.geom_type()[g])
                )
            })?;
            let pose = hand_pose.inverse() * frame(data.geom_xpos()[g], data.geom_xmat()[g]);
            out.push(Solid { geom, pose, shape });
        }
    }
    Ok(out)
}

fn kind(t: MjtGeomBase) -> &'static str {
    match t {
        MjtGeomBase::mjGEOM_BOX => "box",
        MjtGeomBase::mjGEOM_SPHERE => "sphere",
        MjtGeomBase::mjGEOM_CAPSULE => "capsule",
        MjtGeomBase::mjGEOM_CYLINDER => "cylinder",
        MjtGeomBase::mjGEOM_ELLIPSOID => "ellipsoid",
        MjtGeomBase::mjGEOM_MESH => "mesh",
        _ => "geom",
    }
}

fn shape(model: &MjModel, g: usize) -> Option<Shape> {
    let [a, b, c] = model.geom_size()[g];
    Some(match model.geom_type()[g] {
        MjtGeomBase::mjGEOM_BOX => Shape::Box(Vector3::new(a, b, c)),
        MjtGeomBase::mjGEOM_SPHERE => Shape::Sphere(a),
        MjtGeomBase::mjGEOM_CAPSULE => Shape::Capsule(a, b),
        MjtGeomBase::mjGEOM_CYLINDER => Shape::Cylinder(a, b),
        MjtGeomBase::mjGEOM_ELLIPSOID => Shape::Ellipsoid(Vector3::new(a, b, c)),
        MjtGeomBase::mjGEOM_MESH => mesh(model, model.geom_dataid()[g] as usize),
        _ => return None,
    })
}

fn mesh(model: &MjModel, m: usize) -> Shape {
    let vert_adr = model.mesh_vertadr()[m] as usize;
    let vert_num = model.mesh_vertnum()[m] as usize;
    let face_adr = model.mesh_faceadr()[m] as usize;
    let face_num = model.mesh_facenum()[m] as usize;
    let vertices: Vec<Point3<f64>> = model.mesh_vert()[vert_adr..vert_adr + vert_num]
        .iter()
        .map(|v| Point3::new(v[0].into(), v[1].into(), v[2].into()))
        .collect();
    let centroid = Point3::from(
        vertices.iter().map(|p| p.coords).sum::<Vector3<f64>>() / vert_num.max(1) as f64,
    );
    // MuJoCo collides a mesh as its convex hull (`mesh_graph`: vertex and face counts, then
    // per vertex its edge address and mesh-vertex id, the edges, and each face's three
    // mesh-vertex ids); the mesh's own faces stand in only when no hull was computed.
    let graph = model.mesh_graph();
    let hull: Option<Vec<[i32; 3]>> = usize::try_from(model.mesh_graphadr()[m]).ok().map(|adr| {
        let (nv, nf) = (graph[adr] as usize, graph[adr + 1] as usize);
        let faces = adr + 2 + 3 * nv + 3 * nf;
        graph[faces..faces + 3 * nf]
            .chunks_exact(3)
            .map(|f| [f[0], f[1], f[2]])
            .collect()
    });
    let faces = hull.unwrap_or_else(|| model.mesh_face()[face_adr..face_adr + face_num].to_vec());
    let triangles: Vec<[Point3<f64>; 3]> = faces
        .iter()
        .map(|f| f.map(|i| vertices[i as usize]))
        .collect();
    let mut total = 0.0;
    let cumulative = triangles
        .iter()
        .map(|[a, b, c]| {
            total += ((a - centroid).dot(&(b - centroid).cross(&(c - centroid))) / 6.0).abs();
            total
        })
        .collect();
    let planes = triangles
        .iter()
        .map(|[a, b, c]| {
            let n = (b - a).cross(&(c - a)).normalize();
            let n = if n.dot(&(a - centroid)) < 0.0 { -n } else { n };
            (n, n.dot(&a.coords))
        })
        .collect();
    Shape::Mesh(Hull {
        triangles,
        cumulative,
        planes,
        centroid,
    })
}

impl Shape {
    /// Its volume (m³).
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box(h) => 8.0 * h.x * h.y * h.z,
            Shape::Sphere(r) => 4.0 / 3.0 * PI * r.powi(3),
            Shape::Capsule(r, h) => PI * r * r * (2.0 * h + 4.0 / 3.0 * r),
            Shape::Cylinder(r, h) => PI * r * r * 2.0 * h,
            Shape::Ellipsoid(s) => 4.0 / 3.0 * PI * s.x * s.y * s.z,
            Shape::Mesh(hull) => hull.cumulative.last().copied().unwrap_or(0.0),
        }
    }

    /// How deep `p` (in the geom's frame) lies inside: its distance to the surface, negative
    /// outside. Exact for the primitives but the ellipsoid (a lower bound); for a mesh, the
    /// distance to its nearest face plane, which is exact for a convex mesh.
    pub fn depth(&self, p: &Point3<f64>) -> f64 {
        match self {
            Shape::Box(h) => (h - p.coords.abs()).min(),
            Shape::Sphere(r) => r - p.coords.norm(),
            Shape::Capsule(r, h) => r - Vector3::new(p.x, p.y, p.z - p.z.clamp(-h, *h)).norm(),
            Shape::Cylinder(r, h) => (r - p.x.hypot(p.y)).min(h - p.z.abs()),
            Shape::Ellipsoid(a) => (1.0 - p.coords.component_div(a).norm()) * a.min(),
            Shape::Mesh(hull) => hull
                .planes
                .iter()
                .map(|(n, offset)| offset - n.dot(&p.coords))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// A point drawn uniformly from its volume, in the geom's frame.
    pub fn sample(&self, s: &mut Sampler) -> Point3<f64> {
        let mut within = |half: Vector3<f64>, inside: &dyn Fn(&Point3<f64>) -> bool| loop {
            let p = Point3::new(
                s.uniform(-half.x, half.x),
                s.uniform(-half.y, half.y),
                s.uniform(-half.z, half.z),
            );
            if inside(&p) {
                return p;
            }
        };
        match self {
            Shape::Box(h) => within(*h, &|_| true),
            Shape::Sphere(r) => within(Vector3::repeat(*r), &|p| p.coords.norm() <= *r),
            Shape::Capsule(r, h) => within(Vector3::new(*r, *r, h + r), &|p| {
                Vector3::new(p.x, p.y, p.z - p.z.clamp(-h, *h)).norm() <= *r
            }),
            Shape::Cylinder(r, h) => within(Vector3::new(*r, *r, *h), &|p| p.x.hypot(p.y) <= *r),
            Shape::Ellipsoid(a) => within(*a, &|p| p.coords.component_div(a).norm() <= 1.0),
            Shape::Mesh(hull) => {
                let total = hull.cumulative.last().copied().unwrap_or(0.0);
                let pick = s.uniform(0.0, total);
                let k = hull
                    .cumulative
                    .partition_point(|&c| c < pick)
                    .min(hull.triangles.len() - 1);
                let [a, b, c] = hull.triangles[k];
                let (mut u, mut v) = (s.uniform(0.0, 1.0), s.uniform(0.0, 1.0));
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let on_face = a + (b - a) * u + (c - a) * v;
                // The cone's volume grows with the cube of the distance from its apex.
                hull.centroid + (on_face - hull.centroid) * s.uniform(0.0, 1.0).cbrt()
            }
        }
    }
}

impl Solid {
    /// How deep `p` (in the hand's frame) lies inside this solid.
    pub fn depth(&self, p: &Point3<f64>) -> f64 {
        self.shape.depth(&self.pose.inverse_transform_point(p))
    }
}

/// `n` points drawn uniformly from the union of the solids' volumes (overlaps counted once
/// per solid), in the hand's frame; the same `seed` draws the same points.
pub fn sample(solids: &[Solid], n: usize, seed: u64) -> Vec<Point3<f64>> {
    let mut s = Sampler::new(seed);
    let volumes: Vec<f64> = solids.iter().map(|solid| solid.shape.volume()).collect();
    let total: f64 = volumes.iter().sum();
    (0..n)
        .map(|_| {
            let mut pick = s.uniform(0.0, total);
            let i = volumes
                .iter()
                .position(|v| {
                    pick -= v;
                    pick <= 0.0
                })
                .unwrap_or(solids.len() - 1);
            solids[i].pose * solids[i].shape.sample(&mut s)
        })
        .collect()
}
