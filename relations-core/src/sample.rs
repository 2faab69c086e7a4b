//! Seeded generic configurations of primitives, for compile-time proofs and tests.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use crate::kind::{Kind, Role, cross, dot};

/// A seeded source of generic primitive coefficients.
pub struct Sampler {
    rng: ChaCha8Rng,
}

impl Sampler {
    /// A sampler with a fixed seed.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * u
    }

    /// A random sign.
    pub fn sign(&mut self) -> f64 {
        if self.rng.next_u64() & 1 == 0 {
            1.0
        } else {
            -1.0
        }
    }

    /// A unit vector, uniformly on the sphere.
    pub fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            ];
            let n = dot(&v, &v);
            if (0.01..=1.0).contains(&n) {
                let n = n.sqrt();
                return [v[0] / n, v[1] / n, v[2] / n];
            }
        }
    }

    /// Coefficients of a generic primitive of `kind`.
    pub fn primitive(&mut self, kind: Kind) -> Vec<f64> {
        let mut c = vec![0.0; kind.len()];
        for f in kind.fields() {
            let o = f.offset;
            match f.role {
                Role::Anchor => {
                    for x in &mut c[o..o + 3] {
                        *x = self.uniform(-1.0, 1.0);
                    }
                }
                Role::Direction => c[o..o + 3].copy_from_slice(&self.unit()),
                Role::Scalar => c[o] = self.uniform(0.2, 1.0),
                Role::Rotor => {
                    let q = loop {
                        let q: [f64; 4] = std::array::from_fn(|_| self.uniform(-1.0, 1.0));
                        let n = q.iter().map(|x| x * x).sum::<f64>();
                        if (0.01..=1.0).contains(&n) {
                            break q.map(|x| x / n.sqrt());
                        }
                    };
                    c[o..o + 4].copy_from_slice(&q);
                }
            }
        }
        if kind == Kind::Circle {
            // The zero-angle direction lies in the circle's plane.
            let n = [c[3], c[4], c[5]];
            let t = self.unit();
            let u = cross(&n, &t);
            let len = dot(&u, &u).sqrt();
            c[7..10].copy_from_slice(&[u[0] / len, u[1] / len, u[2] / len]);
        }
        c
    }

    /// A random twist with components in `[-1, 1)`.
    pub fn twist(&mut self) -> [f64; 6] {
        std::array::from_fn(|_| self.uniform(-1.0, 1.0))
    }
}
