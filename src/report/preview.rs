//! `report preview`: what the preview's frame budget buys and costs
//! (docs/results.md, "The preview's frame budget"). Per bundled scene at
//! `view`'s default methods, offscreen, in a `W x H` window:
//!
//! - moving: frames rendered as `view --target-fps F` renders them while
//!   the view moves (one sample at pixel centres, at `view`'s motion tier
//!   [`MOTION_ERROR`], at the size
//!   [`FrameBudget`] chooses from the GPU time of the frame before), until
//!   the size settles; their passes' GPU time, and their error against the
//!   converged still picture: the moving frame stretched to the window as
//!   the preview's blit stretches it (bilinear, edges clamped) against the
//!   mean of [`STILL_SAMPLES`] still samples, the relative RMS of
//!   luminance over the pixels a surface covers;
//! - the tier alone: a full-size frame at the motion tier, its passes'
//!   time against the still frame's and its error against that frame
//!   (one sample each at pixel centres, so the difference is the tier's);
//! - still: the wall time of 4 (`render`'s default) and
//!   [`STILL_SAMPLES`] accumulated samples at the window's size, and the
//!   error of 1 and 4 samples against [`STILL_SAMPLES`] (how far from
//!   converged the still view is after that many frames).
//!
//! The passes' time leaves out the present and the overlay (the window's
//! frame rate is lower); `view --frames N --orbit R --json` measures those.

use super::ReportError;
use crate::env::cache::Cache;
use crate::render::budget::{FrameBudget, MOTION_ERROR, motion_settings, parse_motion_error};
use crate::render::{
    Accumulation, Frame, PixelFilter, RenderSettings, Shadows, render_accumulated,
};
use std::io::Write;
use std::time::Instant;

/// The still samples the converged picture averages.
pub const STILL_SAMPLES: u32 = 16;

/// Moving frames rendered before the size is read (the budget settles in
/// two or three).
const MOVING_FRAMES: usize = 8;

/// Linear luminance (Rec. 709).
fn luminance(p: [f32; 4]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

/// `frame` stretched to `(w, h)` as a linear blit does: each target
/// pixel's centre mapped into the source, bilinear, edges clamped.
fn stretched(frame: &Frame, size: (u32, u32)) -> Vec<[f32; 4]> {
    stretch((frame.width, frame.height), &frame.beauty, size)
}

/// [`stretched`] on an image of `(sw, sh)` pixels.
fn stretch((sw, sh): (u32, u32), pixels: &[[f32; 4]], (w, h): (u32, u32)) -> Vec<[f32; 4]> {
    let at = |x: i64, y: i64| {
        let x = x.clamp(0, sw as i64 - 1) as usize;
        let y = y.clamp(0, sh as i64 - 1) as usize;
        pixels[y * sw as usize + x]
    };
    let (sw, sh) = (sw as f64, sh as f64);
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let u = (x as f64 + 0.5) * sw / w as f64 - 0.5;
            let v = (y as f64 + 0.5) * sh / h as f64 - 0.5;
            let (x0, y0) = (u.floor(), v.floor());
            let (fx, fy) = ((u - x0) as f32, (v - y0) as f32);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let mix = |a: [f32; 4], b: [f32; 4], t: f32| {
                std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t)
            };
            let top = mix(at(x0, y0), at(x0 + 1, y0), fx);
            let bottom = mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), fx);
            out.push(mix(top, bottom, fy));
        }
    }
    out
}

/// The relative RMS of luminance of `a` against `reference` over the
/// pixels a surface covers in `reference`.
fn rel_rms(a: &[[f32; 4]], reference: &Frame) -> f64 {
    let (mut sq, mut sum, mut n) = (0.0, 0.0, 0.0);
    for (p, r) in a.iter().zip(&reference.beauty) {
        if r[3] == 0.0 {
            continue;
        }
        let lr = luminance(*r);
        sq += (luminance(*p) - lr).powi(2);
        sum += lr;
        n += 1.0;
    }
    (sq / n).sqrt() / (sum / n)
}

/// `view`'s default methods at `size`, the HDR image read back.
fn view_defaults(size: (u32, u32)) -> RenderSettings {
    use crate::methods::defaults;
    let ok = "the defaults parse";
    RenderSettings {
        env_method: crate::technique::EnvMethod::parse_frame(defaults::VIEW_ENV).expect(ok),
        shadows: Shadows::parse_frame(defaults::VIEW_SHADOWS).expect(ok),
        ..super::render_defaults(size)
    }
}

