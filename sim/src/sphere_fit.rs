//! Collision spheres fitted to a robot's own collision geometry (`taskmap robots spheres`).
//!
//! The geometry's volume is sampled uniformly ([`crate::collision_geometry`]); the samples are
//! split into `count` clusters (k-means from farthest-point seeds), and each cluster gets the
//! smallest sphere that encloses it (Bădoiu–Clarkson's iteration). Points are then handed to
//! the sphere they lie deepest in and the enclosing spheres taken again, keeping the set whose
//! summed volume is least. The spheres enclose every fitting sample, so they cover the
//! geometry up to the sampling's resolution; how far up is measured on samples the fit never
//! saw. Everything is seeded: the same model fits the same spheres.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{Point3, Vector3};
use relations_core::sample::Sampler;
use robots::{Description, LinkSphere, Sphere};

use crate::collision_geometry::{self, Solid};
use crate::error::SimError;

/// Samples the spheres are fitted to.
const FIT_SAMPLES: usize = 6000;
/// Every how many of them a sphere may be centred on.
const CANDIDATE_STRIDE: usize = 3;
/// Samples the coverage is measured on (drawn apart from the fitting ones).
const CHECK_SAMPLES: usize = 40_000;
/// Samples of the spheres' bounding box that measure their union's volume.
const BULK_SAMPLES: usize = 100_000;

/// A fit and what it reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The geoms it covers.
    pub solids: Vec<Solid>,
    /// The spheres, in the hand's frame.
    pub spheres: Vec<Sphere>,
    /// The share of the geometry's volume inside them.
    pub coverage: f64,
    /// Their union's volume over the geometry's.
    pub bulk: f64,
}

/// Fits `count` spheres to the collision geometry the description names (its
/// `collision.geometry`, on the robot's model compiled alone).
pub fn fit(description: Arc<Description>, count: usize, overhang: f64) -> Result<Fit, SimError> {
    let solids = solids(description)?;
    Ok(fit_solids(solids, count, overhang))
}

/// The collision solids the description's spheres are fitted to, in its hand's frame.
pub fn solids(description: Arc<Description>) -> Result<Vec<Solid>, SimError> {
    let world = crate::robot::alone(description.clone())?;
    let model = world.data.model();
    let body = |name: &str| model.name_to_id(MjtObjBase::mjOBJ_BODY, name);
    let hand = body(&description.hand.body).expect("the description was checked on this model");
    let bodies: Vec<usize> = description
        .collision
        .geometry
        .iter()
        .filter_map(|name| body(name))
        .collect();
    collision_geometry::solids(model, hand, &bodies)
        .map_err(|e| crate::arm::robot_problem(&description, "/collision/geometry", &e))
}

/// What a fit of the arm's links reached.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkFit {
    /// The spheres, link by link.
    pub spheres: Vec<LinkSphere>,
    /// The links with collision geometry, and their geoms.
    pub links: Vec<(String, Vec<String>)>,
    /// The share of all the links' volume inside their spheres.
    pub coverage: f64,
    /// The spheres' union volume over the links' volume, summed over the links.
    pub bulk: f64,
}

/// Fits `count` spheres to each arm link's own collision geometry, in the link's frame: the
/// bodies the description's joints move, the hand left to its own spheres.
pub fn fit_links(
    description: Arc<Description>,
    count: usize,
    overhang: f64,
) -> Result<LinkFit, SimError> {
    let world = crate::robot::alone(description.clone())?;
    let model = world.data.model();
    let mut fit = LinkFit {
        spheres: Vec::new(),
        links: Vec::new(),
        coverage: 0.0,
        bulk: 0.0,
    };
    let (mut volume, mut covered, mut union) = (0.0, 0.0, 0.0);
    for joint in &description.joints {
        let j = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, joint)
            .expect("the description was checked on this model");
        let link = model.jnt_bodyid()[j] as usize;
        let name = model
            .id_to_name(MjtObjBase::mjOBJ_BODY, link)
            .unwrap_or_default()
            .to_string();
        let solids = collision_geometry::solids(model, link, &[link])
            .map_err(|e| crate::arm::robot_problem(&description, "/collision/links", &e))?;
        if solids.is_empty() {
            continue;
        }
        let link_volume: f64 = solids.iter().map(|s| s.shape.volume()).sum();
        let f = fit_solids(solids, count, overhang);
        volume += link_volume;
        covered += f.coverage * link_volume;
        union += f.bulk * link_volume;
        fit.links.push((
            name.clone(),
            f.solids.iter().map(|s| s.geom.clone()).collect(),
        ));
        fit.spheres.extend(f.spheres.iter().map(|s| LinkSphere {
            body: name.clone(),
            center: s.center,
            radius: s.radius,
        }));
    }
    if volume > 0.0 {
        fit.coverage = covered / volume;
        fit.bulk = union / volume;
    }
    Ok(fit)
}

