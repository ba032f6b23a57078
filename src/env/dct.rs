//! Per-face 2D DCT-II coefficients of the cubemap's images (docs/math.md sections 5.1-5.3),
//! by `rustdct`.
//!
//! `rustdct`'s DCT-II is unnormalised, `X_k = sum_n x_n cos(pi k (n + 1/2)/M)`.
//! The orthonormal coefficient is `C_k = alpha_k X_k` and the cosine series
//! that passes through the texel centres `x_n = (n + 1/2)/M` is
//! `f(x) = sum_k c_k cos(pi k x)` with `c_k = alpha_k C_k = alpha_k^2 X_k`,
//! `alpha_0^2 = 1/M`, `alpha_k^2 = 2/M`; in 2D `c_ij = alpha_i^2 alpha_j^2 X_ij`.

use super::cubemap::{Cubemap, texel_edge};
use crate::shading::env_dct::FaceCoefficients;
use rustdct::DctPlanner;

/// Which image of a face is transformed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DctImage {
    /// `L_f` (the paper's model).
    Radiance,
    /// `L_f / |q|^4` (docs/math.md section 5.2).
    Folded,
    /// `(L_f - Lbar_f) / |q|^4`, `Lbar_f` the face's mean radiance.
    FoldedResidual,
}

/// `|q|^4` at the centre of texel `(col, row)` of an `m`-sized face.
pub fn cube_point_length4(col: usize, row: usize, m: usize) -> f64 {
    let h = 1.0 / m as f64;
    let s = texel_edge(col, m) + h;
    let t = texel_edge(row, m) + h;
    let q2 = 1.0 + s * s + t * t;
    q2 * q2
}

/// The full `M x M` coefficients `c_ij` of `image` on every face.
pub fn dct_coefficients(cube: &Cubemap, image: DctImage) -> FaceCoefficients {
    let m = cube.size;
    let mut planner = DctPlanner::<f64>::new();
    let dct = planner.plan_dct2(m);
    let alpha2 = |k: usize| {
        if k == 0 {
            1.0 / m as f64
        } else {
            2.0 / m as f64
        }
    };
    let mut c = vec![[0.0; 3]; 6 * m * m];
    let mut buf = vec![0.0; m * m];
    let mut column = vec![0.0; m];
    for face in 0..6 {
        let mean = cube.face_mean(face);
        for ch in 0..3 {
            for row in 0..m {
                for col in 0..m {
                    let l = cube.texels[cube.index(face, col, row)][ch];
                    buf[row * m + col] = match image {
                        DctImage::Radiance => l,
                        DctImage::Folded => l / cube_point_length4(col, row, m),
                        DctImage::FoldedResidual => {
                            (l - mean[ch]) / cube_point_length4(col, row, m)
                        }
                    };
                }
            }
            // Along x (each row), then along y (each column).
            for row in buf.chunks_mut(m) {
                dct.process_dct2(row);
            }
            for col in 0..m {
                for row in 0..m {
                    column[row] = buf[row * m + col];
                }
                dct.process_dct2(&mut column);
                for row in 0..m {
                    buf[row * m + col] = column[row];
                }
            }
            for j in 0..m {
                for i in 0..m {
                    c[(face * m + j) * m + i][ch] = alpha2(i) * alpha2(j) * buf[j * m + i];
                }
            }
        }
    }
    FaceCoefficients { k: m, c }
}

/// The full coefficients of the three images, in [`DctImage`] order
/// (radiance, folded, folded residual).
pub fn all_images(cube: &Cubemap) -> [FaceCoefficients; 3] {
    [
        DctImage::Radiance,
        DctImage::Folded,
        DctImage::FoldedResidual,
    ]
    .map(|image| dct_coefficients(cube, image))
}

/// One texel's three images' values as the GPU's passes sum them: the
/// radiance `L`, the folded `L / |q|^4` and the weight `1 / |q|^4` (the
/// last in its first channel).
type Triple = [[f64; 3]; 3];

/// `cos(pi i (2 c + 1) / (2 m))` (twin of `dct_cos` in the DCT passes'
/// shaders, which reduce the argument in integers to `(-pi, pi]`, where
/// Vulkan bounds `cos`'s error).
pub fn dct_cos(i: usize, c: usize, m: usize) -> f64 {
    let mut n = ((i * (2 * c + 1)) % (4 * m)) as i64;
    if n > 2 * m as i64 {
        n -= 4 * m as i64;
    }
    (std::f64::consts::PI * n as f64 / (2 * m) as f64).cos()
}

/// Pass 1 of the DCT tables' two separable passes (`shaders/dct_rows.comp`,
/// docs/math.md section 5.7): row `row` of face `face` of the three
/// images summed against `cos(pi i (col + 1/2) / M)`.
pub fn dct_row_sums(cube: &Cubemap, face: usize, row: usize, i: usize) -> Triple {
    let m = cube.size;
    let mut s = [[0.0; 3]; 3];
    for col in 0..m {
        let c = dct_cos(i, col, m);
        let w = 1.0 / cube_point_length4(col, row, m);
        let l = cube.texels[cube.index(face, col, row)];
        for ch in 0..3 {
            s[0][ch] += c * l[ch];
            s[1][ch] += c * w * l[ch];
        }
        s[2][0] += c * w;
    }
    s
}

