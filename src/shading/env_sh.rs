//! Spherical-harmonics irradiance (Ramamoorthi and Hanrahan 2001, "An
//! efficient representation for irradiance environment maps", SIGGRAPH):
//! `E(n) = sum_l A_l sum_m L_lm Y_lm(n)`, the baseline of docs/math.md section 6.
//!
//! Real SH, orthonormal on the sphere, index `l^2 + l + m`:
//! `Y_l0 = K_l0 P_l(z)`, `Y_lm = sqrt2 K_lm P_l^m(z) cos(m phi)` (`m > 0`),
//! `Y_l-m = sqrt2 K_lm P_l^m(z) sin(m phi)`, `K_lm = sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!)`,
//! associated Legendre functions without the Condon-Shortley phase.
//! `P_l^m(z) cos(m phi) = Ptilde_l^m(z) Re((x + i y)^m)` with `Ptilde` a
//! polynomial, so the basis is evaluated from Cartesian `(x, y, z)` with no
//! trigonometry.

use glam::DVec3;
use std::f64::consts::PI;

/// Highest SH order supported (`(L+1)^2` coefficients).
pub const SH_MAX_ORDER: usize = 8;

/// Number of coefficients of order `l`: `(l+1)^2`.
pub fn sh_count(order: usize) -> usize {
    (order + 1) * (order + 1)
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// All real SH basis functions up to `order` at the unit direction `d`:
/// [`sh_polynomials`] times [`sh_norm`].
pub fn sh_basis(order: usize, d: DVec3) -> Vec<f64> {
    let mut out = sh_polynomials(order, d);
    for l in 0..=order {
        for m in -(l as i64)..=l as i64 {
            out[((l * l + l) as i64 + m) as usize] *= sh_norm(l, m);
        }
    }
    out
}

/// The real basis functions' normalisation `K_lm = sqrt((2l + 1) / (4 pi)
/// (l - |m|)! / (l + |m|)!)`, times `sqrt 2` for `m != 0`.
pub fn sh_norm(l: usize, m: i64) -> f64 {
    let a = m.unsigned_abs() as usize;
    let k = ((2 * l + 1) as f64 / (4.0 * PI) * factorial(l - a) / factorial(l + a)).sqrt();
    if m == 0 {
        k
    } else {
        std::f64::consts::SQRT_2 * k
    }
}

/// The polynomial part of every real basis function up to `order` at the
/// unit direction `d`, index `l^2 + l + m`: the associated Legendre
/// polynomial `Ptilde_l^m(z)` (no Condon-Shortley phase) times `Re (x +
/// iy)^m` for `m >= 0` and `Im (x + iy)^|m|` for `m < 0`.
pub fn sh_polynomials(order: usize, d: DVec3) -> Vec<f64> {
    let mut out = vec![0.0; sh_count(order)];
    // (x + i y)^m
    let mut re = 1.0;
    let mut im = 0.0;
    for m in 0..=order {
        // Ptilde_m^m = (2m - 1)!!, Ptilde_{m+1}^m = z (2m + 1) Ptilde_m^m, then
        // (l - m) P_l = (2l - 1) z P_{l-1} - (l + m - 1) P_{l-2}.
        let mut p_prev = 0.0;
        let mut p = (1..=m).map(|k| (2 * k - 1) as f64).product::<f64>();
        for l in m..=order {
            if l > m {
                let next = if l == m + 1 {
                    d.z * (2 * m + 1) as f64 * p
                } else {
                    ((2 * l - 1) as f64 * d.z * p - (l + m - 1) as f64 * p_prev) / (l - m) as f64
                };
                p_prev = p;
                p = next;
            }
            let base = l * l + l;
            if m == 0 {
                out[base] = p;
            } else {
                out[base + m] = p * re;
                out[base - m] = p * im;
            }
        }
        let (r2, i2) = (re * d.x - im * d.y, re * d.y + im * d.x);
        re = r2;
        im = i2;
    }
    out
}

/// Ramamoorthi-Hanrahan's `A_l = 2 pi integral_0^1 z P_l(z) dz`: `pi`,
/// `2 pi/3`, then 0 for odd `l` and
/// `2 pi (-1)^(l/2-1) / ((l+2)(l-1)) l! / (2^l ((l/2)!)^2)` for even `l`.
pub fn sh_irradiance_factor(l: usize) -> f64 {
    match l {
        0 => PI,
        1 => 2.0 * PI / 3.0,
        _ if l % 2 == 1 => 0.0,
        _ => {
            let sign = if (l / 2 - 1).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            2.0 * PI * sign / (((l + 2) * (l - 1)) as f64) * factorial(l)
                / (2f64.powi(l as i32) * factorial(l / 2).powi(2))
        }
    }
}

/// The coefficients the GPU twin reads: `A_l K_lm (sqrt 2 for m != 0) L_lm`,
/// so the shader evaluates only the polynomial part `Ptilde_l^m(z)
/// Re/Im (x + iy)^m` of each basis function (no factorials, no square roots
/// per pixel). `sh_irradiance(n) = sum_idx folded[idx] * poly_idx(n)`.
pub fn sh_irradiance_gpu_coefficients(coeffs: &[[f64; 3]], order: usize) -> Vec<[f64; 3]> {
    sh_scaled_coefficients(coeffs, order, sh_irradiance_factor)
}

/// `factor(l) K_lm (sqrt 2 for m != 0) L_lm` for `l <= order`: the
/// coefficients a shader reads when it evaluates only the polynomial part
/// of each basis function ([`sh_irradiance_gpu_coefficients`] with `A_l`,
/// the glossy environment's `env-phong-sh` with 1, its per-pixel zonal
/// factors applied in the shader).
pub fn sh_scaled_coefficients(
    coeffs: &[[f64; 3]],
    order: usize,
    factor: impl Fn(usize) -> f64,
) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; sh_count(order)];
    for l in 0..=order {
        let a = factor(l);
        for m in 0..=l {
            let k = ((2 * l + 1) as f64 / (4.0 * PI) * factorial(l - m) / factorial(l + m)).sqrt();
            let scale = a
                * k
                * if m == 0 {
                    1.0
                } else {
                    std::f64::consts::SQRT_2
                };
            for idx in [l * l + l + m, l * l + l - m] {
                out[idx] = coeffs[idx].map(|c| c * scale);
            }
        }
    }
    out
}

