//! The glossy sweep: every GPU glossy environment method on every map and
//! glossy regime, against its f64 twin.

use super::env::{env_normals, map_row};
use super::{StiffRow, overlapped, probe_groups};
use crate::env::Environment;
use crate::render::Renderer;
use crate::render::probe::ProbeMethod;
use crate::render::probe::{ProbeInput, as_shader_sees};
use crate::report::ReportError;
use crate::rng::Rng;
use glam::DVec3;

/// `v` turned by `deg` degrees toward `toward` (a unit vector orthogonal to it).
fn turned(v: DVec3, toward: DVec3, deg: f64) -> DVec3 {
    let t = deg.to_radians();
    (v * t.cos() + toward * t.sin()).normalize()
}

/// One glossy input: normal, mirror direction, shininess and name.
type LobeCase = (DVec3, DVec3, u32, String);

/// The glossy regimes on `env`: the mirror direction near and below the
/// horizon, grazing normals, shininess 0 .. 1e4 (and past the clamp), R on
/// the cube's face axes, edges and corners, R at the map's brightest texel
/// (a one-texel sun's centre and corner), and random inputs.
pub fn lobe_regimes(env: &Environment, random: usize) -> Vec<(String, Vec<LobeCase>)> {
    let mut out = Vec::new();
    let sweep = [1u32, 64, 10_000];
    let n0 = DVec3::new(0.3, 0.8, -0.52).normalize();
    let side = n0.any_orthonormal_vector();
    let mut near = Vec::new();
    let mut below = Vec::new();
    for &s in &sweep {
        for deg in [80.0, 89.0, 89.9, 89.99, 90.0] {
            near.push((
                n0,
                turned(n0, side, deg),
                s,
                format!("R {deg} deg from n, s = {s}"),
            ));
        }
        for deg in [90.01, 91.0, 100.0, 135.0, 180.0] {
            below.push((
                n0,
                turned(n0, side, deg),
                s,
                format!("R {deg} deg from n, s = {s}"),
            ));
        }
    }
    out.push(("R near the horizon".to_string(), near));
    out.push(("R below the horizon".to_string(), below));
    // A view 89 .. 90 deg from n: R the view mirrored about n.
    let mut grazing = Vec::new();
    for &s in &sweep {
        for deg in [89.0, 89.9, 89.99, 89.999] {
            let v = turned(n0, side, deg);
            let r = 2.0 * n0.dot(v) * n0 - v;
            grazing.push((
                n0,
                r.normalize(),
                s,
                format!("view {deg} deg from n, s = {s}"),
            ));
        }
    }
    out.push(("grazing normal".to_string(), grazing));
    let r0 = turned(n0, side, 30.0);
    let shininess: Vec<LobeCase> = [0u32, 1, 2, 8, 64, 512, 4096, 10_000, 20_000]
        .iter()
        .flat_map(|&s| {
            [
                (n0, n0, s, format!("R = n, s = {s}")),
                (n0, r0, s, format!("R 30 deg from n, s = {s}")),
            ]
        })
        .collect();
    out.push(("shininess 0 .. 1e4".to_string(), shininess));
    for (regime, dirs) in env_normals(0).into_iter().take(3) {
        let cases = dirs
            .iter()
            .flat_map(|&r| {
                let n = turned(r, r.any_orthonormal_vector(), 20.0);
                sweep.map(|s| (n, r, s, format!("R = {r:.3}, s = {s}")))
            })
            .collect();
        out.push((regime.replace("normals", "R"), cases));
    }
    // The brightest texel: R at its centre and at one corner.
    let cube = &env.cube;
    let brightest = (0..cube.texels.len())
        .max_by(|&a, &b| {
            let l = |i: usize| cube.texels[i].iter().sum::<f64>();
            l(a).total_cmp(&l(b))
        })
        .unwrap_or(0);
    let m = cube.size;
    let (face, rest) = (brightest / (m * m), brightest % (m * m));
    let corner = cube.texel_corners(face, rest % m, rest / m)[0].normalize();
    let centre = cube.texel_direction(brightest);
    let sun = [centre, corner]
        .iter()
        .zip(["centre", "corner"])
        .flat_map(|(&r, at)| {
            let n = turned(r, r.any_orthonormal_vector(), 40.0);
            [8u32, 64, 512, 10_000].map(|s| (n, r, s, format!("R at its {at}, s = {s}")))
        })
        .collect();
    out.push(("R at the brightest texel".to_string(), sun));
    let mut rng = Rng::new(29);
    let random = (0..random)
        .map(|i| {
            let n = rng.unit_vector();
            let mut r = rng.unit_vector();
            if r.dot(n) < 0.0 {
                r = -r;
            }
            // One of a few exponents, so that the peaks are few.
            let s = [1u32, 4, 16, 64, 256, 1024, 4096, 10_000][(rng.uniform() * 8.0) as usize % 8];
            (n, r, s, format!("random {i}, s = {s}"))
        })
        .collect();
    out.push(("random n, R above it, s 1 .. 1e4 by 4x".to_string(), random));
    out
}

