//! `closedlight report gpu-stiff`: every GPU closed form evaluated by the
//! lighting shader (the probe of `eval --gpu`, [`crate::render::probe`]) on
//! stiff and random inputs, against its own f64 twin fed the same f32
//! inputs, so that the table measures the shader's arithmetic and not the
//! method's approximation or the rounding of its inputs.
//!
//! Per method and regime: the worst and median relative error, the worst
//! error relative to `max(|ref|, peak/200)` (`peak`: the same light seen
//! head-on, the map's largest irradiance on the 26 cube directions, or for
//! a glossy method its largest `S_env` with `R = n` there), so
//! that 2e-4 on it means "within 2e-4 relative, or within 1e-6 of the
//! peak", and the counts of NaN, Inf and negative outputs.

use super::ReportError;
use crate::env::Environment;
use crate::geometry::real::V3;
use crate::gpu::{Gpu, GpuOptions};
use crate::render::Renderer;
use crate::render::probe::{ProbeInput, ProbeMethod, ProbeRect, as_shader_sees};
use crate::rng::Rng;
use crate::shading::Emitter;
use crate::shading::light_texture::LightTexture;
use crate::technique::env::stiff_methods;
use crate::technique::textured;
use crate::technique::{
    AreaMethod, Case, Quantity, cases_at, gpu_methods, mean_kernel, stiff_cases,
};
use glam::DVec3;
use std::io::Write;
use std::sync::Arc;

/// One row: a method on one regime's cases.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StiffRow {
    pub method: String,
    pub regime: String,
    pub cases: usize,
    /// Worst and median of |gpu - ref| / |ref| (ref = 0: 0 if gpu = 0, else inf).
    pub worst_rel: f64,
    pub median_rel: f64,
    /// Worst |gpu - ref| / max(|ref|, peak / 200).
    pub worst_bounded: f64,
    /// The case of the worst bounded error.
    pub worst_case: String,
    pub nan: usize,
    pub inf: usize,
    pub negative: usize,
    /// Cases whose f64 value is past f32's range (the shader saturates
    /// them at 3e38; left out of the errors).
    pub saturated: usize,
}

/// The GPU area methods the sweep runs (every one but `none`; the auto
/// methods at their registry timing budgets), and whether each reads the
/// lobe integral `S`.
pub fn area_methods() -> Vec<(AreaMethod, bool)> {
    let autos = crate::methods::AREA_METHODS
        .iter()
        .filter(|e| e.gpu.is_some() && e.param.is_some_and(|p| p.decades))
        .flat_map(|e| {
            e.timing
                .iter()
                .filter_map(move |&p| crate::methods::spell(e, p).parse::<AreaMethod>().ok())
        });
    gpu_methods()
        .into_iter()
        .chain(autos)
        .map(|m| (m, m.quantity() == Quantity::Lobe))
        .collect()
}

/// `c` with every input rounded to f32, as the shader reads it.
fn as_seen(c: &Case) -> Case {
    let l = &c.light;
    let light = Emitter::new(
        as_shader_sees(l.corner()),
        as_shader_sees(l.edge1()),
        as_shader_sees(l.edge2()),
        [1.0; 3],
    )
    .unwrap_or_else(|_| l.clone());
    Case {
        name: c.name.clone(),
        light,
        p: as_shader_sees(c.p),
        n: as_shader_sees(c.n),
        r: as_shader_sees(c.r),
        s: c.s,
    }
}

/// The case with the normal (and mirror direction) toward the light's centre.
fn head_on(c: &Case) -> Case {
    let l = &c.light;
    // Facing the light where p is its centre (a light touching p).
    let to = (l.corner() + (l.edge1() + l.edge2()) * 0.5 - c.p).normalize_or(-l.normal());
    Case {
        n: to,
        r: to,
        ..c.clone()
    }
}

fn square(corner: DVec3, e1: DVec3, e2: DVec3) -> Emitter {
    Emitter::new(corner, e1, e2, [1.0; 3]).expect("a valid test light")
}