/// `E(n) = sum_(l <= order) A_l sum_m L_lm Y_lm(n)` from RGB coefficients
/// `coeffs[l^2 + l + m]` (which may hold a higher order; extra ones are ignored).
pub fn sh_irradiance(n: DVec3, coeffs: &[[f64; 3]], order: usize) -> [f64; 3] {
    let y = sh_basis(order, n);
    let mut e = [0.0; 3];
    for l in 0..=order {
        let a = sh_irradiance_factor(l);
        if a == 0.0 {
            continue;
        }
        for idx in l * l..sh_count(l) {
            for ch in 0..3 {
                e[ch] += a * coeffs[idx][ch] * y[idx];
            }
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::shading::quadrature::gauss_legendre;

    #[test]
    fn basis_is_orthonormal() {
        // Product rule exact for degree <= 2 * SH_MAX_ORDER: Gauss-Legendre
        // in z (12 nodes: degree 23) times 20 uniform azimuths (trig degree < 20).
        let order = SH_MAX_ORDER;
        let count = sh_count(order);
        let mut gram = vec![0.0; count * count];
        for (z, wz) in gauss_legendre(12) {
            for k in 0..20 {
                let phi = 2.0 * PI * k as f64 / 20.0;
                let r = (1.0 - z * z).sqrt();
                let y = sh_basis(order, DVec3::new(r * phi.cos(), r * phi.sin(), z));
                let w = wz * 2.0 * PI / 20.0;
                for a in 0..count {
                    for b in 0..count {
                        gram[a * count + b] += w * y[a] * y[b];
                    }
                }
            }
        }
        for a in 0..count {
            for b in 0..count {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!(
                    (gram[a * count + b] - want).abs() < 1e-12,
                    "<Y{a}, Y{b}> = {}",
                    gram[a * count + b]
                );
            }
        }
    }

    #[test]
    fn gpu_coefficients_give_the_same_irradiance() {
        // sum folded[idx] * poly_idx(n) (the shader's evaluation, written
        // here with the basis divided by its K_lm sqrt2 factors) = sh_irradiance.
        let coeffs: Vec<[f64; 3]> = (0..sh_count(8))
            .map(|i| [((i * 7919) % 13) as f64 - 6.0, 1.0, (i as f64).sin()])
            .collect();
        for order in 0..=SH_MAX_ORDER {
            let folded = sh_irradiance_gpu_coefficients(&coeffs, order);
            for n in [
                DVec3::new(0.3, -0.5, 0.81).normalize(),
                DVec3::Z,
                DVec3::new(-1.0, 2.0, 0.5).normalize(),
            ] {
                let y = sh_basis(order, n);
                let want = sh_irradiance(n, &coeffs, order);
                let mut got = [0.0; 3];
                for l in 0..=order {
                    for m in -(l as i64)..=(l as i64) {
                        let idx = (l * l + l) as i64 + m;
                        let am = m.unsigned_abs() as usize;
                        let k = ((2 * l + 1) as f64 / (4.0 * PI) * factorial(l - am)
                            / factorial(l + am))
                        .sqrt()
                            * if am == 0 {
                                1.0
                            } else {
                                std::f64::consts::SQRT_2
                            };
                        for ch in 0..3 {
                            got[ch] += folded[idx as usize][ch] * y[idx as usize] / k;
                        }
                    }
                }
                for ch in 0..3 {
                    assert!(
                        (got[ch] - want[ch]).abs() < 1e-12 * (1.0 + want[ch].abs()),
                        "order {order}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn irradiance_factors_match_quadrature() {
        // A_l = 2 pi integral_0^1 z P_l(z) dz; Gauss on [0, 1] is exact here.
        for l in 0..=SH_MAX_ORDER {
            let mut a = 0.0;
            for (x, w) in gauss_legendre(10) {
                let z = 0.5 * (x + 1.0);
                let (mut p0, mut p1) = (1.0, z);
                let pl = if l == 0 {
                    1.0
                } else {
                    for k in 2..=l {
                        let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    p1
                };
                a += 0.5 * w * 2.0 * PI * z * pl;
            }
            assert!(
                (a - sh_irradiance_factor(l)).abs() < 1e-13,
                "l={l}: {a} vs {}",
                sh_irradiance_factor(l)
            );
        }
        assert!((sh_irradiance_factor(2) - PI / 4.0).abs() < 1e-15);
        assert!((sh_irradiance_factor(4) + PI / 24.0).abs() < 1e-15);
    }
}