/// Pass 2 (`shaders/dct_cols.comp`): pass 1's sums of frequency `i` on
/// face `face` (`rows[(face * M + row) * M + i]`) summed down the rows
/// against `cos(pi j (row + 1/2) / M)`, scaled to the series' `c_ij`.
pub fn dct_col_sums(rows: &[Triple], m: usize, face: usize, j: usize, i: usize) -> Triple {
    let alpha2 = |n: usize| if n == 0 { 1.0 } else { 2.0 } / m as f64;
    let mut s = [[0.0; 3]; 3];
    for row in 0..m {
        let c = dct_cos(j, row, m);
        let r = &rows[(face * m + row) * m + i];
        for (image, v) in s.iter_mut().enumerate() {
            for ch in 0..3 {
                v[ch] += c * r[image][ch];
            }
        }
    }
    s.map(|v| v.map(|x| x * alpha2(i) * alpha2(j)))
}

/// The three images' tables as [`all_images`] gives them, from the two
/// passes' tables of the radiance, the folded image and the weight
/// (`tables[(face * M + j) * M + i]`): the residual's is the folded's
/// minus each face's mean radiance (solid-angle weighted) times the
/// weight's, the DCT being linear.
pub fn from_separable(cube: &Cubemap, tables: &[Triple]) -> [FaceCoefficients; 3] {
    let m = cube.size;
    let means: Vec<[f64; 3]> = (0..6).map(|f| cube.face_mean(f)).collect();
    let image = |n: usize| FaceCoefficients {
        k: m,
        c: tables.iter().map(|t| t[n]).collect(),
    };
    let residual = FaceCoefficients {
        k: m,
        c: tables
            .iter()
            .enumerate()
            .map(|(at, t)| {
                let mean = means[at / (m * m)];
                std::array::from_fn(|ch| t[1][ch] - mean[ch] * t[2][0])
            })
            .collect(),
    };
    [image(0), image(1), residual]
}

/// [`all_images`] by the GPU's route in f64: the twins of its two passes
/// ([`dct_row_sums`], [`dct_col_sums`]), then [`from_separable`].
pub fn all_images_separable(cube: &Cubemap) -> [FaceCoefficients; 3] {
    let m = cube.size;
    let cells = 6 * m * m;
    let rows: Vec<Triple> = (0..cells)
        .map(|r| dct_row_sums(cube, r / (m * m), (r / m) % m, r % m))
        .collect();
    let tables: Vec<Triple> = (0..cells)
        .map(|r| dct_col_sums(&rows, m, r / (m * m), (r / m) % m, r % m))
        .collect();
    from_separable(cube, &tables)
}

/// The leading `k x k` block of every face (`k <= coeffs.k`).
pub fn truncate(coeffs: &FaceCoefficients, k: usize) -> FaceCoefficients {
    let m = coeffs.k;
    assert!(k <= m, "truncation K={k} above the stored {m}");
    let mut c = Vec::with_capacity(6 * k * k);
    for face in 0..6 {
        for j in 0..k {
            for i in 0..k {
                c.push(coeffs.c[(face * m + j) * m + i]);
            }
        }
    }
    FaceCoefficients { k, c }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use std::f64::consts::PI;

    #[test]
    fn the_reduced_cosine_is_the_cosine() {
        for m in [1, 3, 8, 64] {
            for i in 0..m {
                for c in 0..m {
                    let want = (PI * i as f64 * (c as f64 + 0.5) / m as f64).cos();
                    assert!((dct_cos(i, c, m) - want).abs() < 1e-12, "{i} {c} {m}");
                }
            }
        }
    }

    #[test]
    fn the_separable_route_is_rustdcts_transform() {
        // The GPU's route (direct sums, rows then columns, the residual
        // from the folded and weight tables) against rustdct's transform
        // of each image (independent: its own algorithm, the residual
        // formed texel by texel): to f64 rounding.
        let m = 8;
        let mut rng = Rng::new(7);
        let texels = (0..6 * m * m)
            .map(|_| [rng.uniform(), 3.0 * rng.uniform(), rng.uniform()])
            .collect();
        let cube = Cubemap::from_texels(m, texels);
        let want = all_images(&cube);
        let got = all_images_separable(&cube);
        for (w, g) in want.iter().zip(&got) {
            let worst =
                w.c.iter()
                    .zip(&g.c)
                    .flat_map(|(a, b)| (0..3).map(move |ch| (a[ch] - b[ch]).abs()))
                    .fold(0.0, f64::max);
            assert!(worst < 1e-13, "{worst}");
        }
    }

    #[test]
    fn cosine_series_passes_through_the_texels() {
        // Our use of rustdct (normalisation, axis order) against the
        // definition: with K = M the series reproduces every texel.
        let m = 6;
        let mut rng = Rng::new(1);
        let texels = (0..6 * m * m)
            .map(|_| [rng.uniform(), rng.uniform(), rng.uniform()])
            .collect();
        let cube = Cubemap::from_texels(m, texels);
        let c = dct_coefficients(&cube, DctImage::Radiance);
        for face in 0..6 {
            for row in 0..m {
                for col in 0..m {
                    let (x, y) = ((col as f64 + 0.5) / m as f64, (row as f64 + 0.5) / m as f64);
                    for ch in 0..3 {
                        let mut f = 0.0;
                        for j in 0..m {
                            for i in 0..m {
                                f += c.c[(face * m + j) * m + i][ch]
                                    * (PI * i as f64 * x).cos()
                                    * (PI * j as f64 * y).cos();
                            }
                        }
                        let want = cube.texels[cube.index(face, col, row)][ch];
                        assert!((f - want).abs() < 1e-13, "{f} vs {want}");
                    }
                }
            }
        }
    }
}