/// A square of side `size` at height `h` above `p = 0` facing down, its
/// centre at `(x0, 0, h)`.
fn above(x0: f64, size: f64, h: f64) -> Emitter {
    square(
        DVec3::new(x0 - size / 2.0, -size / 2.0, h),
        DVec3::new(0.0, size, 0.0),
        DVec3::new(size, 0.0, 0.0),
    )
}

fn case(name: String, light: Emitter, n: DVec3, r: Option<DVec3>, s: u32) -> Case {
    let to = (light.corner() + (light.edge1() + light.edge2()) * 0.5).normalize();
    Case {
        name,
        light,
        p: DVec3::ZERO,
        n: n.normalize(),
        r: r.unwrap_or(to),
        s,
    }
}

/// The area regimes: named stiff cases and sweeps, then random lights.
pub fn area_regimes() -> Vec<(String, Vec<Case>)> {
    let z = DVec3::Z;
    let named = stiff_cases();
    let pick = |names: &[&str]| -> Vec<Case> {
        named
            .iter()
            .filter(|c| names.iter().any(|n| c.name.starts_with(n)))
            .cloned()
            .collect()
    };
    let mut out = vec![(
        "horizon through a corner, along an edge".to_string(),
        pick(&["corner exactly", "light standing"]),
    )];
    // Edges 0 and 1e-12 .. 1e-3 from parallel to the horizon.
    let parallel: Vec<Case> = [0.0, 1e-12, 1e-9, 1e-6, 1e-3]
        .iter()
        .map(|&t| {
            let c = DVec3::new(-0.5, 0.8, -0.3);
            let (e1, e2) = (DVec3::new(1.0, 0.0, t), DVec3::new(0.0, 0.2, 1.0));
            let l = square(c, e1, e2);
            let l = if l.normal().dot(-c) > 0.0 {
                l
            } else {
                square(c, e2, e1)
            };
            case(format!("edge n.e1 = {t:e}"), l, z, None, 20)
        })
        .collect();
    out.push(("edge near parallel to the horizon".to_string(), parallel));
    let areas: Vec<Case> = (-12..=6)
        .step_by(3)
        .map(|e| {
            let a = 10f64.powi(e);
            case(
                format!("area 1e{e}"),
                above(0.2, a.sqrt(), 1.0),
                z,
                None,
                20,
            )
        })
        .collect();
    out.push(("area 1e-12 .. 1e6 at distance 1".to_string(), areas));
    let mut distances = Vec::new();
    for e in -6..=6 {
        let d = 10f64.powi(e);
        distances.push(case(
            format!("distance 1e{e}"),
            above(0.0, 1.0, d),
            z,
            None,
            20,
        ));
        // Off to the side by 0.7 of the light: the horizon cuts it when near.
        distances.push(case(
            format!("distance 1e{e}, offset"),
            above(0.7, 1.0, d),
            DVec3::new(0.3, 0.0, 1.0),
            None,
            20,
        ));
    }
    out.push(("distance 1e-6 .. 1e6 (unit light)".to_string(), distances));
    let (centred, off): (Vec<Case>, Vec<Case>) = touching_cases()
        .into_iter()
        .partition(|c| c.name.contains("centre"));
    out.push((
        "light nearly touching p, over its centre".to_string(),
        centred,
    ));
    out.push(("light nearly touching p, off its centre".to_string(), off));
    let grazing: Vec<Case> = [89.0f64, 89.9, 89.99, 89.999, 90.0]
        .iter()
        .map(|&deg| {
            let t = deg.to_radians();
            // The light straight above along z; n tilted deg from it.
            case(
                format!("normal {deg} deg from the light"),
                above(0.0, 0.5, 2.0),
                DVec3::new(t.sin(), 0.0, t.cos()),
                None,
                20,
            )
        })
        .collect();
    out.push(("grazing normal".to_string(), grazing));
    out.push((
        "lobe: R on the light's edge, small light off the lobe axis".to_string(),
        pick(&["R exactly", "small light"]),
    ));
    let shininess: Vec<Case> = [0u32, 1, 24, 100, 1000, 10000]
        .iter()
        .flat_map(|&s| {
            let l = above(0.4, 1.0, 1.5);
            let edge = (l.corner() + l.edge1() * 0.5).normalize();
            [
                case(format!("s = {s}"), l.clone(), z, None, s),
                case(format!("s = {s}, R on an edge"), l, z, Some(edge), s),
            ]
        })
        .collect();
    out.push(("shininess 0 .. 1e4".to_string(), shininess));
    let mut random = Vec::new();
    for (i, &q) in [0.25, 1.0, 4.0, 16.0, 64.0].iter().enumerate() {
        for (j, &s) in [1u32, 24, 100].iter().enumerate() {
            random.extend(
                cases_at(q, s, 60, 500 + (i * 3 + j) as u64)
                    .into_iter()
                    .map(|c| Case {
                        name: format!("d2/A = {q}, s = {s}, {}", c.name),
                        ..c
                    }),
            );
        }
    }
    out.push((
        "random lights within 70 deg of n".to_string(),
        random.clone(),
    ));
    // Where the f32 trinomial fails: the same lights at one d^2/A, by s.
    for s in [1u32, 4, 8, 12, 16, 20, 24, 32, 48, 64, 100] {
        out.push((
            format!("shininess sweep, d2/A = 4, s = {s}"),
            cases_at(4.0, s, 40, 900 + s as u64),
        ));
    }
    // The same lights with the normal turned at random: most cross the horizon.
    let mut rng = Rng::new(91);
    let turned: Vec<Case> = random
        .iter()
        .map(|c| {
            let n = rng.unit_vector();
            let n = if n.dot(c.light.corner() - c.p) > 0.0 {
                n
            } else {
                -n
            };
            Case { n, ..c.clone() }
        })
        .collect();
    out.push(("random lights, random normals".to_string(), turned));
    out
}