/// Fits `count` spheres (at least one) to `solids`.
pub fn fit_solids(solids: Vec<Solid>, count: usize, overhang: f64) -> Fit {
    let points = collision_geometry::sample(&solids, FIT_SAMPLES, 1);
    let spheres: Vec<Sphere> = cover(&solids, &points, count.max(1), overhang.max(0.0))
        .iter()
        .map(|(c, r)| Sphere {
            center: [c.x, c.y, c.z].map(round_um),
            radius: round_um(*r),
        })
        .collect();
    let (coverage, bulk) = measure(&solids, &spheres);
    Fit {
        solids,
        spheres,
        coverage,
        bulk,
    }
}

/// What `spheres` reach on `solids`: the share of the solids' volume inside them, measured on
/// samples no fit uses, and their union's volume over the solids'.
pub fn measure(solids: &[Solid], spheres: &[Sphere]) -> (f64, f64) {
    let spheres: Vec<(Point3<f64>, f64)> = spheres
        .iter()
        .map(|s| (Point3::from(s.center), s.radius))
        .collect();
    let check = collision_geometry::sample(solids, CHECK_SAMPLES, 2);
    let inside = check.iter().filter(|p| depth(&spheres, p).0 <= 0.0).count();
    let volume: f64 = solids.iter().map(|s| s.shape.volume()).sum();
    (
        inside as f64 / check.len() as f64,
        union_volume(&spheres) / volume,
    )
}

/// A length rounded up to the micrometre: the description keeps readable numbers, and rounding
/// a radius up never uncovers a point.
fn round_um(v: f64) -> f64 {
    (v * 1e6).ceil() / 1e6
}

/// `count` spheres picked greedily from candidates centred on `points`, each as large as the
/// geometry's depth there plus `overhang`: at every pick, the candidate that covers the most
/// points not yet covered.
fn cover(
    solids: &[Solid],
    points: &[Point3<f64>],
    count: usize,
    overhang: f64,
) -> Vec<(Point3<f64>, f64)> {
    let candidates: Vec<(Point3<f64>, f64)> = points
        .iter()
        .step_by(CANDIDATE_STRIDE)
        .map(|p| {
            let depth = solids.iter().map(|s| s.depth(p)).fold(0.0, f64::max);
            (*p, depth + overhang)
        })
        .filter(|(_, r)| *r > 0.0)
        .collect();
    // Which points each candidate holds, found once: each pick then only counts.
    let holds: Vec<Vec<u32>> = candidates
        .iter()
        .map(|(c, r)| {
            (0..points.len() as u32)
                .filter(|&i| squared_distance(&points[i as usize], c) <= r * r)
                .collect()
        })
        .collect();
    let mut covered = vec![false; points.len()];
    let mut chosen = Vec::with_capacity(count);
    for _ in 0..count {
        let gain = |k: &usize| holds[*k].iter().filter(|&&i| !covered[i as usize]).count();
        let Some(best) = (0..candidates.len()).max_by_key(gain) else {
            break;
        };
        for &i in &holds[best] {
            covered[i as usize] = true;
        }
        chosen.push(candidates[best]);
    }
    chosen
}

/// |a − b|², written out: the fit evaluates it tens of millions of times, and unoptimised
/// builds (the tests) pay for every generic layer of nalgebra's.
fn squared_distance(a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let (x, y, z) = (a.x - b.x, a.y - b.y, a.z - b.z);
    x * x + y * y + z * z
}

/// How far `p` lies outside the sphere it is deepest in (negative inside), and that sphere.
fn depth(spheres: &[(Point3<f64>, f64)], p: &Point3<f64>) -> (f64, usize) {
    spheres
        .iter()
        .enumerate()
        .map(|(i, (c, r))| (squared_distance(p, c).sqrt() - r, i))
        .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
}

/// The volume of the spheres' union, by uniform samples of their bounding box.
fn union_volume(spheres: &[(Point3<f64>, f64)]) -> f64 {
    let lo = spheres
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |m, (c, r)| {
            m.inf(&(c.coords - Vector3::repeat(*r)))
        });
    let hi = spheres
        .iter()
        .fold(Vector3::repeat(f64::NEG_INFINITY), |m, (c, r)| {
            m.sup(&(c.coords + Vector3::repeat(*r)))
        });
    let mut s = Sampler::new(3);
    let inside = (0..BULK_SAMPLES)
        .filter(|_| {
            let p = Point3::new(
                s.uniform(lo.x, hi.x),
                s.uniform(lo.y, hi.y),
                s.uniform(lo.z, hi.z),
            );
            depth(spheres, &p).0 <= 0.0
        })
        .count();
    (hi - lo).product() * inside as f64 / BULK_SAMPLES as f64
}
