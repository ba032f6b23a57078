//! The user's equirect itself, as a piecewise-constant function on the
//! sphere (Mitsuba convention: texel `(x, y)` covers `phi in [2 pi x/W,
//! 2 pi (x+1)/W]`, `theta in [pi y/H, pi (y+1)/H]`, `phi = atan2(d.x, -d.z)`,
//! `d.y = cos theta`), and the two things built on it (docs/math.md
//! section 7): the flux-exact cubemap, and `env-reference-source`, the
//! irradiance integrated over the source texels themselves.
//!
//! In `(phi, z = cos theta)` the solid angle is `dphi dz`, so a source
//! texel is a rectangle of area `Delta phi Delta z` and equal-area
//! subdivision is plain bisection in `phi` and `z`.

use super::cubemap::{Cubemap, texel_of};
use super::load::HdrImage;
use glam::DVec3;
use std::f64::consts::PI;

/// Fewest bisection levels for a source texel that straddles cube texels
/// (more where cube texels are not much larger than source texels: the
/// finest cells are kept below 1/64 of a cube texel). A finest cell one
/// border crosses is cut along it as a straight line ([`straight_cut`]);
/// one with a cube texel corner inside, by its quarter centres. Measured on
/// a constant map (tests/env_source.rs): each cube texel within 1.3e-4 of
/// the constant (1024 x 512 into 64^2; 5e-3 with quarter centres alone).
/// The total flux is exact to rounding.
pub const FLUX_LEVELS: u32 = 5;

/// The bands of source rows [`flux_exact_cube`] deposits apart (on as many
/// cores as there are, up to this) and sums in order.
const FLUX_BANDS: usize = 8;

/// The direction at `(phi, z)`.
fn direction(phi: f64, z: f64) -> DVec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(r * phi.sin(), z, -r * phi.cos())
}

/// The flux-exact cubemap of an equirect: every source texel's flux (its
/// radiance times its solid angle) goes to the cube texels its footprint
/// covers, in proportion to the area of each part (bisected from
/// [`FLUX_LEVELS`] levels where a cube texel border crosses it); each cube
/// texel's value is the flux it received over its exact solid angle. The
/// total flux is the source's to rounding, and no flux moves farther than
/// the source texel it came from.
pub fn flux_exact_cube(img: &HdrImage, m: usize) -> Cubemap {
    let (w, h) = (img.width, img.height);
    let dphi = 2.0 * PI / w as f64;
    // Source texel size over a cube texel's narrowest (at a face corner,
    // about 0.6 of the face-centre width 2/m).
    let ratio = dphi.max(PI / h as f64) / (0.6 * 2.0 / m as f64);
    let levels = ((64.0 * ratio).log2().ceil().max(0.0) as u32).clamp(FLUX_LEVELS, 10);
    // The rows in FLUX_BANDS bands, each deposited into its own flux array
    // on the machine's cores, then summed in band order: the same result
    // on any number of cores.
    let band_rows = h.div_ceil(FLUX_BANDS).max(1);
    let deposit_rows = |rows: std::ops::Range<usize>| {
        let mut flux = vec![[0.0f64; 3]; 6 * m * m];
        for y in rows {
            let (z0, z1) = (
                (PI * (y + 1) as f64 / h as f64).cos(),
                (PI * y as f64 / h as f64).cos(),
            );
            for x in 0..w {
                let l = img.at(x, y);
                if l == [0.0; 3] {
                    continue;
                }
                let phi0 = dphi * x as f64;
                let area = dphi * (z1 - z0);
                let f = l.map(|c| c as f64 * area);
                deposit(m, &mut flux, (phi0, phi0 + dphi), (z0, z1), f, levels);
            }
        }
        flux
    };
    let bands: Vec<std::ops::Range<usize>> = (0..h)
        .step_by(band_rows)
        .map(|y| y..(y + band_rows).min(h))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, bands.len().max(1));
    let mut per_band: Vec<Option<Vec<[f64; 3]>>> = vec![None; bands.len()];
    std::thread::scope(|scope| {
        let slots: Vec<_> = per_band.chunks_mut(bands.len().div_ceil(threads)).collect();
        let mut start = 0;
        for slot in slots {
            let mine = &bands[start..start + slot.len()];
            start += slot.len();
            let deposit_rows = &deposit_rows;
            scope.spawn(move || {
                for (out, rows) in slot.iter_mut().zip(mine) {
                    *out = Some(deposit_rows(rows.clone()));
                }
            });
        }
    });
    let mut flux = vec![[0.0f64; 3]; 6 * m * m];
    for band in per_band.into_iter().flatten() {
        for (acc, f) in flux.iter_mut().zip(&band) {
            for c in 0..3 {
                acc[c] += f[c];
            }
        }
    }
    let base = Cubemap::from_texels(m, vec![[0.0; 3]; 6 * m * m]);
    let texels = flux
        .iter()
        .zip(&base.solid_angle)
        .map(|(f, &sa)| f.map(|c| c / sa))
        .collect();
    Cubemap::from_texels(m, texels)
}

