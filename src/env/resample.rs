//! The cube from an equirect by gathering (docs/math.md section 7.1): the
//! route of `shaders/cube_from_equirect.comp`, which makes a new map's
//! cube on the GPU, and its f64 twins here (same names). Each cube texel
//! is the mean of the equirect's piecewise-constant function (Mitsuba's
//! frame, as [`super::source`]) over `n x n` sub-cells of its face-plane
//! square, weighted by each centre's Jacobian `|q|^-3`; a sub-cell's value
//! is the exact mean of the source over its box in `(phi, theta)` (solid
//! angle `dphi dz`, `z = cos theta`), the box spanned by its corners. A box is larger
//! than its sub-cell by the cell's shear, so flux moves by up to a
//! sub-cell, half a source texel ([`gather_side`]); unlike
//! [`super::source::flux_exact_cube`], which the tests hold it to.

use crate::env::load::HdrImage;
use crate::geometry::cube::{Cubemap, face_point, texel_edge};
use glam::DVec3;
use std::f64::consts::PI;

/// Sub-cells a side per source texel's width at a face's centre.
pub const SUBCELLS_PER_SOURCE: f64 = 2.0;
/// The most sub-cells a side a cube texel takes (a 2:1 map up to 32 times
/// wider than the cube's face, what lavapipe gathers, takes at most 21).
pub const MAX_GATHER_SIDE: usize = 24;

/// Sub-cells a side for an `w x h` equirect gathered into faces of `m`:
/// the face-centre texel's angular width `2/m` over the source texel's
/// (the smaller of `2 pi/w` and `pi/h`), times [`SUBCELLS_PER_SOURCE`],
/// within `1..=MAX_GATHER_SIDE`.
pub fn gather_side(w: usize, h: usize, m: usize) -> usize {
    let source = (2.0 * PI / w as f64).min(PI / h as f64);
    let want = (SUBCELLS_PER_SOURCE * (2.0 / m as f64) / source).ceil();
    (want as usize).clamp(1, MAX_GATHER_SIDE)
}

/// `(phi, theta)` of a direction (Mitsuba's equirect frame): `phi =
/// atan2(d.x, -d.z)` in `[0, 2 pi)`, `theta = atan2(|d.xz|, d.y)` (not
/// `acos`, which loses the angle near the poles in f32).
pub fn phi_theta(q: DVec3) -> (f64, f64) {
    let phi = q.x.atan2(-q.z);
    let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
    (phi, (q.x * q.x + q.z * q.z).sqrt().atan2(q.y))
}

/// `cos a - cos b` as `2 sin((a + b)/2) sin((b - a)/2)`: the `z` extent of
/// `theta in [a, b]`, without the cancellation near the poles.
pub fn cos_difference(a: f64, b: f64) -> f64 {
    2.0 * (0.5 * (a + b)).sin() * (0.5 * (b - a)).sin()
}

/// The mean of `img` over the box `[p0, p1] x [th0, th1]` of `(phi,
/// theta)` (`p1 - p0 <= 2 pi`, `p0` in `[0, 2 pi)`; columns wrap), each
/// source texel weighted by its overlap's solid angle `dphi dz` (twin of
/// `equirect_box_mean`).
pub fn equirect_box_mean(img: &HdrImage, (p0, p1): (f64, f64), (th0, th1): (f64, f64)) -> [f64; 3] {
    let (w, h) = (img.width, img.height);
    let (dphi, dth) = (2.0 * PI / w as f64, PI / h as f64);
    let (x0, x1) = (
        (p0 / dphi).floor() as i64,
        ((p1 / dphi).ceil() as i64).max(1),
    );
    let (mut acc, mut area) = ([0.0f64; 3], 0.0);
    let mut y = ((th0 / dth) as usize).min(h - 1).saturating_sub(1);
    while y < h && y as f64 * dth <= th1 {
        let (lo, hi) = ((y as f64 * dth).max(th0), ((y + 1) as f64 * dth).min(th1));
        if hi > lo {
            let oz = cos_difference(lo, hi);
            for x in x0..x1 {
                let (c0, c1) = (x as f64 * dphi, (x + 1) as f64 * dphi);
                let op = c1.min(p1) - c0.max(p0);
                if op <= 0.0 {
                    continue;
                }
                let l = img.texels[y * w + x.rem_euclid(w as i64) as usize];
                let a = op * oz;
                for c in 0..3 {
                    acc[c] += a * l[c] as f64;
                }
                area += a;
            }
        }
        y += 1;
    }
    if area > 0.0 {
        acc.map(|x| x / area)
    } else {
        // A box of no area: the texel at its centre.
        let yr = ((0.5 * (th0 + th1) / dth) as usize).min(h - 1);
        let xr = ((0.5 * (p0 + p1) / dphi) as usize).min(2 * w - 1) % w;
        img.texels[yr * w + xr].map(f64::from)
    }
}

