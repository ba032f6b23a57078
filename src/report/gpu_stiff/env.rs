//! The environment sweep: every GPU environment method on every map and
//! normal regime, against its f64 twin.

use super::{StiffRow, probe_groups, row};
use crate::env::Environment;
use crate::render::Renderer;
use crate::render::probe::ProbeMethod;
use crate::render::probe::{ProbeInput, as_shader_sees};
use crate::report::ReportError;
use crate::rng::Rng;
use crate::technique::env::stiff_methods;
use glam::DVec3;

/// Normals on the cube's face axes, edges and corners (exactly, and turned
/// by 1e-6 rad), then `random` random ones.
pub fn env_normals(random: usize) -> Vec<(&'static str, Vec<DVec3>)> {
    let mut axes = Vec::new();
    let mut edges = Vec::new();
    let mut corners = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                let v = DVec3::new(x as f64, y as f64, z as f64);
                match x * x + y * y + z * z {
                    1 => axes.push(v),
                    2 => edges.push(v.normalize()),
                    3 => corners.push(v.normalize()),
                    _ => {}
                }
            }
        }
    }
    let nudge = |vs: &[DVec3]| -> Vec<DVec3> {
        vs.iter()
            .flat_map(|&v| {
                let t = v.any_orthonormal_vector();
                [v, (v + t * 1e-6).normalize(), (v - t * 1e-6).normalize()]
            })
            .collect()
    };
    let mut rng = Rng::new(17);
    vec![
        ("normals on cube face axes", nudge(&axes)),
        ("normals on cube edges", nudge(&edges)),
        ("normals on cube corners", nudge(&corners)),
        (
            "random normals",
            (0..random).map(|_| rng.unit_vector()).collect(),
        ),
    ]
}

/// The maps of the environment sweep: the bundled ones and two suns (one
/// texel and 3x3 texels at 1e4 on an otherwise black +Y face).
pub fn env_maps(cache: Option<crate::env::cache::Cache>) -> Result<Vec<Environment>, ReportError> {
    let mut maps = Vec::new();
    for path in crate::scene::demo::bundled_maps() {
        let source = crate::env::EnvSource::Equirect(path);
        maps.push(Environment::load(
            &source,
            crate::env::DEFAULT_CUBE_SIZE,
            cache.clone(),
            &mut |_, _, _| {},
        )?);
    }
    let m = crate::env::DEFAULT_CUBE_SIZE;
    for (name, half) in [("one-texel sun", 0usize), ("3x3-texel sun", 1)] {
        let cube = crate::env::cubemap::Cubemap::from_texels(m, {
            let mut t = vec![[0.0; 3]; 6 * m * m];
            let probe = crate::env::cubemap::Cubemap::from_texels(m, vec![[0.0; 3]; 6 * m * m]);
            for dj in 0..=2 * half {
                for di in 0..=2 * half {
                    t[probe.index(2, 20 + di, 9 + dj)] = [1e4, 5e3, 2.5e3];
                }
            }
            t
        });
        maps.push(Environment::from_cubemap(cube, name));
    }
    Ok(maps)
}

/// A map's short name: its file stem, or the synthetic map's name.
pub(super) fn map_name(env: &Environment) -> String {
    match &env.source {
        crate::env::EnvSource::Equirect(p) => p
            .file_stem()
            .map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().into()),
        other => other.to_string(),
    }
}

/// A map's row: the method on `regime` of `env`; a Monte Carlo method's
/// errors left out (its values are random: only NaN, Inf and negative
/// counts are compared).
pub(super) fn map_row(
    method: &str,
    env: &Environment,
    regime: &str,
    values: &[(f64, f64, f64, String)],
    is_mc: bool,
) -> StiffRow {
    let mut row = row(method, regime, values);
    row.regime = format!("{}: {regime}", map_name(env));
    if is_mc {
        row.worst_rel = f64::NAN;
        row.median_rel = f64::NAN;
        row.worst_bounded = f64::NAN;
    }
    row
}

/// Every GPU environment method on every map of `maps` ([`env_maps`]) and
/// normal regime.
pub fn env_rows(
    renderer: &mut Renderer,
    maps: &[Environment],
    random: usize,
) -> Result<Vec<StiffRow>, ReportError> {
    let mut rows = Vec::new();
    let regimes = env_normals(random);
    for env in maps {
        let all: Vec<DVec3> = regimes
            .iter()
            .take(3)
            .flat_map(|(_, v)| v.clone())
            .collect();
        let peak = all
            .iter()
            .map(|&n| env.reference(n).iter().copied().fold(0.0, f64::max))
            .fold(0.0, f64::max);
        for method in stiff_methods() {
            // A budget that no candidate meets on this map is refused
            // (users get the one-line error); the sweep goes on.
            if env.budget_choice(method).is_err() {
                continue;
            }
            let prepared = env.prepare(method)?;
            let is_mc = method.is_monte_carlo();
            let seen: Vec<Vec<DVec3>> = regimes
                .iter()
                .map(|(_, normals)| normals.iter().map(|&n| as_shader_sees(n)).collect())
                .collect();
            let inputs: Vec<Vec<ProbeInput>> = seen
                .iter()
                .map(|v| v.iter().map(|&n| ProbeInput::env(n)).collect())
                .collect();
            let outs = probe_groups(renderer, ProbeMethod::Env { method, env }, &inputs)?;
            for (((regime, _), seen), out) in regimes.iter().zip(&seen).zip(&outs) {
                let mut values = Vec::new();
                for (n, g) in seen.iter().zip(out) {
                    let r = if is_mc {
                        [g[0] as f64; 3]
                    } else {
                        prepared.eval(*n, 0)?.rgb
                    };
                    for c in 0..3 {
                        values.push((g[c] as f64, r[c], peak, format!("n = {n:.3}, channel {c}")));
                    }
                }
                rows.push(map_row(&method.to_string(), env, regime, &values, is_mc));
            }
        }
    }
    Ok(rows)
}
