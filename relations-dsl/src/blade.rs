//! Blades of the conformal algebra G(4,1) and their product tables.
//!
//! Two bases share one 5-bit layout. The *orthonormal* basis e1, e2, e3, e₊, e₋ (e₊² = 1,
//! e₋² = −1) makes the geometric product a sign computation; the *null* basis e1, e2, e3, e₀, e∞
//! (e₀ = ½(e₋ − e₊), e∞ = e₋ + e₊, e₀·e∞ = −1) is the one a roboticist reads coefficients in.
//! The symbolic engine works in the null basis so that a point `x + ½|x|²e∞ + e₀` has no
//! coefficient that only cancels after expansion; its tables are derived once from the
//! orthonormal product.

use std::sync::OnceLock;

/// Number of basis blades of G(4,1).
pub const BLADES: usize = 32;

/// Bit of e₀ (null basis) or e₊ (orthonormal basis).
pub const E0_BIT: u8 = 8;
/// Bit of e∞ (null basis) or e₋ (orthonormal basis).
pub const EINF_BIT: u8 = 16;

/// Grade of a blade.
pub fn grade(blade: u8) -> u32 {
    blade.count_ones()
}

/// Sign of reordering the vectors of `a` followed by those of `b` into increasing order.
pub fn reorder_sign(a: u8, b: u8) -> f64 {
    let mut a = a >> 1;
    let mut swaps = 0;
    while a != 0 {
        swaps += (a & b).count_ones();
        a >>= 1;
    }
    if swaps % 2 == 0 { 1.0 } else { -1.0 }
}

/// Geometric product of two orthonormal blades: coefficient and resulting blade.
pub fn orthonormal_product(a: u8, b: u8) -> (f64, u8) {
    let metric = if (a & b & EINF_BIT) != 0 { -1.0 } else { 1.0 };
    (reorder_sign(a, b) * metric, a ^ b)
}

/// A multivector as 32 dense coefficients.
pub type Dense = [f64; BLADES];

fn outer_dense(x: &Dense, y: &Dense) -> Dense {
    let mut out = [0.0; BLADES];
    for (a, &xa) in x.iter().enumerate() {
        if xa == 0.0 {
            continue;
        }
        for (b, &yb) in y.iter().enumerate() {
            if yb == 0.0 || (a & b) != 0 {
                continue;
            }
            out[a | b] += reorder_sign(a as u8, b as u8) * xa * yb;
        }
    }
    out
}

fn vector(bits: &[(u8, f64)]) -> Dense {
    let mut v = [0.0; BLADES];
    for &(bit, c) in bits {
        v[bit as usize] += c;
    }
    v
}

fn scalar_one() -> Dense {
    let mut one = [0.0; BLADES];
    one[0] = 1.0;
    one
}

/// Builds a blade as the outer product of its basis vectors, each given in the other basis.
fn change_basis(blade: u8, image: impl Fn(u8) -> Dense) -> Dense {
    let mut acc = scalar_one();
    for bit in [1u8, 2, 4, E0_BIT, EINF_BIT] {
        if blade & bit != 0 {
            acc = outer_dense(&acc, &image(bit));
        }
    }
    acc
}

/// Orthonormal coefficients of a null-basis blade.
pub fn null_to_orthonormal(blade: u8) -> Dense {
    change_basis(blade, |bit| match bit {
        E0_BIT => vector(&[(E0_BIT, -0.5), (EINF_BIT, 0.5)]),
        EINF_BIT => vector(&[(E0_BIT, 1.0), (EINF_BIT, 1.0)]),
        b => vector(&[(b, 1.0)]),
    })
}

/// Null-basis coefficients of an orthonormal blade.
pub fn orthonormal_to_null(blade: u8) -> Dense {
    change_basis(blade, |bit| match bit {
        // e₊ = ½e∞ − e₀, e₋ = e₀ + ½e∞
        E0_BIT => vector(&[(E0_BIT, -1.0), (EINF_BIT, 0.5)]),
        EINF_BIT => vector(&[(E0_BIT, 1.0), (EINF_BIT, 0.5)]),
        b => vector(&[(b, 1.0)]),
    })
}

/// Converts a dense orthonormal multivector into null-basis coefficients.
pub fn dense_to_null(x: &Dense) -> Dense {
    let mut out = [0.0; BLADES];
    for (blade, &c) in x.iter().enumerate() {
        if c != 0.0 {
            let image = orthonormal_to_null(blade as u8);
            for (k, v) in image.iter().enumerate() {
                out[k] += c * v;
            }
        }
    }
    out
}

/// Converts null-basis coefficients into a dense orthonormal multivector.
pub fn null_to_dense(x: &Dense) -> Dense {
    let mut out = [0.0; BLADES];
    for (blade, &c) in x.iter().enumerate() {
        if c != 0.0 {
            let image = null_to_orthonormal(blade as u8);
            for (k, v) in image.iter().enumerate() {
                out[k] += c * v;
            }
        }
    }
    out
}

/// A bilinear product of null-basis blades, as sparse lists `table[a][b] = [(blade, coefficient)]`.
pub type Table = Vec<Vec<Vec<(u8, f64)>>>;

/// The bilinear products the DSL offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Product {
    /// Geometric product `a * b`.
    Geometric,
    /// Outer product `a ^ b`.
    Outer,
    /// Left contraction `a | b` (grade `b − a`; equals the dot product on vectors).
    Inner,
}

fn orthonormal_bilinear(product: Product, a: u8, b: u8) -> Option<(f64, u8)> {
    match product {
        Product::Geometric => Some(orthonormal_product(a, b)),
        Product::Outer => ((a & b) == 0).then(|| (reorder_sign(a, b), a | b)),
        Product::Inner => {
            let (c, k) = orthonormal_product(a, b);
            (grade(a) <= grade(b) && grade(k) == grade(b) - grade(a)).then_some((c, k))
        }
    }
}

