//! The textured sweep: every GPU textured method on the textured regimes
//! and textures, channel by channel against its f64 twin.

use super::area::{as_seen, head_on};
use super::{StiffRow, overlapped, probe_groups, probe_inputs, row};
use crate::geometry::real::V3;
use crate::parallel::parallel_map;
use crate::render::Renderer;
use crate::render::probe::ProbeMethod;
use crate::report::ReportError;
use crate::shading::cases::{above, case, edge_on_cases, touching_cases, touching_edge_cases};
use crate::shading::light_texture::LightTexture;
use crate::technique::textured::{self, TexturedMethod};
use crate::technique::{Case, cases_at};
use glam::DVec3;
use std::sync::Arc;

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
/// nearly touching the point, and random lights; random lights edge-on and
/// nearly touching at a corner or an edge.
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
        (
            "textured: random lights edge-on".to_string(),
            edge_on_cases(48, 3803),
        ),
        (
            "textured: random lights at a corner or an edge, nearly touching p".to_string(),
            touching_edge_cases(40, 3804),
        ),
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
    let regimes: Vec<(String, Vec<Case>)> = textured_regimes()
        .into_iter()
        .map(|(name, cases)| (name, cases.iter().map(as_seen).collect()))
        .collect();
    let inputs: Vec<_> = regimes.iter().map(|(_, c)| probe_inputs(c)).collect();
    let mut rows = Vec::new();
    for (tex_name, tex) in textured_textures() {
        let kernel = |method: TexturedMethod, c: &Case| {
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
        // Per method: the shader's values, and the f64 twins (at the cases
        // and head-on) per regime on the other cores meanwhile.
        let per_method = overlapped(
            methods.len(),
            |i| {
                let method = methods[i];
                let probe = ProbeMethod::Textured {
                    method,
                    texture: &tex,
                    lobe: method.is_phong(),
                };
                probe_groups(renderer, probe, &inputs)
            },
            |i| {
                regimes
                    .iter()
                    .map(|(_, cases)| {
                        let ks = parallel_map(cases.len(), |j| kernel(methods[i], &cases[j]));
                        let heads =
                            parallel_map(cases.len(), |j| kernel(methods[i], &head_on(&cases[j])));
                        (ks, heads)
                    })
                    .collect::<Vec<_>>()
            },
        )?;
        let mut by_method: Vec<Vec<Option<StiffRow>>> = Vec::new();
        for (method, (outs, twins)) in methods.iter().zip(per_method) {
            let mut method_rows = Vec::new();
            for (((regime, cases), out), (ks, heads)) in regimes.iter().zip(&outs).zip(twins) {
                let mut values = Vec::new();
                for (((c, g), k), head) in cases.iter().zip(out).zip(ks).zip(heads) {
                    let a = c.light.area();
                    for ch in 0..3 {
                        let reference = a * k[ch];
                        let peak = (a * head[ch]).abs().max(reference.abs());
                        values.push((g[ch] as f64, reference, peak, c.name.clone()));
                    }
                }
                method_rows.push(Some(row(
                    &method.to_string(),
                    &format!("{tex_name}, {regime}"),
                    &values,
                )));
            }
            by_method.push(method_rows);
        }
        for r in 0..regimes.len() {
            rows.extend(by_method.iter_mut().filter_map(|m| m[r].take()));
        }
    }
    Ok(rows)
}