/// Prints the table (Markdown, or with `json` one object per scene).
pub fn preview_table(
    size: (u32, u32),
    target_fps: f64,
    json: bool,
    validation: bool,
    out: &mut dyn Write,
) -> Result<(), ReportError> {
    let (gpu, mut renderer) = crate::report::device(validation)?;
    let base = view_defaults(size);
    let tier_p = parse_motion_error(MOTION_ERROR)
        .ok()
        .flatten()
        .expect("the default tier parses");
    let tier = motion_settings(&base, tier_p);
    if !json {
        writeln!(
            out,
            "\n## The preview's frame budget: {}x{}, target {target_fps} fps, view's default methods\n",
            size.0, size.1
        )?;
        writeln!(
            out,
            "| scene | moving size | moving passes (ms) | moving error | full-size frame (ms) | tier {MOTION_ERROR} full size (ms) | tier's error | 4 still samples (s) | {STILL_SAMPLES} still samples (s) | error after 1 | after 4 |"
        )?;
        writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    }
    for (name, scene) in super::default_scenes()? {
        let env = match &scene.environment {
            Some(e) => Some(e.load(Cache::from_env())?),
            None => None,
        };
        let env = env.as_ref();
        let accumulated = |r: &mut crate::render::Renderer, spp| {
            let a = Accumulation {
                spp,
                filter: PixelFilter::Box,
                progress: false,
            };
            render_accumulated(r, &scene, env, &base, &a)
        };
        // Warm: the variants compiled, the map's data made.
        let first = renderer.render(&scene, env, &base)?;
        let ms = |f: &Frame| f.timings.map_or(f64::NAN, |t| t.total_ms);
        // Interleaved, two each: the tier's cost against the still frame's.
        renderer.render(&scene, env, &tier)?;
        let (mut full, mut tiered) = (Vec::new(), Vec::new());
        let mut tier_frame = None;
        for _ in 0..2 {
            full.push(ms(&renderer.render(&scene, env, &base)?));
            let f = renderer.render(&scene, env, &tier)?;
            tiered.push(ms(&f));
            tier_frame = Some(f);
        }
        let full_ms = full.iter().copied().fold(f64::INFINITY, f64::min);
        let tier_ms = tiered.iter().copied().fold(f64::INFINITY, f64::min);
        let tier_error = rel_rms(&tier_frame.expect("rendered").beauty, &first);
        let t = Instant::now();
        let four = accumulated(&mut renderer, 4)?;
        let four_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let converged = accumulated(&mut renderer, STILL_SAMPLES)?;
        let converged_s = t.elapsed().as_secs_f64();
        let mut budget = FrameBudget::new(target_fps).with_motion_tier(Some(tier_p));
        let mut moving = first;
        let mut times = Vec::new();
        for _ in 0..MOVING_FRAMES {
            let (w, h) = budget.size(size.0, size.1);
            moving = renderer.render(
                &scene,
                env,
                &RenderSettings {
                    width: w,
                    height: h,
                    ..budget.moving(&base)
                },
            )?;
            let ms = moving.timings.map_or(f64::NAN, |t| t.total_ms);
            times.push(ms);
            budget.update(ms);
        }
        let moving_ms = super::spread(times[MOVING_FRAMES - 3..].to_vec()).0;
        let moving_error = rel_rms(&stretched(&moving, size), &converged);
        let (one, after4) = (
            rel_rms(&renderer.render(&scene, env, &base)?.beauty, &converged),
            rel_rms(&four.beauty, &converged),
        );
        let moving_size = (moving.width, moving.height);
        if json {
            writeln!(
                out,
                "{}",
                serde_json::json!({"scene": name, "width": size.0, "height": size.1, "target_fps": target_fps, "moving_width": moving_size.0, "moving_height": moving_size.1, "moving_passes_ms": moving_ms, "moving_error": moving_error, "full_frame_ms": full_ms, "tier": MOTION_ERROR, "tier_frame_ms": tier_ms, "tier_error": tier_error, "still4_s": four_s, "still_samples": STILL_SAMPLES, "still_s": converged_s, "error_after_1": one, "error_after_4": after4})
            )?;
        } else {
            writeln!(
                out,
                "| {name} | {}x{} | {moving_ms:.1} | {moving_error:.3} | {full_ms:.0} | {tier_ms:.0} | {tier_error:.1e} | {four_s:.2} | {converged_s:.2} | {one:.4} | {after4:.4} |",
                moving_size.0, moving_size.1
            )?;
        }
        super::validated(&gpu)?;
    }
    if !json {
        writeln!(
            out,
            "\nMoving error: the moving frame (at the motion tier {MOTION_ERROR}) stretched to the window against the mean of {STILL_SAMPLES} still samples (relative RMS of luminance over covered pixels); the tier's error: a full-size frame at the tier against the still frame's first sample; \"error after k\": k still samples against the mean. Times: GPU passes (timestamps) for frames (full-size: the least of two, interleaved), wall clock for the accumulated renders; one run."
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two texels stretched to four: each target centre mapped back into
    /// the source (-0.25, 0.25, 0.75, 1.25), the ends clamped.
    #[test]
    fn a_stretch_samples_at_the_mapped_centres() {
        let pixels = [[0.0, 0.0, 0.0, 1.0], [4.0, 8.0, 0.0, 1.0]];
        let got: Vec<f32> = stretch((2, 1), &pixels, (4, 1))
            .iter()
            .map(|p| p[0])
            .collect();
        assert_eq!(got, [0.0, 1.0, 3.0, 4.0]);
    }
}
