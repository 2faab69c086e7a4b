"""Coefficients of the polynomial in relations-dsl's `atan2` (src/fastmath.rs).

atan(s) = s + s·z·P(z), z = s², for |s| ≤ tan(π/8). P is fitted in 50-digit arithmetic by
least squares on Chebyshev nodes of [0, tan²(π/8)] weighted for relative error, which is
within a hair of minimax at this degree. Prints the Rust array; run with mpmath installed
(`pip install mpmath`, not a project dependency): python3 scripts/atan_coefficients.py
"""
import mpmath as mp

mp.mp.dps = 50
A = mp.tan(mp.pi / 8)
Z = A * A
DEGREE = 9  # P has DEGREE + 1 coefficients


def target(z):
    s = mp.sqrt(z)
    return (mp.atan(s) / s - 1) / z


nodes = [Z * (1 - mp.cos(mp.pi * (k + mp.mpf(1) / 2) / 200)) / 2 for k in range(200)]
rows = []
rhs = []
for z in nodes:
    # The error in atan is s·z·ΔP, relative to atan(s) ≈ s, so weight by z.
    rows.append([z * z**j for j in range(DEGREE + 1)])
    rhs.append(z * target(z))
a = mp.matrix(rows)
b = mp.matrix(rhs)
coefficients = mp.lu_solve(a.T * a, a.T * b)
worst = mp.mpf(0)
for k in range(2001):
    s = A * k / 2000
    if s == 0:
        continue
    z = s * s
    p = sum(coefficients[j] * z**j for j in range(DEGREE + 1))
    approx = s + s * z * p
    worst = max(worst, abs(approx - mp.atan(s)) / mp.atan(s))
print(f"// max relative error of the polynomial itself: {mp.nstr(worst, 3)}")
print("const ATAN: [f64; %d] = [" % (DEGREE + 1))
for c in coefficients:
    print(f"    {float(c)!r},")  # the shortest decimal that is the same f64
print("];")
