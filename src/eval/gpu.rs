//! `closedlight eval --gpu`: the same input and output lines as
//! [`super::eval_stream`], evaluated by the lighting shader on the Vulkan
//! device ([`crate::render::probe`]). Lines are parsed and checked as on the
//! CPU, batched by method (and map, for environment lines) into one frame
//! per batch, and answered in input order. Glossy environment lines
//! (`env-phong-*`) are answered by the lighting pass's `env_lobe` at the
//! shininess it would use (rounded, clamped to 1e4); textured lines by the
//! textured dispatch, batched by method and texture. A line whose method
//! has no GPU form, or whose light the shader does not take (point, line or
//! two-sided emitters), gets `{"error": ...}` in place.

use super::{Evaluator, Request, estimate_json, parse_line};
use crate::gpu::Gpu;
use crate::render::probe::{ProbeInput, ProbeMethod, ProbeRect};
use crate::render::{RenderError, Renderer};
use crate::shading::env_phong::lobe_exponent;
use crate::shading::light_texture::LightTexture;
use crate::shading::unit;
use crate::technique::textured::check_textured_inputs;
use crate::technique::{AreaMethod, TexturedMethod, check_area_inputs};
use crate::technique::{EnvMethod, EnvPhongMethod};
use glam::DVec3;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{self, BufRead, Write};
use std::sync::Arc;

/// What lines of one frame share.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum BatchKey {
    /// The method's name as written, and whether the lines read `S`.
    Area(String, bool),
    /// The method's name, the map's key (source, face size), and the seed
    /// for Monte Carlo (0 for the others, which take none).
    Env(String, String, usize, u64),
    /// As `Env`, for a glossy environment method.
    Lobe(String, String, usize, u64),
    /// A textured method's name, its light texture's content id, and
    /// whether the lines read `S`.
    Textured(String, u64, bool),
}

enum Batched {
    Area(AreaMethod),
    Textured(TexturedMethod, Arc<LightTexture>),
    Env(EnvMethod, crate::env::EnvSource, usize, u64),
    Lobe(EnvPhongMethod, crate::env::EnvSource, usize, u64),
}

/// Evaluates input lines on the GPU; environments are loaded (and cached)
/// as on the CPU.
pub struct GpuEvaluator {
    cpu: Evaluator,
    renderer: Renderer,
}

/// The lighting pass's GPU time of each batch (method and line count).
#[derive(Clone, Debug)]
pub struct BatchTiming {
    pub method: String,
    pub lines: usize,
    pub lighting_ms: f64,
}

impl GpuEvaluator {
    pub fn new(gpu: &Arc<Gpu>) -> Result<GpuEvaluator, RenderError> {
        Ok(GpuEvaluator {
            cpu: Evaluator::default(),
            renderer: Renderer::new(gpu)?,
        })
    }

    /// One output value per line, in order.
    pub fn lines(&mut self, lines: &[String]) -> Vec<Value> {
        self.lines_timed(lines).0
    }

    /// [`GpuEvaluator::lines`], with each batch's GPU time.
    pub fn lines_timed(&mut self, lines: &[String]) -> (Vec<Value>, Vec<BatchTiming>) {
        let mut out: Vec<Option<Value>> = vec![None; lines.len()];
        let mut batches: BTreeMap<BatchKey, (Batched, Vec<(usize, ProbeInput)>)> = BTreeMap::new();
        for (i, line) in lines.iter().enumerate() {
            match batch_line(line) {
                Ok((key, what, input)) => batches
                    .entry(key)
                    .or_insert_with(|| (what, Vec::new()))
                    .1
                    .push((i, input)),
                Err(e) => out[i] = Some(json!({ "error": e })),
            }
        }
        let mut timings = Vec::new();
        for (key, (what, items)) in batches {
            let inputs: Vec<ProbeInput> = items.iter().map(|(_, x)| *x).collect();
            let result = match &what {
                Batched::Area(m) => {
                    let lobe = matches!(key, BatchKey::Area(_, true));
                    self.renderer
                        .probe(ProbeMethod::Area { method: *m, lobe }, &inputs, 1)
                        .map_err(|e| e.to_string())
                }
                Batched::Textured(method, texture) => {
                    let lobe = matches!(key, BatchKey::Textured(_, _, true));
                    let p = ProbeMethod::Textured {
                        method: *method,
                        texture,
                        lobe,
                    };
                    self.renderer
                        .probe(p, &inputs, 1)
                        .map_err(|e| e.to_string())
                }
                Batched::Env(m, source, size, seed) => {
                    let (method, seed) = (*m, (*seed as u32).max(1));
                    self.cpu.environment(source, *size).and_then(|env| {
                        let p = ProbeMethod::Env { method, env: &env };
                        self.renderer
                            .probe(p, &inputs, seed)
                            .map_err(|e| e.to_string())
                    })
                }
                Batched::Lobe(m, source, size, seed) => {
                    let (method, seed) = (*m, (*seed as u32).max(1));
                    self.cpu.environment(source, *size).and_then(|env| {
                        let p = ProbeMethod::EnvPhong { method, env: &env };
                        self.renderer
                            .probe(p, &inputs, seed)
                            .map_err(|e| e.to_string())
                    })
                }
            };
            let name = match &key {
                BatchKey::Area(n, _)
                | BatchKey::Env(n, ..)
                | BatchKey::Lobe(n, ..)
                | BatchKey::Textured(n, ..) => n.clone(),
            };
            match result {
                Ok(probe) => {
                    timings.push(BatchTiming {
                        method: name,
                        lines: items.len(),
                        lighting_ms: probe.lighting_ms,
                    });
                    for ((i, _), v) in items.iter().zip(probe.values) {
                        out[*i] = Some(estimate_json(crate::shading::Estimate {
                            rgb: v.map(f64::from),
                            stderr: None,
                        }));
                    }
                }
                Err(e) => {
                    for (i, _) in &items {
                        out[*i] = Some(json!({ "error": e }));
                    }
                }
            }
        }
        let values = out
            .into_iter()
            .map(|v| v.unwrap_or_else(|| json!({ "error": "not evaluated" })))
            .collect();
        (values, timings)
    }
}