/// Lights nearly touching a point `p` away from the origin, turned at
/// random: `p` 1e-6 .. 1e-3 in front of the light's centre, and 1e-4 and
/// 1e-3 in front of a point inside it, on its edge or at its corner, so
/// that the light's centre relative to `p` is small against (or, off the
/// centre, its height is small against) the coordinates it is computed
/// from. The constant-distance models' `1/d^4` amplifies every bit lost
/// there (docs/math.md section 1). Height 0 is left out: with the inputs
/// rounded to f32, which side of the light `p` is on is decided by the
/// rounding, and the paper's value there is that of a point 1e-8 away.
pub fn touching_cases() -> Vec<Case> {
    let mut rng = Rng::new(2501);
    let mut out = Vec::new();
    // (u, v) of the point's foot on the light, from its centre, in edges,
    // and the heights above it.
    let feet: [(&str, f64, f64, &[f64]); 4] = [
        ("centre", 0.0, 0.0, &[1e-6, 1e-5, 1e-4, 1e-3]),
        ("inside", 0.3, -0.2, &[1e-4, 1e-3]),
        ("edge", 0.5, 0.1, &[1e-4, 1e-3]),
        ("corner", 0.5, 0.5, &[1e-4, 1e-3]),
    ];
    for k in 0..6 {
        let nl = rng.unit_vector();
        let a = if nl.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let t = nl.cross(a).normalize();
        let b = nl.cross(t);
        let (e1, e2) = (t * rng.range(0.5, 2.0), b * rng.range(0.5, 2.0));
        // e1 x e2 along nl: the light emits toward nl.
        let p = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let n = (-nl + rng.unit_vector() * 0.3).normalize();
        for (foot, u, v, heights) in feet {
            for &d in heights {
                let centre = p - nl * d - e1 * u - e2 * v;
                let light = square(centre - (e1 + e2) * 0.5, e1, e2);
                let to = (centre - p).normalize();
                out.push(Case {
                    name: format!("light {k}, {foot}, height {d:e}"),
                    light,
                    p,
                    n,
                    r: to,
                    s: 20,
                });
            }
        }
    }
    out
}

