//! `report denoise`: what filtering the ratio of ray-traced shadows buys
//! and costs (docs/results.md, "Denoising the ratio"). Per bundled scene at
//! `render`'s default methods, each row (samples a pixel x rays a light,
//! denoiser) is rendered twice with seeds far apart (the seed drives every
//! stochastic term); its noise is the two renders' difference over root
//! two, its error the first render's against `4 x rt:256` without the
//! filter (1024 rays a light and pixel), both by region of that reference
//! (lit: every ray reached, bit for bit the unshadowed frame; umbra: under
//! 2% of the unshadowed luminance; penumbra: between), as fractions of the
//! region's mean reference luminance. Times are the accumulated render's
//! wall clock, after a warm-up render of the same variant, in one run, and
//! the GPU time of the denoise pass (the last sample's: the others do not
//! filter). A row is on the front when no other row of its scene is both
//! faster and closer in the penumbra (mean absolute error).

use super::ReportError;
use crate::env::Environment;
use crate::env::cache::Cache;
use crate::render::denoise::denoise_luminance;
use crate::render::{
    Accumulation, Denoise, Frame, PixelFilter, RenderSettings, Renderer, Shadows,
    render_accumulated,
};
use crate::scene::Scene;
use std::io::Write;
use std::time::Instant;

/// One configuration of the table.
struct Row {
    spp: u32,
    rays: u32,
    denoise: Denoise,
}

impl Row {
    fn label(&self) -> String {
        format!("{} x rt:{}, {}", self.spp, self.rays, self.denoise)
    }
}

fn rows() -> Vec<Row> {
    let row = |spp, rays, denoise| Row { spp, rays, denoise };
    vec![
        row(1, 16, Denoise::Off),
        row(1, 16, Denoise::Atrous(2)),
        row(4, 4, Denoise::Off),
        row(4, 4, Denoise::Atrous(1)),
        row(4, 4, Denoise::Atrous(2)),
        row(4, 4, Denoise::Atrous(3)),
        row(4, 4, Denoise::Atrous(4)),
        row(4, 16, Denoise::Off),
        row(4, 16, Denoise::Atrous(2)),
    ]
}

/// Linear luminance (Rec. 709) of a pixel, as the denoiser weighs it.
fn luminance(p: [f32; 4]) -> f64 {
    denoise_luminance([p[0], p[1], p[2]].map(f64::from))
}

/// The regions of a reference frame against the same frame unshadowed:
/// 0 lit, 1 penumbra, 2 umbra, `None` background.
fn regions(reference: &Frame, unshadowed: &Frame) -> Vec<Option<usize>> {
    reference
        .beauty
        .iter()
        .zip(&unshadowed.beauty)
        .map(|(r, u)| {
            if r[3] == 0.0 {
                None
            } else if r == u {
                Some(0)
            } else if luminance(*r) <= 0.02 * luminance(*u) {
                Some(2)
            } else {
                Some(1)
            }
        })
        .collect()
}

/// Per region: (noise, RMS error, mean signed error, mean absolute
/// error), each over the region's mean reference luminance; NaN for an
/// empty region.
fn measure(a: &Frame, b: &Frame, reference: &Frame, region: &[Option<usize>]) -> [[f64; 4]; 3] {
    let mut sums = [[0.0f64; 6]; 3];
    for i in 0..region.len() {
        let Some(k) = region[i] else { continue };
        let (la, lb, lr) = (
            luminance(a.beauty[i]),
            luminance(b.beauty[i]),
            luminance(reference.beauty[i]),
        );
        let s = &mut sums[k];
        s[0] += 1.0;
        s[1] += lr;
        s[2] += (la - lb).powi(2) / 2.0;
        s[3] += (la - lr).powi(2);
        s[4] += la - lr;
        s[5] += (la - lr).abs();
    }
    sums.map(|s| {
        let mean = s[1] / s[0];
        [
            (s[2] / s[0]).sqrt() / mean,
            (s[3] / s[0]).sqrt() / mean,
            s[4] / s[0] / mean,
            s[5] / s[0] / mean,
        ]
    })
}

fn accumulated(
    r: &mut Renderer,
    scene: &Scene,
    env: Option<&Environment>,
    s: &RenderSettings,
    spp: u32,
) -> Result<Frame, ReportError> {
    let a = Accumulation {
        spp,
        filter: PixelFilter::Box,
        progress: false,
    };
    Ok(render_accumulated(r, scene, env, s, &a)?)
}