fn build_table(product: Product) -> Table {
    let mut table = vec![vec![Vec::new(); BLADES]; BLADES];
    for a in 0..BLADES as u8 {
        let xa = null_to_orthonormal(a);
        for b in 0..BLADES as u8 {
            let xb = null_to_orthonormal(b);
            let mut dense = [0.0; BLADES];
            for (i, &ci) in xa.iter().enumerate() {
                if ci == 0.0 {
                    continue;
                }
                for (j, &cj) in xb.iter().enumerate() {
                    if cj == 0.0 {
                        continue;
                    }
                    if let Some((s, k)) = orthonormal_bilinear(product, i as u8, j as u8) {
                        dense[k as usize] += s * ci * cj;
                    }
                }
            }
            let null = dense_to_null(&dense);
            table[a as usize][b as usize] = null
                .iter()
                .enumerate()
                .filter(|(_, c)| c.abs() > 1e-12)
                .map(|(k, &c)| (k as u8, c))
                .collect();
        }
    }
    table
}

/// The null-basis table of a product, built on first use.
pub fn table(product: Product) -> &'static Table {
    static GEOMETRIC: OnceLock<Table> = OnceLock::new();
    static OUTER: OnceLock<Table> = OnceLock::new();
    static INNER: OnceLock<Table> = OnceLock::new();
    let cell = match product {
        Product::Geometric => &GEOMETRIC,
        Product::Outer => &OUTER,
        Product::Inner => &INNER,
    };
    cell.get_or_init(|| build_table(product))
}

/// Sign that reversion gives a blade of this grade.
pub fn reverse_sign(blade: u8) -> f64 {
    let g = grade(blade);
    if (g * g.saturating_sub(1) / 2).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

/// Parses a blade name of the null basis (`e1`, `e31`, `einf`, `e0`, `e2inf`, `e0inf`, `e123`)
/// into its canonical bits and the sign relating the name to the canonical blade.
pub fn parse_blade(name: &str) -> Option<(u8, f64)> {
    let mut rest = name.strip_prefix('e')?;
    if rest.is_empty() {
        return None;
    }
    let mut order = Vec::new();
    while !rest.is_empty() {
        let (bit, len) = match rest.as_bytes()[0] {
            b'1' => (1u8, 1),
            b'2' => (2, 1),
            b'3' => (4, 1),
            b'0' => (E0_BIT, 1),
            b'i' if rest.starts_with("inf") => (EINF_BIT, 3),
            _ => return None,
        };
        if order.contains(&bit) {
            return None;
        }
        order.push(bit);
        rest = &rest[len..];
    }
    let mut sign = 1.0;
    let mut bits = 0u8;
    for &bit in &order {
        sign *= reorder_sign(bits, bit);
        bits |= bit;
    }
    Some((bits, sign))
}

/// Canonical name of a null-basis blade.
pub fn blade_name(blade: u8) -> String {
    if blade == 0 {
        return "scalar".into();
    }
    let mut name = String::from("e");
    for (bit, part) in [
        (1u8, "1"),
        (2, "2"),
        (4, "3"),
        (E0_BIT, "0"),
        (EINF_BIT, "inf"),
    ] {
        if blade & bit != 0 {
            name.push_str(part);
        }
    }
    name
}

/// Named groups of blades a coefficient index may use instead of listing blades.
pub fn named_part(name: &str) -> Option<&'static [&'static str]> {
    Some(match name {
        "scalar" => &["scalar"],
        "vector" => &["e1", "e2", "e3"],
        "bivector" => &["e23", "e31", "e12"],
        "moment" => &["e1inf", "e2inf", "e3inf"],
        "offset" => &["einf"],
        "origin" => &["e0"],
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coeff(table: &Table, a: u8, b: u8, k: u8) -> f64 {
        table[a as usize][b as usize]
            .iter()
            .find(|(blade, _)| *blade == k)
            .map_or(0.0, |(_, c)| *c)
    }

    #[test]
    fn null_vectors_have_the_conformal_metric() {
        let gp = table(Product::Geometric);
        assert_eq!(coeff(gp, E0_BIT, E0_BIT, 0), 0.0);
        assert_eq!(coeff(gp, EINF_BIT, EINF_BIT, 0), 0.0);
        let inner = table(Product::Inner);
        assert_eq!(coeff(inner, E0_BIT, EINF_BIT, 0), -1.0);
        assert_eq!(coeff(inner, EINF_BIT, E0_BIT, 0), -1.0);
        assert_eq!(coeff(inner, 1, 1, 0), 1.0);
    }

    #[test]
    fn basis_changes_are_inverse() {
        for blade in 0..BLADES as u8 {
            let mut x = [0.0; BLADES];
            x[blade as usize] = 1.0;
            let back = dense_to_null(&null_to_dense(&x));
            for (k, v) in back.iter().enumerate() {
                assert!((v - x[k]).abs() < 1e-12, "blade {blade} component {k}");
            }
        }
    }

    #[test]
    fn blade_names_carry_their_reordering_sign() {
        assert_eq!(parse_blade("e31"), Some((5, -1.0)));
        assert_eq!(parse_blade("e13"), Some((5, 1.0)));
        assert_eq!(parse_blade("e1inf"), Some((1 | EINF_BIT, 1.0)));
        assert_eq!(parse_blade("einf0"), Some((E0_BIT | EINF_BIT, -1.0)));
        assert_eq!(parse_blade("e11"), None);
        assert_eq!(parse_blade("e4"), None);
        assert_eq!(blade_name(1 | EINF_BIT), "e1inf");
    }
}