fn rel(x: f64, r: f64) -> f64 {
    if r == 0.0 {
        if x == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (x - r).abs() / r.abs()
    }
}

/// Collects one row from (gpu, reference, peak, case name) tuples.
fn row(method: &str, regime: &str, values: &[(f64, f64, f64, String)]) -> StiffRow {
    let mut rels: Vec<f64> = Vec::new();
    let (mut nan, mut inf, mut negative, mut saturated) = (0, 0, 0, 0);
    let mut worst_bounded = 0.0;
    let mut worst_case = String::new();
    for (g, r, peak, name) in values {
        if g.is_nan() {
            nan += 1;
        } else if g.is_infinite() {
            inf += 1;
        } else if *g < 0.0 {
            negative += 1;
        }
        if r.abs() > f32::MAX as f64 {
            saturated += 1;
            continue;
        }
        // A value below f32's range is right as 0.
        let r = &if (*r as f32) == 0.0 && *g == 0.0 {
            0.0
        } else {
            *r
        };
        rels.push(if g.is_finite() { rel(*g, *r) } else { f64::NAN });
        let b = if g.is_finite() {
            (g - r).abs() / r.abs().max(peak / 200.0)
        } else {
            f64::INFINITY
        };
        let b = if b.is_nan() { 0.0 } else { b };
        if worst_case.is_empty() || b > worst_bounded {
            worst_bounded = b;
            worst_case = name.clone();
        }
    }
    let mut finite: Vec<f64> = rels.iter().copied().filter(|e| !e.is_nan()).collect();
    finite.sort_by(f64::total_cmp);
    StiffRow {
        method: method.into(),
        regime: regime.into(),
        cases: values.len(),
        worst_rel: finite.last().copied().unwrap_or(f64::NAN),
        median_rel: finite.get(finite.len() / 2).copied().unwrap_or(f64::NAN),
        worst_bounded,
        worst_case,
        nan,
        inf,
        negative,
        saturated,
    }
}

