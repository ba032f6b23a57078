//! `J_ij` against quadrature for random and stiff horizons, and the face sum against the sum of its terms.

use super::*;
use crate::rng::Rng;
use crate::shading::quadrature::integrate_unit_square;

fn reference(i: u32, j: u32, c: [f64; 3]) -> f64 {
    let f = |x: f64, y: f64| {
        let l = c[0] + c[1] * x + c[2] * y;
        if l < 0.0 {
            0.0
        } else {
            (PI * i as f64 * x).cos() * (PI * j as f64 * y).cos() * l
        }
    };
    integrate_unit_square(&f, &[c], 1e-13, 1e-15)
}

fn check(i: u32, j: u32, c: [f64; 3]) {
    let got = face_integral(i, j, c[0], c[1], c[2]);
    let want = reference(i, j, c);
    // 1e-9 relative of the scale of l over the square (J can be ~0 by symmetry).
    let scale = c[0].abs() + c[1].abs() + c[2].abs();
    assert!(
        (got - want).abs() <= 1e-9 * scale,
        "i={i} j={j} c={c:?}: {got:e} vs {want:e}"
    );
}

#[test]
fn face_integral_matches_quadrature_for_random_horizons() {
    // l(x,y) = n.F + n.U (2x-1) + n.V (2y-1) for random unit n: c0 = n.F - n.U - n.V.
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let n = rng.unit_vector();
        let c = [n.z - n.x - n.y, 2.0 * n.x, 2.0 * n.y];
        for i in 0..16 {
            for j in 0..16 {
                check(i, j, c);
            }
        }
    }
}

#[test]
fn face_dct_sum_equals_the_sum_of_face_integrals() {
    // The table-driven sum against sum c_ij J_ij from face_integral, for
    // random coefficients and horizons, K = 9.
    let mut rng = Rng::new(11);
    let k = 9;
    for _ in 0..20 {
        let n = rng.unit_vector();
        let c = [n.z - n.x - n.y, 2.0 * n.x, 2.0 * n.y];
        let coeffs: Vec<[f64; 3]> = (0..k * k)
            .map(|_| {
                [
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                ]
            })
            .collect();
        let got = face_dct_sum(c, &DctFace::new(&coeffs, k, k));
        for ch in 0..3 {
            let mut want = 0.0;
            for j in 0..k {
                for i in 0..k {
                    want +=
                        coeffs[j * k + i][ch] * face_integral(i as u32, j as u32, c[0], c[1], c[2]);
                }
            }
            assert!((got[ch] - want).abs() < 1e-12, "{got:?} vs {want}");
        }
    }
}

#[test]
fn face_integral_stiff_horizons() {
    let cases = [
        [1.0, 0.0, 0.0],    // normal along the face axis: unclipped
        [0.0, 2.0, 0.0],    // horizon along the edge x = 0
        [-1.0, 2.0, 0.0],   // horizon parallel to a face edge (x = 1/2)
        [-1.0, 1.0, 1.0],   // horizon through two face corners (the diagonal)
        [0.0, 1.0, -1.0],   // horizon through the corner (0, 0)
        [-0.5, 1.0, 1e-13], // nearly parallel to the wave fronts
    ];
    for c in cases {
        for i in 0..16 {
            for j in 0..16 {
                check(i, j, c);
            }
        }
    }
}
