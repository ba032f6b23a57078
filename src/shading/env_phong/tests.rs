//! The glossy environment's f64 functions against independent computations:
//! a white furnace, adaptive quadrature over every texel with both clips as
//! breaklines, Monte Carlo, the mirror limit, and the zonal factors by
//! Gauss-Legendre quadrature.

use super::*;
use crate::geometry::cube::FACE_AXES;
use crate::shading::quadrature::integrate_unit_square;

use crate::geometry::cube::random_test_cube as random_cube;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// A white map with `n = R`: the lobe over the hemisphere, `2 pi/(s+1)`.
#[test]
fn white_furnace_gives_two_pi_over_s_plus_one() {
    let cube = Cubemap::uniform(8, [1.0; 3]);
    let mut rng = Rng::new(3);
    for s in [0, 1, 2, 8, 64, 512, MAX_SHININESS] {
        for _ in 0..3 {
            let n = rng.unit_vector();
            let got = env_phong_reference(n, n, s, &cube)[0];
            let want = 2.0 * PI / (s as f64 + 1.0);
            // The recurrence's running bound sends cancelling texels to
            // quadrature at relative 1e-9; the skip drops 1e-12/(s+1) of 4 pi.
            assert!(rel(got, want) < 1e-8, "s = {s}: {got} vs {want}");
        }
    }
}

/// `S_env` by nested adaptive Gauss-Kronrod over each texel's face-plane
/// square in `dw = dA/|x|^3`, with the horizon `n.x = 0` and the lobe's
/// plane `R.x = 0` as breaklines: no closed form, no clipping code.
fn quadrature(n: DVec3, r: DVec3, s: u32, cube: &Cubemap) -> [f64; 3] {
    let m = cube.size;
    let mut out = [0.0; 3];
    for face in 0..6 {
        let [f, u, v] = FACE_AXES[face];
        for row in 0..m {
            let (t0, t1) = (texel_edge(row, m), texel_edge(row + 1, m));
            for col in 0..m {
                let (s0, s1) = (texel_edge(col, m), texel_edge(col + 1, m));
                let at = |a: f64, b: f64| face_point(face, s0 + (s1 - s0) * a, t0 + (t1 - t0) * b);
                let line = |d: DVec3| {
                    let base = d.dot(f) + s0 * d.dot(u) + t0 * d.dot(v);
                    [base, (s1 - s0) * d.dot(u), (t1 - t0) * d.dot(v)]
                };
                let integrand = |a: f64, b: f64| {
                    let q = at(a, b);
                    let len = q.length();
                    if n.dot(q) < 0.0 {
                        return 0.0;
                    }
                    let c = (r.dot(q) / len).max(0.0);
                    let lobe = if s == 0 {
                        if r.dot(q) >= 0.0 { 1.0 } else { 0.0 }
                    } else {
                        c.powi(s as i32)
                    };
                    lobe / (len * len * len) * (s1 - s0) * (t1 - t0)
                };
                let w = integrate_unit_square(&integrand, &[line(n), line(r)], 1e-11, 1e-15);
                let l = cube.texels[cube.index(face, col, row)];
                for ch in 0..3 {
                    out[ch] += l[ch] * w;
                }
            }
        }
    }
    out
}