/// Adds `f`, the flux of the cell `phi x z`, to the cube texels it covers.
fn deposit(
    m: usize,
    flux: &mut [[f64; 3]],
    (p0, p1): (f64, f64),
    (z0, z1): (f64, f64),
    f: [f64; 3],
    levels: u32,
) {
    let at = |p: f64, z: f64| texel_of(m, direction(p, z));
    let pm = 0.5 * (p0 + p1);
    let known = [
        at(p0, z0),
        at(p1, z0),
        at(p0, z1),
        at(p1, z1),
        at(pm, z0),
        at(pm, z1),
    ];
    deposit_cell(m, flux, (p0, p1), (z0, z1), f, levels, known);
}

/// [`deposit`] with the cube texels of the cell's corners and of its
/// sides' midpoints in `phi` already known (`[(p0, z0), (p1, z0), (p0,
/// z1), (p1, z1), (pm, z0), (pm, z1)]`): a parent's points are its
/// children's, so each split evaluates 8 new points, not 24. The points and
/// the order flux is added in are those of a cell-by-cell test.
fn deposit_cell(
    m: usize,
    flux: &mut [[f64; 3]],
    (p0, p1): (f64, f64),
    (z0, z1): (f64, f64),
    f: [f64; 3],
    levels: u32,
    known: [usize; 6],
) {
    let at = |p: f64, z: f64| texel_of(m, direction(p, z));
    let (pm, zm) = (0.5 * (p0 + p1), 0.5 * (z0 + z1));
    let centre = at(pm, zm);
    // Inside one cube texel if its corners and side midpoints are (denser
    // tests, a 16-point ring and a 5 x 5 grid, changed no texel of the
    // tests' maps).
    if known.iter().all(|&t| t == centre) {
        for c in 0..3 {
            flux[centre][c] += f[c];
        }
        return;
    }
    if levels == 0 {
        let at = |a: f64, b: f64| texel_of(m, direction(p0 + (p1 - p0) * a, z0 + (z1 - z0) * b));
        if let Some((ta, tb, frac_a)) = straight_cut(&at) {
            for c in 0..3 {
                flux[ta][c] += frac_a * f[c];
                flux[tb][c] += (1.0 - frac_a) * f[c];
            }
            return;
        }
        for (a, b) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
            let t = at(a, b);
            for c in 0..3 {
                flux[t][c] += 0.25 * f[c];
            }
        }
        return;
    }
    let [c00, c10, c01, c11, m0, m1] = known;
    let (left, right) = (at(p0, zm), at(p1, zm));
    let (q0, q1) = (0.5 * (p0 + pm), 0.5 * (pm + p1));
    let (q00, q0m, q01) = (at(q0, z0), at(q0, zm), at(q0, z1));
    let (q10, q1m, q11) = (at(q1, z0), at(q1, zm), at(q1, z1));
    let q = f.map(|c| 0.25 * c);
    let children = [
        ((p0, pm), (z0, zm), [c00, m0, left, centre, q00, q0m]),
        ((p0, pm), (zm, z1), [left, centre, c01, m1, q0m, q01]),
        ((pm, p1), (z0, zm), [m0, c10, centre, right, q10, q1m]),
        ((pm, p1), (zm, z1), [centre, right, m1, c11, q1m, q11]),
    ];
    for (ps, zs, k) in children {
        deposit_cell(m, flux, ps, zs, q, levels - 1, k);
    }
}