/// A map's row: the method on `regime` of `env`; a Monte Carlo method's
/// errors left out (its values are random: only NaN, Inf and negative
/// counts are compared).
fn map_row(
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

/// The probe's inputs of `cases`: each light at unit radiance.
fn probe_inputs(cases: &[Case]) -> Vec<ProbeInput> {
    cases
        .iter()
        .map(|c| ProbeInput {
            p: c.p,
            n: c.n,
            r: c.r,
            shininess: c.s as f64,
            light: Some(ProbeRect {
                corner: c.light.corner(),
                edge1: c.light.edge1(),
                edge2: c.light.edge2(),
                radiance: [1.0; 3],
            }),
        })
        .collect()
}

/// Every GPU area method on every area regime.
pub fn area_rows(renderer: &mut Renderer) -> Result<Vec<StiffRow>, ReportError> {
    let mut rows = Vec::new();
    for (regime, cases) in area_regimes() {
        for (method, lobe) in area_methods() {
            let name = method.to_string();
            let max_s = method.technique().integer_shininess_max();
            let cases: Vec<Case> = cases
                .iter()
                .filter(|c| max_s.is_none_or(|max| c.s as f64 <= max))
                .map(as_seen)
                .collect();
            if cases.is_empty() {
                continue;
            }
            let inputs = probe_inputs(&cases);
            let out = renderer.probe(ProbeMethod::Area { method, lobe }, &inputs, 1)?;
            let values: Vec<(f64, f64, f64, String)> = cases
                .iter()
                .zip(&out.values)
                .map(|(c, g)| {
                    let a = c.light.area();
                    let reference = a * mean_kernel::<f64>(method, c);
                    let peak = a * mean_kernel::<f64>(method, &head_on(c)).abs();
                    (
                        g[0] as f64,
                        reference,
                        peak.max(reference.abs()),
                        c.name.clone(),
                    )
                })
                .collect();
            rows.push(row(&name, &regime, &values));
        }
    }
    Ok(rows)
}

/// The textured sweep's textures: a smooth pattern with texel noise (a
/// photo's kind, 12 x 9), and a one-texel hot spot (16 x 16 at 0.01, one
/// texel at 1e3).
pub fn textured_textures() -> Vec<(&'static str, Arc<LightTexture>)> {
    let smooth: Vec<[f64; 3]> = (0..9)
        .flat_map(|i| (0..12).map(move |j| (i, j)))
        .map(|(i, j)| {
            let (x, y) = ((j as f64 + 0.5) / 12.0, (i as f64 + 0.5) / 9.0);
            let noise = ((i * 7 + j * 13) % 5) as f64 * 0.1;
            [
                1.0 + 0.8 * (3.0 * x).sin() * y + noise,
                0.2 + x * y,
                2.0 * (1.0 - x) + noise,
            ]
        })
        .collect();
    let mut hot = vec![[0.01; 3]; 256];
    hot[5 * 16 + 11] = [1e3, 5e2, 2.5e2];
    [
        ("photo-like", 12, 9, smooth),
        ("one-texel hot spot", 16, 16, hot),
    ]
    .into_iter()
    .map(|(name, w, h, t)| {
        (
            name,
            Arc::new(LightTexture::new(name, w, h, t).expect("a valid test texture")),
        )
    })
    .collect()
}

/// The textured regimes: the light seen edge-on, cut by the horizon,
/// nearly touching the point, and random lights.
pub fn textured_regimes() -> Vec<(String, Vec<Case>)> {
    let edge_on: Vec<Case> = [1e-6, 1e-4, 1e-2]
        .iter()
        .flat_map(|&d| {
            // The unit light at height d, 0.7 to the side: seen edge-on.
            [0.7, 1.5].map(|x| {
                case(
                    format!("height {d:e}, offset {x}"),
                    above(x, 1.0, d),
                    DVec3::new(0.3, 0.0, 1.0),
                    None,
                    20,
                )
            })
        })
        .collect();
    let cut: Vec<Case> = [-0.4, -0.1, 0.0, 0.1, 0.4]
        .iter()
        .map(|&t| {
            // The light straight above, the normal tilted so that the
            // horizon crosses it at a fraction t of its width.
            let n = DVec3::new(1.0, 0.0, t);
            case(format!("horizon at {t}"), above(0.0, 1.0, 0.5), n, None, 20)
        })
        .collect();
    let mut random = Vec::new();
    for (i, &q) in [0.25, 4.0, 64.0].iter().enumerate() {
        random.extend(
            cases_at(q, 24, 30, 700 + i as u64)
                .into_iter()
                .map(|c| Case {
                    name: format!("d2/A = {q}, {}", c.name),
                    ..c
                }),
        );
    }
    vec![
        ("textured: edge-on".to_string(), edge_on),
        ("textured: cut by the horizon".to_string(), cut),
        ("textured: nearly touching p".to_string(), touching_cases()),
        ("textured: random lights".to_string(), random),
    ]
}

/// Every GPU textured method (its parameterised ones at K = 4 and 16) on
/// every textured regime and texture, channel by channel against its f64
/// twin at the same f32 inputs.
pub fn textured_rows(renderer: &mut Renderer) -> Result<Vec<StiffRow>, ReportError> {
    let mut methods = textured::gpu_methods_at(4);
    methods.extend(
        textured::gpu_methods_at(16)
            .into_iter()
            .filter(|m| m.param().is_some()),
    );
    let mut rows = Vec::new();
    for (tex_name, tex) in textured_textures() {
        for (regime, cases) in textured_regimes() {
            let cases: Vec<Case> = cases.iter().map(as_seen).collect();
            for &method in &methods {
                let lobe = method.is_phong();
                let inputs = probe_inputs(&cases);
                let probe = ProbeMethod::Textured {
                    method,
                    texture: &tex,
                    lobe,
                };
                let out = renderer.probe(probe, &inputs, 1)?;
                let kernel = |c: &Case| {
                    let g = c.light.geom::<f64>();
                    method.technique().kernel(&textured::TexturedArgs {
                        g: &g,
                        tex: &tex,
                        p: V3::from_d(c.p),
                        n: V3::from_d(c.n),
                        r: V3::from_d(c.r),
                        s: c.s as f64,
                        param: method.param(),
                    })
                };
                let mut values = Vec::new();
                for (c, g) in cases.iter().zip(&out.values) {
                    let a = c.light.area();
                    let (k, head) = (kernel(c), kernel(&head_on(c)));
                    for ch in 0..3 {
                        let reference = a * k[ch];
                        let peak = (a * head[ch]).abs().max(reference.abs());
                        values.push((g[ch] as f64, reference, peak, c.name.clone()));
                    }
                }
                rows.push(row(
                    &method.to_string(),
                    &format!("{tex_name}, {regime}"),
                    &values,
                ));
            }
        }
    }
    Ok(rows)
}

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
pub fn env_maps() -> Result<Vec<Environment>, ReportError> {
    let mut maps = Vec::new();
    for path in crate::scene::demo::bundled_maps() {
        let source = crate::env::EnvSource::Equirect(path);
        maps.push(Environment::load(
            &source,
            crate::env::DEFAULT_CUBE_SIZE,
            crate::env::cache::Cache::from_env(),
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
fn map_name(env: &Environment) -> String {
    match &env.source {
        crate::env::EnvSource::Equirect(p) => p
            .file_stem()
            .map_or_else(|| p.display().to_string(), |s| s.to_string_lossy().into()),
        other => other.to_string(),
    }
}

/// Every GPU environment method on every map and normal regime.
pub fn env_rows(renderer: &mut Renderer, random: usize) -> Result<Vec<StiffRow>, ReportError> {
    let mut rows = Vec::new();
    let regimes = env_normals(random);
    for env in env_maps()? {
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
            for (regime, normals) in &regimes {
                let seen: Vec<DVec3> = normals.iter().map(|&n| as_shader_sees(n)).collect();
                let inputs: Vec<ProbeInput> = seen.iter().map(|&n| ProbeInput::env(n)).collect();
                let out = renderer.probe(ProbeMethod::Env { method, env: &env }, &inputs, 1)?;
                let mut values = Vec::new();
                for (n, g) in seen.iter().zip(&out.values) {
                    let r = if is_mc {
                        [g[0] as f64; 3]
                    } else {
                        prepared.eval(*n, 0)?.rgb
                    };
                    for c in 0..3 {
                        values.push((g[c] as f64, r[c], peak, format!("n = {n:.3}, channel {c}")));
                    }
                }
                rows.push(map_row(&method.to_string(), &env, regime, &values, is_mc));
            }
        }
    }
    Ok(rows)
}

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

/// Every GPU glossy method on every map and glossy regime, against its f64
/// twin (`peak`: the twin's largest value with `R = n` on the 26 cube
/// directions at the case's shininess).
pub fn lobe_rows(renderer: &mut Renderer, random: usize) -> Result<Vec<StiffRow>, ReportError> {
    use crate::shading::env_phong::{lobe_exponent, parallel_map};
    let mut rows = Vec::new();
    let dirs: Vec<DVec3> = env_normals(0)
        .into_iter()
        .take(3)
        .flat_map(|(_, v)| v)
        .collect();
    for env in env_maps()? {
        let regimes = lobe_regimes(&env, random);
        let mut exponents: Vec<u32> = regimes
            .iter()
            .flat_map(|(_, c)| c.iter().map(|x| lobe_exponent(x.2 as f64)))
            .collect();
        exponents.sort_unstable();
        exponents.dedup();
        for method in crate::technique::env_phong::stiff_methods() {
            let prepared = env.prepare_lobe(method)?;
            let is_mc = method.is_monte_carlo();
            // The twins on two threads: blocks:16 is 1536 exact blocks a value.
            let peak_of = parallel_map(exponents.len() * dirs.len(), |k| {
                let (e, d) = (exponents[k / dirs.len()], dirs[k % dirs.len()]);
                [prepared
                    .eval_unit(d, d, e, 0)
                    .rgb
                    .iter()
                    .copied()
                    .fold(0.0, f64::max); 3]
            });
            let peak = |e: u32| {
                let i = exponents.binary_search(&e).unwrap_or(0) * dirs.len();
                peak_of[i..i + dirs.len()]
                    .iter()
                    .map(|p| p[0])
                    .fold(0.0, f64::max)
            };
            for (regime, cases) in &regimes {
                let seen: Vec<(DVec3, DVec3, u32)> = cases
                    .iter()
                    .map(|(n, r, s, _)| (as_shader_sees(*n), as_shader_sees(*r), *s))
                    .collect();
                let inputs: Vec<ProbeInput> = seen
                    .iter()
                    .map(|&(n, r, s)| ProbeInput {
                        p: DVec3::ZERO,
                        n,
                        r,
                        shininess: s as f64,
                        light: None,
                    })
                    .collect();
                let out =
                    renderer.probe(ProbeMethod::EnvPhong { method, env: &env }, &inputs, 1)?;
                let wants = parallel_map(if is_mc { 0 } else { seen.len() }, |i| {
                    let (n, r, s) = seen[i];
                    let e = lobe_exponent(s as f64);
                    prepared.eval_unit(n.normalize(), r.normalize(), e, 0).rgb
                });
                let mut values = Vec::new();
                for (i, ((_, _, s), g)) in seen.iter().zip(&out.values).enumerate() {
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
                rows.push(map_row(&method.to_string(), &env, regime, &values, is_mc));
            }
        }
    }
    Ok(rows)
}

/// Runs the sweep on a fresh device (validation as asked) and prints it as
/// Markdown (per method, its worst regime first) or JSON lines.
pub fn gpu_stiff_table(
    json: bool,
    validation: bool,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let gpu = Gpu::new(&GpuOptions {
        validation,
        ..Default::default()
    })?;
    let mut renderer = Renderer::new(&gpu)?;
    let mut rows = area_rows(&mut renderer)?;
    rows.extend(textured_rows(&mut renderer)?);
    rows.extend(env_rows(&mut renderer, 200)?);
    rows.extend(lobe_rows(&mut renderer, 200)?);
    let messages = gpu.validation_messages();
    if let Some(first) = messages.first() {
        return Err(ReportError::Validation(
            messages.len(),
            first.replace('\n', " "),
        ));
    }
    if json {
        for r in &rows {
            writeln!(out, "{}", serde_json::to_string(r).unwrap_or_default())?;
        }
        return Ok(());
    }
    writeln!(
        out,
        "\n## GPU stiff cases: the lighting shader (f32, {}) against each method's f64 twin on the same f32 inputs\n",
        gpu.device_name
    )?;
    writeln!(
        out,
        "bounded: |gpu - ref| / max(|ref|, peak/200), so <= 2e-4 means within 2e-4 relative or 1e-6 of the peak.\n"
    )?;
    writeln!(
        out,
        "| method | regime | cases | worst rel | median rel | worst bounded | worst case | NaN | Inf | < 0 | saturated |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in &rows {
        writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.method,
            r.regime,
            r.cases,
            super::fmt_err(r.worst_rel),
            super::fmt_err(r.median_rel),
            super::fmt_err(r.worst_bounded),
            r.worst_case,
            r.nan,
            r.inf,
            r.negative,
            r.saturated
        )?;
    }
    Ok(())
}