/// The reference against quadrature on random maps, normals and mirror
/// directions (R below the horizon too), s from 0 to 40.
#[test]
fn reference_matches_adaptive_quadrature() {
    let cube = random_cube(3, 11);
    let mut rng = Rng::new(5);
    for s in [0, 1, 3, 12, 40] {
        for _ in 0..3 {
            let (n, r) = (rng.unit_vector(), rng.unit_vector());
            let got = env_phong_reference(n, r, s, &cube);
            let want = quadrature(n, r, s, &cube);
            for ch in 0..3 {
                // Quadrature to 1e-11 relative per texel; the closed form to
                // its fallback tolerance.
                assert!(
                    (got[ch] - want[ch]).abs() <= 1e-8 * want[ch].abs() + 1e-12,
                    "s = {s}, n = {n}, r = {r}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

/// One lit texel: the reference is that texel's lobe integral alone,
/// and quadrature agrees.
#[test]
fn one_texel_map_gives_its_texels_lobe_integral() {
    let m = 4;
    let mut texels = vec![[0.0; 3]; 6 * m * m];
    let lit = 2 * m * m + m + 2;
    texels[lit] = [3.0, 1.0, 0.5];
    let cube = Cubemap::from_texels(m, texels);
    let d = cube.texel_direction(lit);
    let n = (d + DVec3::new(0.3, 0.0, 0.2)).normalize();
    for s in [1, 16, 200] {
        let got = env_phong_reference(n, d, s, &cube);
        let want = quadrature(n, d, s, &cube);
        assert!(rel(got[0], want[0]) < 1e-8, "s = {s}: {got:?} vs {want:?}");
        assert!(rel(got[0] / 3.0, got[2] / 0.5) < 1e-14);
    }
}

/// The mirror limit: at `s = 1e4` the lobe (width 0.01 rad) lies inside
/// one texel near a face centre of a 16-sized cube (0.12 rad across), so
/// `(s+1)/(2 pi) S_env` along its centre is its radiance to the lobe's tail
/// (`e^-19`). (At a face corner texels are 3 times smaller and the tail
/// beyond them is 2e-3.)
#[test]
fn shininess_1e4_is_the_mirror_limit() {
    let cube = random_cube(16, 2);
    for i in [8 * 16 + 8, (3 * 16 + 7) * 16 + 8, (5 * 16 + 8) * 16 + 7] {
        let d = cube.texel_direction(i);
        let v = env_phong_reference(d, d, MAX_SHININESS, &cube);
        for ch in 0..3 {
            let mirror = v[ch] * (MAX_SHININESS as f64 + 1.0) / (2.0 * PI);
            assert!(
                rel(mirror, cube.texels[i][ch]) < 1e-6,
                "{mirror} vs {:?}",
                cube.texels[i]
            );
        }
    }
}

/// Monte Carlo is unbiased for the reference: within 5 standard errors.
#[test]
fn monte_carlo_agrees_with_the_reference() {
    let cube = random_cube(8, 4);
    let mut rng = Rng::new(9);
    for s in [0, 4, 64, 2000] {
        let (n, r) = (rng.unit_vector(), rng.unit_vector());
        let r = (r + n).normalize();
        let want = env_phong_reference(n, r, s, &cube);
        let est = env_phong_mc(n, r, s, &cube, 200_000, 17);
        for ch in 0..3 {
            let err = (est[ch].mean - want[ch]).abs();
            assert!(
                err <= 5.0 * est[ch].stderr + 1e-12,
                "s = {s}: {} vs {}",
                est[ch].mean,
                want[ch]
            );
        }
    }
}

/// Blocks of one texel are the texels: the block sum is the reference up
/// to its looser skip where the recurrence is used, and up to the polar
/// rule's error (5e-4 of the lobe's `2 pi/(s+1)` per texel, 4 texels,
/// times the brightest texel, 2) where not.
#[test]
fn blocks_at_the_cube_size_are_the_reference() {
    let cube = random_cube(4, 8);
    let blocks = block_means(&cube, 4).unwrap();
    let mut rng = Rng::new(1);
    for s in [0, 1, 2, 64, 65, 900, 10000] {
        let (n, r) = (rng.unit_vector(), rng.unit_vector());
        let r = (r + n).normalize();
        let a = env_phong_blocks(n, r, s, &blocks, 4);
        let b = env_phong_reference(n, r, s, &cube);
        assert!(
            (a[1] - b[1]).abs() <= 4.0 * 5e-4 * 2.0 * PI / (s as f64 + 1.0) * 2.0,
            "s = {s}: {a:?} {b:?}"
        );
    }
    assert!(block_means(&cube, 3).is_err());
    // Means keep the map's power.
    let b2 = block_means(&cube, 2).unwrap();
    let coarse = Cubemap::from_texels(2, b2);
    let p = |c: &Cubemap| -> f64 {
        (0..c.texels.len())
            .map(|i| c.texels[i][0] * c.solid_angle[i])
            .sum()
    };
    assert!(rel(p(&coarse), p(&cube)) < 1e-13);
}

/// `kappa_l` against Gauss-Legendre on `[0, 1]`, exact for the polynomial
/// `t^s P_l(t)` with enough nodes, and the white map's SH value.
#[test]
fn phong_zonal_factors_match_quadrature() {
    let legendre = |l: usize, t: f64| {
        let (mut p0, mut p1) = (1.0, t);
        if l == 0 {
            return 1.0;
        }
        for k in 2..=l {
            let p2 = ((2 * k - 1) as f64 * t * p1 - (k - 1) as f64 * p0) / k as f64;
            p0 = p1;
            p1 = p2;
        }
        p1
    };
    for s in [0u32, 1, 5, 64, 300] {
        let kappa = phong_zonal(s as f64, 8);
        let nodes = gauss_legendre(((s as usize + 8) / 2 + 2).max(4));
        for (l, k) in kappa.iter().enumerate() {
            let q: f64 = nodes
                .iter()
                .map(|&(x, w)| {
                    let t = 0.5 * (x + 1.0);
                    0.5 * w * t.powi(s as i32) * legendre(l, t)
                })
                .sum();
            assert!(
                (k - 2.0 * PI * q).abs() < 1e-12,
                "s = {s}, l = {l}: {k} vs {}",
                2.0 * PI * q
            );
        }
    }
    let mut sh = vec![[0.0; 3]; sh_count(SH_MAX_ORDER)];
    sh[0] = [(4.0 * PI).sqrt(); 3];
    let v = env_phong_sh(DVec3::Z, 7, &sh, 8)[0];
    assert!(rel(v, 2.0 * PI / 8.0) < 1e-14);
}

#[test]
fn lobe_exponent_rounds_and_clamps() {
    assert_eq!(lobe_exponent(63.6), 64);
    assert_eq!(lobe_exponent(-3.0), 0);
    assert_eq!(lobe_exponent(f64::NAN), 0);
    assert_eq!(lobe_exponent(1e9), MAX_SHININESS);
}

/// The polar rule against the exact closed form on single texels of a
/// random map, wide and narrow lobes, the horizon through the patch too.
#[test]
fn polar_rule_matches_the_closed_form() {
    let mut rng = Rng::new(21);
    let (mut worst, mut worst_fine) = (0.0f64, 0.0f64);
    for _ in 0..400 {
        let m = 4;
        let face = (rng.uniform() * 6.0) as usize % 6;
        let (col, row) = (
            (rng.uniform() * 4.0) as usize % 4,
            (rng.uniform() * 4.0) as usize % 4,
        );
        let c = patch_corners(
            face,
            texel_edge(col, m),
            texel_edge(col + 1, m),
            texel_edge(row, m),
            texel_edge(row + 1, m),
        );
        let centre = (c[0] + c[1] + c[2] + c[3]).normalize();
        // R near the patch, n anywhere above R's horizon-ish.
        let r = (centre + 0.3 * rng.unit_vector()).normalize();
        let n = (r + 0.8 * rng.unit_vector()).normalize();
        let s = [0u32, 1, 4, 16, 65, 100, 1000, 10000][(rng.uniform() * 8.0) as usize % 8];
        let exact = patch_lobe(&c, n, r, s);
        let polar = patch_lobe_polar(&c, n, r, s);
        let fine = patch_lobe_polar_nodes(&c, n, r, s, REFERENCE_POLAR_NODES);
        let scale = 2.0 * PI / (s as f64 + 1.0);
        worst = worst.max((polar - exact).abs() / scale);
        worst_fine = worst_fine.max((fine - exact).abs() / scale);
    }
    // Relative to the whole lobe 2 pi/(s+1). A periodic trapezoid rule
    // without the arcs was 8.3e-3 off at 32 azimuths (the kinks where the
    // clipping edge changes); split there, 16 Gauss nodes an arc measured
    // 2.5e-4 over s = 0..1e4 (1.0e-4 for s > 64; 8 nodes: 1.6e-3; the rest
    // is the lobe's steepness in the azimuth when an edge passes near R).
    assert!(worst < 5e-4, "{worst}");
    // The reference's rule, 64 nodes an arc.
    eprintln!("polar rule: {worst:.2e} at 16 nodes, {worst_fine:.2e} at 64");
    assert!(worst_fine < 1e-6, "{worst_fine}");
}

#[test]
fn reference_gauss_rule_matches_adaptive_quadrature_on_unclipped_patches() {
    // Unclipped texels of 3-, 8- and 64-sized cubes at every shininess the
    // methods see, R within a few lobe widths of the texel, against nested
    // adaptive Gauss-Kronrod on the texel's face-plane square (relative
    // 1e-13): within 1e-11 of the lobe's 2 pi/(s+1) (measured below).
    let mut rng = crate::rng::Rng::new(5);
    let mut worst: f64 = 0.0;
    let mut used = 0;
    for m in [3usize, 8, 64] {
        let cube = Cubemap::uniform(m, [1.0; 3]);
        for s in [0u32, 1, 2, 8, 64, 512, 4096, 10_000] {
            for _ in 0..150 {
                let face = (rng.uniform() * 6.0) as usize % 6;
                let (col, row) = (
                    (rng.uniform() * m as f64) as usize % m,
                    (rng.uniform() * m as f64) as usize % m,
                );
                let c = cube.texel_corners(face, col, row);
                let centre = (c[0] + c[1] + c[2] + c[3]).normalize();
                let spread = (4.0 / (s as f64 + 1.0).sqrt()).min(1.2);
                let t = centre.any_orthonormal_vector();
                let r = (centre + t * spread * rng.range(-1.0, 1.0)).normalize();
                let n = (centre + rng.unit_vector() * 0.5).normalize();
                let Some(q) = reference_gauss_nodes(&c, n, r, s) else {
                    continue;
                };
                used += 1;
                let g = patch_lobe_gauss(&c, r, s, q);
                let (e1, e2) = (c[1] - c[0], c[3] - c[0]);
                let cross = e1.cross(e2);
                let integrand = |a: f64, b: f64| {
                    let p = c[0] + e1 * a + e2 * b;
                    let len = p.length();
                    let cos = (r.dot(p) / len).max(0.0);
                    cos.powi(s as i32) * p.dot(cross).abs() / (len * len * len)
                };
                let want = integrate_unit_square(&integrand, &[], 1e-13, 1e-18);
                let e = (g - want).abs() / (2.0 * PI / (s as f64 + 1.0));
                worst = worst.max(e);
            }
        }
    }
    eprintln!("gauss vs quadrature: {used} patches, worst {worst:.2e} of the lobe");
    assert!(used > 2500, "{used}");
    assert!(worst <= 1e-11, "{worst:e}");
}
