//! SH projection of a cubemap (the data behind `env-sh:L`).
//!
//! `L_lm = sum_t L_t integral_texel Y_lm dw`, each texel integral by 2 x 2
//! Gauss points on the face plane with the Jacobian `|q|^-3`. The map's
//! solid-angle mean `Lbar` is projected exactly (it only feeds `L_00 =
//! Lbar sqrt(4 pi)`) and the quadrature sees `L_t - Lbar` only, so a
//! constant environment has exactly one non-zero coefficient at any order.
//!
//! The GPU's projection (`crate::render::env_compute`) is the plain
//! quadrature `sum_t L_t sum_gauss w Y_lm` without that split, by face rows
//! ([`sh_project_row`], then [`sh_reduce`]): the twins of its two passes.

use super::cubemap::{Cubemap, face_point, texel_edge};
use crate::shading::env_sh::{SH_MAX_ORDER, sh_basis, sh_count, sh_norm, sh_polynomials};
use std::f64::consts::PI;

/// The solid-angle-weighted mean radiance of the whole map.
pub fn map_mean(cube: &Cubemap) -> [f64; 3] {
    let mut s = [0.0; 3];
    for (l, w) in cube.texels.iter().zip(&cube.solid_angle) {
        for ch in 0..3 {
            s[ch] += l[ch] * w;
        }
    }
    s.map(|x| x / (4.0 * PI))
}

/// RGB SH coefficients up to [`SH_MAX_ORDER`], index `l^2 + l + m`.
pub fn sh_project(cube: &Cubemap) -> Vec<[f64; 3]> {
    let m = cube.size;
    let count = sh_count(SH_MAX_ORDER);
    let mean = map_mean(cube);
    let mut out = vec![[0.0; 3]; count];
    let h = 1.0 / m as f64; // half a texel in face-plane units
    let g = h / 3f64.sqrt();
    for face in 0..6 {
        for row in 0..m {
            let tc = texel_edge(row, m) + h;
            for col in 0..m {
                let sc = texel_edge(col, m) + h;
                let l = cube.texels[cube.index(face, col, row)];
                let r = [l[0] - mean[0], l[1] - mean[1], l[2] - mean[2]];
                if r == [0.0; 3] {
                    continue;
                }
                for (ds, dt) in [(-g, -g), (g, -g), (-g, g), (g, g)] {
                    let q = face_point(face, sc + ds, tc + dt);
                    let w = h * h * q.length_squared().powf(-1.5);
                    let y = sh_basis(SH_MAX_ORDER, q.normalize());
                    for (o, yi) in out.iter_mut().zip(&y) {
                        for ch in 0..3 {
                            o[ch] += w * r[ch] * yi;
                        }
                    }
                }
            }
        }
    }
    for ch in 0..3 {
        out[0][ch] += mean[ch] * (4.0 * PI).sqrt();
    }
    out
}

/// The GPU's projection order, `shaders/layout.txt`'s `SH_PROJECT_ORDER`.
const _: () = assert!(crate::layout::SH_PROJECT_ORDER as usize == SH_MAX_ORDER);

/// Row `row` of face `face`'s part of the plain quadrature: `sum_col L_t
/// sum_gauss w P_lm(q)`, the polynomial parts ([`sh_polynomials`]) to
/// [`SH_MAX_ORDER`], the points and weights of [`sh_project`]. Twin of
/// `sh_project_row` in `shaders/sh_project.comp`.
pub fn sh_project_row(cube: &Cubemap, face: usize, row: usize) -> Vec<[f64; 3]> {
    let m = cube.size;
    let mut out = vec![[0.0; 3]; sh_count(SH_MAX_ORDER)];
    let h = 1.0 / m as f64;
    let g = h / 3f64.sqrt();
    let tc = texel_edge(row, m) + h;
    for col in 0..m {
        let sc = texel_edge(col, m) + h;
        let l = cube.texels[cube.index(face, col, row)];
        for (ds, dt) in [(-g, -g), (g, -g), (-g, g), (g, g)] {
            let q = face_point(face, sc + ds, tc + dt);
            let w = h * h * q.length_squared().powf(-1.5);
            let p = sh_polynomials(SH_MAX_ORDER, q.normalize());
            for (o, pi) in out.iter_mut().zip(&p) {
                for ch in 0..3 {
                    o[ch] += w * l[ch] * pi;
                }
            }
        }
    }
    out
}

/// The coefficients from every row's sums ([`sh_project_row`], face-major):
/// each summed over the rows in order and times [`sh_norm`]. Twin of
/// `sh_reduce` in `shaders/sh_reduce.comp`.
pub fn sh_reduce(rows: &[Vec<[f64; 3]>]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; sh_count(SH_MAX_ORDER)];
    for l in 0..=SH_MAX_ORDER {
        for m in -(l as i64)..=l as i64 {
            let i = ((l * l + l) as i64 + m) as usize;
            let mut s = [0.0; 3];
            for r in rows {
                for ch in 0..3 {
                    s[ch] += r[i][ch];
                }
            }
            out[i] = s.map(|x| x * sh_norm(l, m));
        }
    }
    out
}