/// A finest cell (the unit square in its own `(phi, z)` coordinates, `at`
/// its cube texel at a point) that one border crosses as a straight line:
/// its two cube texels and the area fraction of the first (that of corner
/// `(0, 0)`), from the border's crossings of the sides, found by bisection.
/// `None` if the corners are not in exactly two texels or the sides are not
/// crossed exactly twice (a cube texel corner inside, a curved border).
fn straight_cut(at: &dyn Fn(f64, f64) -> usize) -> Option<(usize, usize, f64)> {
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let ids = corners.map(|(a, b)| at(a, b));
    let ta = ids[0];
    let tb = *ids.iter().find(|&&t| t != ta)?;
    if ids.iter().any(|&t| t != ta && t != tb) {
        return None;
    }
    // Walk the square's boundary, keeping the part in ta.
    let mut poly: Vec<(f64, f64)> = Vec::with_capacity(6);
    let mut crossings = 0;
    for k in 0..4 {
        let (pa, pb) = (corners[k], corners[(k + 1) % 4]);
        if ids[k] == ta {
            poly.push(pa);
        }
        if ids[k] != ids[(k + 1) % 4] {
            crossings += 1;
            // Bisect for the border between pa (in ids[k]) and pb, to 1/256
            // of the side (8 steps; 24 gave the constant map's worst texel
            // 1.2e-4 against 1.3e-4, at 2.3x the time).
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..8 {
                let mid = 0.5 * (lo + hi);
                let q = (pa.0 + (pb.0 - pa.0) * mid, pa.1 + (pb.1 - pa.1) * mid);
                if at(q.0, q.1) == ids[k] {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let t = 0.5 * (lo + hi);
            poly.push((pa.0 + (pb.0 - pa.0) * t, pa.1 + (pb.1 - pa.1) * t));
        }
    }
    if crossings != 2 {
        return None;
    }
    let area: f64 = (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        * 0.5;
    Some((ta, tb, area.abs().clamp(0.0, 1.0)))
}

/// `integral sqrt(1 - z^2) dz` from 0 to `z`.
fn semicircle(z: f64) -> f64 {
    0.5 * (z * (1.0 - z * z).max(0.0).sqrt() + z.clamp(-1.0, 1.0).asin())
}

/// `integral_{z0}^{z1} max(0, a z + b sqrt(1 - z^2)) dz`, exactly. In
/// `z = cos theta` the integrand is `rho cos(theta - beta)`, which changes
/// sign at most once on `theta in [0, pi]`: at `z_r = -sign(a) b / rho`,
/// positive above it for `a > 0` (the integrand is `a` at `z = 1`), below
/// it for `a < 0`.
fn clipped_z_integral(a: f64, b: f64, z0: f64, z1: f64) -> f64 {
    let g = |z: f64| 0.5 * a * z * z + b * semicircle(z);
    if a == 0.0 {
        return if b > 0.0 { g(z1) - g(z0) } else { 0.0 };
    }
    let zr = -a.signum() * b / a.hypot(b);
    let (lo, hi) = if a > 0.0 {
        (zr.max(z0), z1)
    } else {
        (z0, zr.min(z1))
    };
    if hi > lo { g(hi) - g(lo) } else { 0.0 }
}

/// Gauss-Legendre nodes and weights on `[0, 1]`, 16 points.
fn gauss16() -> ([f64; 16], [f64; 16]) {
    const X: [f64; 8] = [
        0.095_012_509_837_637_44,
        0.281_603_550_779_258_9,
        0.458_016_777_657_227_4,
        0.617_876_244_402_643_7,
        0.755_404_408_355_003,
        0.865_631_202_387_831_8,
        0.944_575_023_073_232_6,
        0.989_400_934_991_649_9,
    ];
    const W: [f64; 8] = [
        0.189_450_610_455_068_5,
        0.182_603_415_044_923_6,
        0.169_156_519_395_002_5,
        0.149_595_988_816_576_7,
        0.124_628_971_255_533_9,
        0.095_158_511_682_492_78,
        0.062_253_523_938_647_89,
        0.027_152_459_411_754_09,
    ];
    let mut x = [0.0; 16];
    let mut w = [0.0; 16];
    for i in 0..8 {
        x[i] = 0.5 - 0.5 * X[i];
        x[15 - i] = 0.5 + 0.5 * X[i];
        w[i] = 0.5 * W[i];
        w[15 - i] = 0.5 * W[i];
    }
    (x, w)
}

/// `integral_texel max(0, n.w) dw` of the source texel `phi x z`: in closed
/// form where it lies wholly above the horizon, else the exact clipped
/// `z`-integral, integrated in `phi` by 16-point Gauss-Legendre (the
/// `z`-integral is smooth in `phi` but where the horizon leaves the texel).
fn texel_cosine(n: DVec3, (p0, p1): (f64, f64), (z0, z1): (f64, f64), cut: bool) -> f64 {
    if !cut {
        // n.w = n_y z + sqrt(1 - z^2) (n_x sin phi - n_z cos phi).
        let s = semicircle(z1) - semicircle(z0);
        let y = n.y * (p1 - p0) * 0.5 * (z1 * z1 - z0 * z0);
        let x = n.x * s * (p0.cos() - p1.cos());
        let zc = -n.z * s * (p1.sin() - p0.sin());
        return (x + y + zc).max(0.0);
    }
    let (xs, ws) = gauss16();
    let mut sum = 0.0;
    for (x, w) in xs.iter().zip(ws) {
        let phi = p0 + (p1 - p0) * x;
        let b = n.x * phi.sin() - n.z * phi.cos();
        sum += w * clipped_z_integral(n.y, b, z0, z1);
    }
    sum * (p1 - p0)
}

/// Row `y` of an `h`-row equirect whose texels are `dphi` wide: its `z`
/// range, its centre's polar angle and its texels' angular half-diagonal.
struct Row {
    z0: f64,
    z1: f64,
    tm: f64,
    half: f64,
}

fn row(y: usize, h: usize, dphi: f64) -> Row {
    let (t0, t1) = (PI * y as f64 / h as f64, PI * (y + 1) as f64 / h as f64);
    let tm = 0.5 * (t0 + t1);
    let widest = dphi * tm.sin().max(t0.sin()).max(t1.sin());
    Row {
        z0: t1.cos(),
        z1: t0.cos(),
        tm,
        half: 0.5 * ((t1 - t0).powi(2) + widest * widest).sqrt(),
    }
}

/// `env-reference-source`: `E(n) = sum_texels L integral max(0, n.w) dw`
/// over the source equirect's own texels, each texel's cosine-weighted
/// solid angle in closed form, the horizon-cut ones by the exact clipped
/// `z`-integral (docs/math.md section 7). `n` unit.
pub fn source_irradiance(img: &HdrImage, n: DVec3) -> [f64; 3] {
    let (w, h) = (img.width, img.height);
    let dphi = 2.0 * PI / w as f64;
    let mut e = [0.0f64; 3];
    for y in 0..h {
        let Row { z0, z1, tm, half } = row(y, h, dphi);
        // A texel is wholly on one side of the horizon when its centre is
        // farther from it than the texel's angular half-diagonal (with a
        // 1.5x margin for the curvature of its sides).
        let margin = (1.5 * half).min(0.5 * PI).sin();
        for x in 0..w {
            let l = img.at(x, y);
            if l == [0.0; 3] {
                continue;
            }
            let p0 = dphi * x as f64;
            let c = direction(p0 + 0.5 * dphi, tm.cos());
            let nc = n.dot(c);
            if nc < -margin {
                continue;
            }
            let k = texel_cosine(n, (p0, p0 + dphi), (z0, z1), nc <= margin);
            for ch in 0..3 {
                e[ch] += l[ch] as f64 * k;
            }
        }
    }
    e
}

/// The `z` interval within `[z0, z1]` where `a z + b sqrt(1 - z^2) >= 0`
/// (one interval: in `z = cos theta` it is `rho cos(theta - beta)`, which
/// changes sign at most once on `[0, pi]`, see [`clipped_z_integral`]), or
/// `None` where it is empty.
fn positive_z(a: f64, b: f64, z0: f64, z1: f64) -> Option<(f64, f64)> {
    let (lo, hi) = if a == 0.0 {
        if b <= 0.0 {
            return None;
        }
        (z0, z1)
    } else {
        let zr = -a.signum() * b / a.hypot(b);
        if a > 0.0 {
            (zr.max(z0), z1)
        } else {
            (z0, zr.min(z1))
        }
    };
    (hi > lo).then_some((lo, hi))
}

/// The azimuths in `(p0, p1)` where the plane `m.w = 0` crosses the
/// latitude circles `z = z0` and `z = z1`: with `q = sqrt(1 - z^2)`,
/// `m.w = m_y z + q (m_x sin phi - m_z cos phi) = m_y z + q h sin(phi - d)`,
/// `h = hypot(m_x, m_z)`, `d = atan2(m_z, m_x)`.
fn plane_crossings(m: DVec3, (p0, p1): (f64, f64), zs: [f64; 2], out: &mut Vec<f64>) {
    let h = m.x.hypot(m.z);
    if h == 0.0 {
        return;
    }
    let d = m.z.atan2(m.x);
    for z in zs {
        let q = (1.0 - z * z).max(0.0).sqrt();
        if q == 0.0 {
            continue;
        }
        let c = -m.y * z / (q * h);
        if c.abs() > 1.0 {
            continue;
        }
        let a = c.asin();
        for phi in [d + a, d + PI - a] {
            // Into the texel's period.
            let k = ((p0 - phi) / (2.0 * PI)).ceil();
            let phi = phi + k * 2.0 * PI;
            if phi > p0 && phi < p1 {
                out.push(phi);
            }
        }
    }
}

/// The largest Gauss-Legendre rule [`source_lobe`] takes per arc and side.
pub const SOURCE_LOBE_MAX_NODES: usize = 64;

/// `env-phong-reference-source`: `S_env(n, R, s) = sum_texels L
/// integral_texel max(0, R.w)^s [n.w >= 0] dw` over the source equirect's
/// own texels (docs/math.md section 14.1). In `(phi, z)` a texel is a
/// rectangle with `dw = dphi dz`; at fixed `phi` each clip keeps one
/// interval of `z` (`positive_z`), so the clipped `z`-range is exact and
/// the integrand smooth on it. The azimuth is split where either clip's
/// plane crosses the texel's latitude circles (`plane_crossings`) and
/// where the two clips' circles meet (`+-n x R`), so that
/// the range's ends are smooth on each arc; the range is integrated in
/// `theta` (`dz = sin theta dtheta`, smooth at the poles); both take
/// Gauss-Legendre with `4 + ceil(2k + 20 rho)` nodes, `k = 2 rho (sqrt s +
/// s tan theta)` as the cube reference's (at most
/// [`SOURCE_LOBE_MAX_NODES`]). Texels beyond the lobe's reach of
/// `REFERENCE_SKIP` (1.5 half-diagonals of margin) or wholly below the
/// horizon are skipped. `n`, `r` unit.
pub fn source_lobe(img: &HdrImage, n: DVec3, r: DVec3, s: u32) -> [f64; 3] {
    use crate::shading::env_phong::{REFERENCE_SKIP, lobe_reach_cos};
    use crate::shading::quadrature::gauss_legendre;
    static RULES: std::sync::OnceLock<Vec<Vec<(f64, f64)>>> = std::sync::OnceLock::new();
    let rules = RULES.get_or_init(|| (0..=SOURCE_LOBE_MAX_NODES).map(gauss_legendre).collect());
    let reach = lobe_reach_cos(s, REFERENCE_SKIP).clamp(-1.0, 1.0).acos();
    let (w, h) = (img.width, img.height);
    let dphi = 2.0 * PI / w as f64;
    let sf = s as f64;
    let mut out = [0.0f64; 3];
    let mut cuts = Vec::new();
    let meet = n.cross(r);
    let meets = if meet.length() > 1e-12 {
        let m = meet.normalize();
        vec![m, -m]
    } else {
        Vec::new()
    };
    for y in 0..h {
        let Row { z0, z1, tm, half } = row(y, h, dphi);
        let margin = 1.5 * half;
        for x in 0..w {
            let l = img.at(x, y);
            if l == [0.0; 3] {
                continue;
            }
            let p0 = dphi * x as f64;
            let p1 = p0 + dphi;
            let c = direction(p0 + 0.5 * dphi, tm.cos());
            let theta = r.dot(c).clamp(-1.0, 1.0).acos();
            if theta - margin > reach || n.dot(c) < -margin.min(0.5 * PI).sin() {
                continue;
            }
            let tan_t = theta.min(0.5 * PI - 1e-9).tan();
            let k = 2.0 * half * (sf.sqrt() + sf * tan_t);
            let q =
                (4.0 + (2.0 * k + 20.0 * half).ceil()).min(SOURCE_LOBE_MAX_NODES as f64) as usize;
            let rule = &rules[q];
            cuts.clear();
            cuts.push(p0);
            plane_crossings(n, (p0, p1), [z0, z1], &mut cuts);
            plane_crossings(r, (p0, p1), [z0, z1], &mut cuts);
            // Where the two clips' circles meet, the range's end passes
            // from one to the other.
            for m in &meets {
                if m.y > z0 && m.y < z1 {
                    let phi = m.x.atan2(-m.z).rem_euclid(2.0 * PI);
                    if phi > p0 && phi < p1 {
                        cuts.push(phi);
                    }
                }
            }
            cuts.push(p1);
            cuts.sort_by(f64::total_cmp);
            let mut sum = 0.0;
            for arc in cuts.windows(2) {
                let (a0, a1) = (arc[0], arc[1]);
                let ha = 0.5 * (a1 - a0);
                for &(u, wu) in rule {
                    let phi = a0 + ha * (u + 1.0);
                    let (sp, cp) = phi.sin_cos();
                    let bn = n.x * sp - n.z * cp;
                    let br = r.x * sp - r.z * cp;
                    let Some((lo, hi)) =
                        positive_z(n.y, bn, z0, z1).and_then(|(a, b)| positive_z(r.y, br, a, b))
                    else {
                        continue;
                    };
                    // In theta (dz = sin theta dtheta): smooth at the poles,
                    // where sqrt(1 - z^2) is not.
                    let (ta, tb) = (hi.clamp(-1.0, 1.0).acos(), lo.clamp(-1.0, 1.0).acos());
                    let ht = 0.5 * (tb - ta);
                    let mut inner = 0.0;
                    for &(v, wv) in rule {
                        let (st, ct) = (ta + ht * (v + 1.0)).sin_cos();
                        let rw = r.y * ct + st * br;
                        inner += wv * rw.max(0.0).powi(s as i32) * st;
                    }
                    sum += wu * ha * inner * ht;
                }
            }
            for ch in 0..3 {
                out[ch] += l[ch] as f64 * sum;
            }
        }
    }
    out
}

/// The source's total flux per channel, `sum L Delta phi Delta z`.
pub fn source_flux(img: &HdrImage) -> [f64; 3] {
    let (w, h) = (img.width, img.height);
    let dphi = 2.0 * PI / w as f64;
    let mut total = [0.0; 3];
    for y in 0..h {
        let dz = (PI * y as f64 / h as f64).cos() - (PI * (y + 1) as f64 / h as f64).cos();
        for x in 0..w {
            let l = img.at(x, y);
            for c in 0..3 {
                total[c] += l[c] as f64 * dphi * dz;
            }
        }
    }
    total
}
