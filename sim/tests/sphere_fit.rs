//! Collision spheres fitted to collision geometry: the shipped descriptions hold what the fit
//! gives, a sphere never reaches farther outside the geometry than the overhang allows, more
//! overhang covers more, and a mesh's volume is sampled uniformly.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Point3, Vector3};
use sim::collision_geometry::{self, Shape, Solid};
use sim::sphere_fit::{fit, fit_links, fit_solids};

#[test]
fn every_shipped_arm_s_spheres_are_what_the_fit_gives() {
    for name in robots::Registry::shipped().names() {
        let d = Arc::new(robots::shipped(&name).expect("a shipped description"));
        let c = &d.collision;
        let again = fit(d.clone(), c.count, c.overhang).expect("fits");
        assert_eq!(
            again.spheres, c.spheres,
            "{name}: run `taskmap robots spheres {name} --write`"
        );
        assert!(
            (again.coverage - c.coverage).abs() < 1e-4,
            "{name}: coverage {}",
            again.coverage
        );
        assert!(
            (again.bulk - c.bulk).abs() < 1e-4,
            "{name}: bulk {}",
            again.bulk
        );
        let links = c
            .links
            .as_ref()
            .expect("every shipped arm's links have spheres");
        let again = fit_links(d.clone(), links.count, links.overhang).expect("fits");
        assert_eq!(again.spheres, links.spheres, "{name}'s links");
        assert_eq!(again.links.len() * links.count, links.spheres.len());
        assert!(
            (again.coverage - links.coverage).abs() < 1e-4,
            "{name}: links' coverage"
        );
    }
}

fn palm() -> Vec<Solid> {
    vec![Solid {
        geom: "palm".into(),
        pose: Isometry3::translation(0.0, 0.0, 0.03),
        shape: Shape::Box(Vector3::new(0.03, 0.1, 0.03)),
    }]
}

/// How far a point lies outside the palm box.
fn outside(p: &Point3<f64>) -> f64 {
    let local = p - Vector3::new(0.0, 0.0, 0.03);
    (local.coords.abs() - Vector3::new(0.03, 0.1, 0.03))
        .sup(&Vector3::zeros())
        .norm()
}

#[test]
fn no_sphere_reaches_farther_out_than_the_overhang_and_more_of_it_covers_more() {
    let mut coverage = Vec::new();
    for overhang in [0.0, 0.01] {
        let f = fit_solids(palm(), 4, overhang);
        assert_eq!(f.spheres.len(), 4);
        let mut s = relations_core::sample::Sampler::new(7);
        for sphere in &f.spheres {
            for _ in 0..500 {
                let p = Point3::from(sphere.center) + Vector3::from(s.unit()) * sphere.radius;
                assert!(
                    outside(&p) <= overhang + 2e-6,
                    "overhang {overhang}: {sphere:?} reaches {} out",
                    outside(&p)
                );
            }
        }
        coverage.push(f.coverage);
    }
    assert!(
        coverage[0] > 0.3 && coverage[1] > coverage[0] + 0.2,
        "{coverage:?}"
    );
    let more = |count| fit_solids(palm(), count, 0.005).coverage;
    assert!(more(8) > more(2));
}

#[test]
fn one_sphere_fits_a_ball_as_itself() {
    let one_ball = fit_solids(
        vec![Solid {
            geom: "ball".into(),
            pose: Isometry3::identity(),
            shape: Shape::Sphere(0.05),
        }],
        1,
        0.0,
    );
    assert!(one_ball.spheres[0].radius > 0.045, "{:?}", one_ball.spheres);
    assert!(one_ball.coverage > 0.75, "{}", one_ball.coverage);
}

#[test]
fn a_mesh_is_sampled_uniformly_through_its_volume() {
    // A 10 cm cube given as a mesh, off its body's origin.
    let xml = r#"<mujoco><asset><mesh name="cube" vertex="0 0 0 0.1 0 0 0 0.1 0 0.1 0.1 0  0 0 0.1 0.1 0 0.1 0 0.1 0.1 0.1 0.1 0.1"/></asset>
      <worldbody><body name="hand" pos="0 0 1"><geom type="mesh" mesh="cube" pos="0.2 0 0"/></body></worldbody></mujoco>"#;
    let model = MjModel::from_xml_string(xml).expect("compiles");
    let hand = model
        .name_to_id(MjtObjBase::mjOBJ_BODY, "hand")
        .expect("hand");
    let solids = collision_geometry::solids(&model, hand, &[hand]).expect("solids");
    assert_eq!(solids.len(), 1);
    assert!(
        (solids[0].shape.volume() - 1e-3).abs() < 1e-9,
        "{}",
        solids[0].shape.volume()
    );
    let points = collision_geometry::sample(&solids, 20_000, 5);
    let mean = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / points.len() as f64;
    let centre = solids[0].pose * Point3::origin();
    assert!(
        (mean - centre.coords).norm() < 2e-3,
        "mean {mean:?}, centre {centre:?}"
    );
    // A uniform sample of a cube puts an eighth of its points in each octant.
    let corner = points
        .iter()
        .filter(|p| (p.coords - centre.coords).iter().all(|v| *v > 0.0))
        .count() as f64
        / points.len() as f64;
    assert!((corner - 0.125).abs() < 0.01, "{corner}");
    assert!((solids[0].depth(&centre) - 0.05).abs() < 1e-6);
    assert!(
        solids
            .iter()
            .all(|s| s.depth(&Point3::new(1.0, 1.0, 1.0)) < 0.0)
    );
}