/// A scene's heading: the reference's time, its regions, the columns.
fn scene_header(
    out: &mut dyn Write,
    name: &str,
    reference_s: f64,
    [lit, penumbra, umbra]: [usize; 3],
) -> std::io::Result<()> {
    writeln!(
        out,
        "### {name}\n\nReference {reference_s:.1} s; pixels lit {lit}, penumbra {penumbra}, umbra {umbra}.\n"
    )?;
    writeln!(
        out,
        "| samples x rays, filter | time (s) | denoise pass (ms) | penumbra noise | penumbra mean abs error | penumbra RMS error | penumbra mean error | lit mean abs error | umbra mean abs error | on the front |"
    )?;
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|")
}

/// One row's measures: the row, wall seconds, the denoise pass's ms, and
/// [`measure`]'s per-region figures.
type Measured = (Row, f64, f64, [[f64; 4]; 3]);

/// A scene's rows, each marked whether it is on the scene's front.
fn write_rows(
    out: &mut dyn Write,
    name: &str,
    json: bool,
    measured: &[Measured],
) -> std::io::Result<()> {
    // The front of time against the penumbra's mean absolute error: no
    // other row is both faster and closer (one run's wall times).
    let on_front = |k: usize| {
        let (t, e) = (measured[k].1, measured[k].3[1][3]);
        !measured
            .iter()
            .any(|m| m.1 <= t && m.3[1][3] <= e && (m.1 < t || m.3[1][3] < e))
    };
    for (k, (row, seconds, denoise_ms, [lit, pen, umbra])) in measured.iter().enumerate() {
        let front = on_front(k);
        if json {
            writeln!(
                out,
                "{}",
                serde_json::json!({"scene": name, "spp": row.spp, "rays": row.rays, "denoise": row.denoise.to_string(), "seconds": seconds, "denoise_ms": denoise_ms, "penumbra_noise": pen[0], "penumbra_abs_error": pen[3], "penumbra_rms_error": pen[1], "penumbra_mean_error": pen[2], "lit_abs_error": lit[3], "umbra_abs_error": umbra[3], "on_front": front})
            )?;
        } else {
            writeln!(
                out,
                "| {} | {seconds:.2} | {denoise_ms:.1} | {:.4} | {:.4} | {:.4} | {:+.4} | {:.4} | {:.4} | {} |",
                row.label(),
                pen[0],
                pen[3],
                pen[1],
                pen[2],
                lit[3],
                umbra[3],
                if front { "yes" } else { "" }
            )?;
        }
    }
    Ok(())
}

/// Prints the table (Markdown, or with `json` one object per row).
pub fn denoise_table(
    size: (u32, u32),
    json: bool,
    validation: bool,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let (gpu, mut renderer) = crate::report::device(validation)?;
    let base = super::render_defaults(size);
    if !json {
        writeln!(
            out,
            "\n## Denoising the ratio: noise and error by region against 4 x rt:256, {}x{}\n",
            size.0, size.1
        )?;
    }
    for (name, scene) in super::default_scenes()? {
        let env = match &scene.environment {
            Some(e) => Some(e.load(Cache::from_env())?),
            None => None,
        };
        let env = env.as_ref();
        let with = |spp_rays: u32, seed: u32, denoise: Denoise| RenderSettings {
            shadows: Shadows::Rt(spp_rays),
            seed,
            denoise,
            ..base.clone()
        };
        let t = Instant::now();
        let reference = accumulated(&mut renderer, &scene, env, &with(256, 1, Denoise::Off), 4)?;
        let reference_s = t.elapsed().as_secs_f64();
        let unshadowed = RenderSettings {
            shadows: Shadows::Off,
            ..with(256, 1, Denoise::Off)
        };
        let unshadowed = accumulated(&mut renderer, &scene, env, &unshadowed, 4)?;
        let region = regions(&reference, &unshadowed);
        let count = |k| region.iter().filter(|&&r| r == Some(k)).count();
        if !json {
            let count = [0, 1, 2].map(count);
            scene_header(out, name, reference_s, count)?;
        }
        let mut measured = Vec::new();
        for row in rows() {
            // Seeds 1 and 1001: no sample of one is a sample of the other.
            let b = accumulated(
                &mut renderer,
                &scene,
                env,
                &with(row.rays, 1001, row.denoise),
                row.spp,
            )?;
            let t = Instant::now();
            let a = accumulated(
                &mut renderer,
                &scene,
                env,
                &with(row.rays, 1, row.denoise),
                row.spp,
            )?;
            let seconds = t.elapsed().as_secs_f64();
            // The last sample's denoise pass: the only one that filters.
            let denoise_ms = a.timings.map_or(f64::NAN, |t| t.denoise_ms);
            measured.push((
                row,
                seconds,
                denoise_ms,
                measure(&a, &b, &reference, &region),
            ));
        }
        write_rows(out, name, json, &measured)?;
        if !json {
            writeln!(out)?;
        }
        super::validated(&gpu)?;
    }
    Ok(())
}
