//! The area sweep: every GPU area method on every area regime of
//! [`area_regimes`], against its f64 kernel at the same f32 inputs.

use super::{StiffRow, probe_groups, probe_inputs, row};
use crate::render::Renderer;
use crate::render::probe::{ProbeMethod, as_shader_sees};
use crate::report::ReportError;
use crate::shading::Emitter;
use crate::shading::cases::area_regimes;
use crate::technique::{AreaMethod, Case, Quantity, gpu_methods, mean_kernel};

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
pub(super) fn as_seen(c: &Case) -> Case {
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
pub(super) fn head_on(c: &Case) -> Case {
    let l = &c.light;
    // Facing the light where p is its centre (a light touching p).
    let to = (l.corner() + (l.edge1() + l.edge2()) * 0.5 - c.p).normalize_or(-l.normal());
    Case {
        n: to,
        r: to,
        ..c.clone()
    }
}

/// Every GPU area method on every area regime (rows regime by regime).
pub fn area_rows(renderer: &mut Renderer) -> Result<Vec<StiffRow>, ReportError> {
    let regimes = area_regimes();
    let methods = area_methods();
    let mut by_method: Vec<Vec<Option<StiffRow>>> = Vec::new();
    for &(method, lobe) in &methods {
        let name = method.to_string();
        let max_s = method.technique().integer_shininess_max();
        let groups: Vec<Vec<Case>> = regimes
            .iter()
            .map(|(_, cases)| {
                cases
                    .iter()
                    .filter(|c| max_s.is_none_or(|max| c.s as f64 <= max))
                    .map(as_seen)
                    .collect()
            })
            .collect();
        let inputs: Vec<_> = groups.iter().map(|c| probe_inputs(c)).collect();
        let outs = probe_groups(renderer, ProbeMethod::Area { method, lobe }, &inputs)?;
        let rows = regimes
            .iter()
            .zip(&groups)
            .zip(&outs)
            .map(|(((regime, _), cases), out)| {
                (!cases.is_empty()).then(|| {
                    let values: Vec<(f64, f64, f64, String)> = cases
                        .iter()
                        .zip(out)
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
                    row(&name, regime, &values)
                })
            });
        by_method.push(rows.collect());
    }
    let mut rows = Vec::new();
    for r in 0..regimes.len() {
        rows.extend(by_method.iter_mut().filter_map(|m| m[r].take()));
    }
    Ok(rows)
}