/// The `(phi, theta)` box of the sub-cell `[s0, s0 + e] x [t0, t0 + e]` of
/// `face`: its corners' extent in `theta` and, unwrapped about its
/// centre's `phi`, in `phi`; every `phi`, and `theta` up to the pole,
/// where the sub-cell holds one (twin of `subcell_box`).
pub fn subcell_box(face: usize, s0: f64, t0: f64, e: f64) -> ((f64, f64), (f64, f64)) {
    let (pc, _) = phi_theta(face_point(face, s0 + 0.5 * e, t0 + 0.5 * e));
    let (mut p0, mut p1, mut th0, mut th1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (a, b) in [(0.0, 0.0), (e, 0.0), (0.0, e), (e, e)] {
        let (p, th) = phi_theta(face_point(face, s0 + a, t0 + b));
        let mut dp = p - pc;
        if dp > PI {
            dp -= 2.0 * PI;
        } else if dp < -PI {
            dp += 2.0 * PI;
        }
        p0 = p0.min(pc + dp);
        p1 = p1.max(pc + dp);
        th0 = th0.min(th);
        th1 = th1.max(th);
    }
    let pole = (face == 2 || face == 3) && s0 <= 0.0 && s0 + e >= 0.0 && t0 <= 0.0 && t0 + e >= 0.0;
    if pole {
        return (
            (0.0, 2.0 * PI),
            if face == 2 { (0.0, th1) } else { (th0, PI) },
        );
    }
    if p0 < 0.0 {
        (p0, p1) = (p0 + 2.0 * PI, p1 + 2.0 * PI);
    }
    ((p0, p1), (th0, th1))
}

/// Cube texel `i` of faces of `m`, gathered from `img` by `n x n`
/// sub-cells, each the mean over its `(phi, z)` box weighted by its
/// centre's Jacobian (twin of `cube_from_equirect_texel` in
/// `shaders/cube_from_equirect.comp`).
pub fn cube_from_equirect_texel(img: &HdrImage, m: usize, i: usize, n: usize) -> [f64; 3] {
    let (face, rest) = (i / (m * m), i % (m * m));
    let (row, col) = (rest / m, rest % m);
    let (s0, t0) = (texel_edge(col, m), texel_edge(row, m));
    let step = 2.0 / (m * n) as f64;
    let (mut acc, mut total) = ([0.0f64; 3], 0.0);
    for b in 0..n {
        for a in 0..n {
            let (s, t) = (s0 + a as f64 * step, t0 + b as f64 * step);
            let q = face_point(face, s + 0.5 * step, t + 0.5 * step);
            let r2 = q.length_squared();
            let w = 1.0 / (r2 * r2.sqrt());
            let (ps, ths) = subcell_box(face, s, t, step);
            let l = equirect_box_mean(img, ps, ths);
            for c in 0..3 {
                acc[c] += w * l[c];
            }
            total += w;
        }
    }
    acc.map(|x| x / total)
}

/// The whole cube by [`cube_from_equirect_texel`] at [`gather_side`].
pub fn gathered_cube(img: &HdrImage, m: usize) -> Cubemap {
    let n = gather_side(img.width, img.height, m);
    let texels =
        crate::parallel::parallel_map(6 * m * m, |i| cube_from_equirect_texel(img, m, i, n));
    Cubemap::from_texels(m, texels)
}