/// Every GPU glossy method on every map of `maps` ([`env_maps`](super::env_maps)) and
/// glossy regime, against its f64 twin (`peak`: the twin's largest value
/// with `R = n` on the 26 cube directions at the case's shininess).
pub fn lobe_rows(
    renderer: &mut Renderer,
    maps: &[Environment],
    random: usize,
) -> Result<Vec<StiffRow>, ReportError> {
    use crate::shading::env_phong::lobe_exponent;
    let mut rows = Vec::new();
    let dirs: Vec<DVec3> = env_normals(0)
        .into_iter()
        .take(3)
        .flat_map(|(_, v)| v)
        .collect();
    for env in maps {
        let regimes = lobe_regimes(env, random);
        let mut exponents: Vec<u32> = regimes
            .iter()
            .flat_map(|(_, c)| c.iter().map(|x| lobe_exponent(x.2 as f64)))
            .collect();
        exponents.sort_unstable();
        exponents.dedup();
        let seen: Vec<Vec<(DVec3, DVec3, u32)>> = regimes
            .iter()
            .map(|(_, cases)| {
                cases
                    .iter()
                    .map(|(n, r, s, _)| (as_shader_sees(*n), as_shader_sees(*r), *s))
                    .collect()
            })
            .collect();
        let inputs: Vec<Vec<ProbeInput>> = seen
            .iter()
            .map(|v| {
                v.iter()
                    .map(|&(n, r, s)| ProbeInput {
                        p: DVec3::ZERO,
                        n,
                        r,
                        shininess: s as f64,
                        light: None,
                    })
                    .collect()
            })
            .collect();
        let methods = crate::technique::env_phong::stiff_methods();
        // Prepared here, once: the shader's data and the twin's are the
        // same derived tables.
        let prepared = methods
            .iter()
            .map(|&m| env.prepare_lobe(m))
            .collect::<Result<Vec<_>, _>>()?;
        // Per method: the shader's values, and meanwhile the twins on the
        // other cores (blocks:16 is 1536 exact blocks a value): the peak
        // per exponent and direction, then each regime's values.
        let per_method = overlapped(
            methods.len(),
            |i| {
                probe_groups(
                    renderer,
                    ProbeMethod::EnvPhong {
                        method: methods[i],
                        env,
                    },
                    &inputs,
                )
            },
            |i| lobe_twins(&prepared[i], &exponents, &dirs, &seen),
        )?;
        for (method, (outs, (peak_of, wants))) in methods.iter().zip(per_method) {
            let is_mc = method.is_monte_carlo();
            let peak = |e: u32| {
                let i = exponents.binary_search(&e).unwrap_or(0) * dirs.len();
                peak_of[i..i + dirs.len()]
                    .iter()
                    .map(|p| p[0])
                    .fold(0.0, f64::max)
            };
            for ((((regime, cases), seen), out), wants) in
                regimes.iter().zip(&seen).zip(&outs).zip(&wants)
            {
                let mut values = Vec::new();
                for (i, ((_, _, s), g)) in seen.iter().zip(out).enumerate() {
                    let want = if is_mc { [g[0] as f64; 3] } else { wants[i] };
                    let p = peak(lobe_exponent(*s as f64));
                    for c in 0..3 {
                        values.push((
                            g[c] as f64,
                            want[c],
                            p,
                            format!("{}, channel {c}", cases[i].3),
                        ));
                    }
                }
                rows.push(map_row(&method.to_string(), env, regime, &values, is_mc));
            }
        }
    }
    Ok(rows)
}

/// A glossy method's f64 twin on the sweep's inputs (none for Monte Carlo):
/// its peak per exponent and direction (`R = n = d`), then each regime's
/// values, on the machine's cores.
fn lobe_twins(
    prepared: &crate::technique::env_phong::PreparedLobe<'_>,
    exponents: &[u32],
    dirs: &[DVec3],
    seen: &[Vec<(DVec3, DVec3, u32)>],
) -> (Vec<[f64; 3]>, Vec<Vec<[f64; 3]>>) {
    use crate::parallel::parallel_map;
    use crate::shading::env_phong::lobe_exponent;
    let peak_of = parallel_map(exponents.len() * dirs.len(), |k| {
        let (e, d) = (exponents[k / dirs.len()], dirs[k % dirs.len()]);
        [prepared
            .eval_unit(d, d, e, 0)
            .rgb
            .iter()
            .copied()
            .fold(0.0, f64::max); 3]
    });
    let is_mc = prepared.method.is_monte_carlo();
    let wants = seen
        .iter()
        .map(|seen| {
            parallel_map(if is_mc { 0 } else { seen.len() }, |j| {
                let (n, r, s) = seen[j];
                let e = lobe_exponent(s as f64);
                prepared.eval_unit(n.normalize(), r.normalize(), e, 0).rgb
            })
        })
        .collect();
    (peak_of, wants)
}