/// A line's batch and its pixel's inputs, or the line's error.
fn batch_line(line: &str) -> Result<(BatchKey, Batched, ProbeInput), String> {
    match parse_line(line)? {
        Request::Area(a) => {
            let (n, lobe) =
                check_area_inputs(a.method, a.p, a.n, a.lobe).map_err(|e| e.to_string())?;
            if crate::methods::gpu_id(crate::methods::AREA_METHODS, a.method.entry().name).is_none()
            {
                return Err(format!(
                    "{} has no GPU form (Monte Carlo area methods are CPU-only); use `closedlight eval` without --gpu",
                    a.method
                ));
            }
            let Some(radiance) = a.light.radiance() else {
                return Err(
                    "the lighting shader takes rectangle lights here; point and line emitters are CPU-only"
                        .into(),
                );
            };
            if a.light.is_two_sided() {
                return Err(
                    "the lighting shader's rectangles are one-sided; two-sided lights are CPU-only"
                        .into(),
                );
            }
            if a.light.texture().is_some() {
                return Err(format!(
                    "{} takes constant lights on the GPU; a textured light needs a textured method",
                    a.method
                ));
            }
            let key = BatchKey::Area(a.method.to_string(), lobe.is_some());
            let input = ProbeInput {
                p: a.p,
                n,
                r: lobe.map_or(n, |l| l.r),
                shininess: lobe.map_or(0.0, |l| l.shininess),
                light: Some(ProbeRect {
                    corner: a.light.corner(),
                    edge1: a.light.edge1(),
                    edge2: a.light.edge2(),
                    radiance,
                }),
            };
            Ok((key, Batched::Area(a.method), input))
        }
        Request::Textured(t) => textured_line(t),
        Request::Lobe(l) => {
            if crate::methods::gpu_id(crate::methods::ENV_PHONG_METHODS, l.method.entry().name)
                .is_none()
            {
                return Err(format!(
                    "{} has no GPU form; use `closedlight eval` without --gpu",
                    l.method
                ));
            }
            let n = unit("n", l.env.n).map_err(|e| e.to_string())?;
            let r = unit("r", l.r).map_err(|e| e.to_string())?;
            let seed = if l.method.is_monte_carlo() {
                l.env.seed
            } else {
                0
            };
            let key = BatchKey::Lobe(
                l.method.to_string(),
                format!("{:?}", l.env.source),
                l.env.cube_size,
                seed,
            );
            let input = ProbeInput {
                p: DVec3::ZERO,
                n,
                r,
                shininess: lobe_exponent(l.shininess) as f64,
                light: None,
            };
            Ok((
                key,
                Batched::Lobe(l.method, l.env.source, l.env.cube_size, seed),
                input,
            ))
        }
        Request::Env(e) => {
            let n = unit("n", e.n).map_err(|e| e.to_string())?;
            let seed = if e.method.is_monte_carlo() { e.seed } else { 0 };
            let key = BatchKey::Env(
                e.method.to_string(),
                format!("{:?}", e.source),
                e.cube_size,
                seed,
            );
            let input = ProbeInput {
                p: DVec3::ZERO,
                n,
                r: n,
                shininess: 0.0,
                light: None,
            };
            Ok((
                key,
                Batched::Env(e.method, e.source, e.cube_size, seed),
                input,
            ))
        }
    }
}

/// A textured line's batch and pixel: the CPU's checks, then what the
/// probe takes (a textured, one-sided rectangle; the method's GPU form).
fn textured_line(t: super::TexturedRequest) -> Result<(BatchKey, Batched, ProbeInput), String> {
    let (n, r, s) =
        check_textured_inputs(t.method, &t.light, t.p, t.n, t.lobe).map_err(|e| e.to_string())?;
    if crate::methods::gpu_id(crate::methods::TEXTURED_METHODS, t.method.entry().name).is_none() {
        return Err(format!(
            "{} has no GPU form; use `closedlight eval` without --gpu",
            t.method
        ));
    }
    let (Some(radiance), Some(texture)) = (t.light.radiance(), t.light.texture()) else {
        return Err(format!(
            "{} on the GPU takes a textured rectangle light (an untextured one is an area method's)",
            t.method
        ));
    };
    let lobe = t.method.is_phong();
    let key = BatchKey::Textured(t.method.to_string(), texture.content_id, lobe);
    let input = ProbeInput {
        p: t.p,
        n,
        r,
        shininess: s,
        light: Some(ProbeRect {
            corner: t.light.corner(),
            edge1: t.light.edge1(),
            edge2: t.light.edge2(),
            radiance,
        }),
    };
    Ok((key, Batched::Textured(t.method, texture.clone()), input))
}

/// Reads every JSON line from `input`, evaluates them on the GPU in
/// batches, and writes one result line per input line, in order.
pub fn eval_stream_gpu(
    gpu: &Arc<Gpu>,
    input: impl BufRead,
    mut output: impl Write,
) -> io::Result<()> {
    let lines: Vec<String> = input.lines().collect::<io::Result<_>>()?;
    let values = match GpuEvaluator::new(gpu) {
        Ok(mut g) => g.lines(&lines),
        Err(e) => return Err(io::Error::other(e.to_string())),
    };
    for v in values {
        serde_json::to_writer(&mut output, &v)?;
        output.write_all(b"\n")?;
    }
    output.flush()
}
