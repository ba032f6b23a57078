//! Sub-pixel accumulation (`render --spp N`; docs/rendering.md, "Samples
//! per pixel"): `N` frames, each with its camera moved by a sub-pixel
//! offset and its own seed, averaged in linear radiance in the HDR target
//! (the renderer's running mean, [`RenderSettings::accumulate`]). The
//! offsets are the R2 sequence (Roberts 2018, the plastic number's
//! rank-1 lattice) turned so that sample 0 lies at the pixel centre, drawn
//! through the reconstruction filter's inverse distribution per axis: the
//! average of equally weighted samples so drawn is the filter-weighted
//! mean over the pixel's neighbourhood (filter importance sampling,
//! Ernst, Stamminger and Greiner 2006). The last frame rendered is sample
//! 0, so the AOVs read back with it are the G-buffer at pixel centres.

use super::{Frame, RenderError, RenderSettings, Renderer};
use crate::env::Environment;
use crate::scene::Scene;

pub use crate::pixel_filter::{PixelFilter, r2_pixel_point};

/// How a sub-pixel accumulation goes: the samples per pixel, the filter,
/// and whether it reports its progress.
#[derive(Clone, Copy, Debug)]
pub struct Accumulation {
    pub spp: u32,
    pub filter: PixelFilter,
    /// Print progress on stderr once a render has taken two seconds.
    pub progress: bool,
}

/// `s`'s frame as the mean of `a.spp` jittered frames: sample `j` has
/// offset `a.filter.subpixel_offset(j)` and seed `s.seed + j`, so that its
/// shadow rays and Monte Carlo samples are new; with one sample this is
/// `renderer.render(s)` exactly. The frame returned is the last one, sample
/// 0 (pixel centres, `s`'s seed), with the mean image and the AOVs of its
/// G-buffer; its timings are that frame's.
pub fn render_accumulated(
    renderer: &mut Renderer,
    scene: &Scene,
    env: Option<&Environment>,
    s: &RenderSettings,
    a: &Accumulation,
) -> Result<Frame, RenderError> {
    if a.spp <= 1 {
        return renderer.render(scene, env, s);
    }
    if s.readback.gbuffer && !renderer.independent_blend() {
        return Err(RenderError::Unsupported(
            "accumulating samples with AOVs needs independentBlend, which this device lacks: \
             render one sample (--spp 1) with --aov"
                .into(),
        ));
    }
    let start = std::time::Instant::now();
    // On a terminal one line rewritten twice a second; in a log a line
    // every five seconds.
    use std::io::IsTerminal;
    let tty = std::io::stderr().is_terminal();
    let every = if tty { 0.5 } else { 5.0 };
    let mut shown = None;
    let mut frame = None;
    for i in 0..a.spp {
        // Sample 0 last: its frame's AOVs are read at pixel centres.
        let j = (i + 1) % a.spp;
        let last = i + 1 == a.spp;
        let sample = RenderSettings {
            seed: s.seed.wrapping_add(j),
            jitter: a.filter.subpixel_offset(j),
            accumulate: Some(i),
            readback: if last {
                s.readback
            } else {
                super::Readback {
                    ldr: false,
                    hdr: false,
                    // The same variant every frame (no second compile).
                    gbuffer: s.readback.gbuffer,
                }
            },
            ..s.clone()
        };
        frame = Some(renderer.render(scene, env, &sample)?);
        let t = start.elapsed().as_secs_f64();
        if a.progress && t > 2.0 && shown.is_none_or(|at| t - at >= every || last) {
            let left = t / (i + 1) as f64 * (a.spp - i - 1) as f64;
            let text = format!(
                "closedlight: {}/{} samples, {t:.1} s, about {left:.0} s left",
                i + 1,
                a.spp
            );
            if tty {
                eprint!("\r{text}   ");
            } else {
                eprintln!("{text}");
            }
            shown = Some(t);
        }
    }
    if tty && shown.is_some() {
        eprintln!();
    }
    Ok(frame.expect("spp > 1 frames rendered"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample 0 is the pixel centre; the offsets stay within the filter's
    /// support; their mean is the centre and their distribution the
    /// filter's (the fraction within half a pixel: 1 for the box, 3/4 for
    /// the tent's marginal, per axis), to the R2 lattice's discrepancy at
    /// 4096 points (within 1e-3).
    #[test]
    fn offsets_follow_the_filter() {
        for (f, radius, inner) in [(PixelFilter::Box, 0.5, 1.0), (PixelFilter::Tent, 1.0, 0.75)] {
            assert_eq!(f.subpixel_offset(0), [0.0, 0.0]);
            let n = 4096;
            let mut mean = [0.0; 2];
            let mut within = [0usize; 2];
            for k in 0..n {
                let o = f.subpixel_offset(k);
                for a in 0..2 {
                    assert!(o[a].abs() <= radius, "{f} {k}: {o:?}");
                    mean[a] += o[a] / n as f64;
                    within[a] += (o[a].abs() < 0.5) as usize;
                }
            }
            for a in 0..2 {
                assert!(mean[a].abs() < 1e-3, "{f}: mean {mean:?}");
                let frac = within[a] as f64 / n as f64;
                assert!(
                    (frac - inner).abs() < 1e-3,
                    "{f}: {frac} within half a pixel"
                );
            }
            assert_eq!(f.to_string().parse::<PixelFilter>(), Ok(f));
        }
        assert!("gauss".parse::<PixelFilter>().is_err());
    }

    /// An edge's coverage converges as the sequence promises: each
    /// coordinate is a Kronecker sequence, whose star discrepancy (the
    /// worst error of the share of samples below any cut) falls as
    /// `log N / N`; here at most `(1 + ln N) / N` for N = 16 to 4096
    /// (measured 2.0/N to 4.3/N, the largest at 4096), so a box-filtered
    /// edge pixel is within that of its coverage.
    #[test]
    fn edges_converge_as_one_over_n() {
        for n in [16u32, 64, 256, 1024, 4096] {
            for axis in 0..2 {
                let mut u: Vec<f64> = (0..n).map(|k| r2_pixel_point(k)[axis]).collect();
                u.sort_by(f64::total_cmp);
                let nf = n as f64;
                let d = u
                    .iter()
                    .enumerate()
                    .map(|(i, &p)| ((i + 1) as f64 / nf - p).max(p - i as f64 / nf))
                    .fold(0.0, f64::max);
                let bound = (1.0 + nf.ln()) / nf;
                assert!(
                    d <= bound,
                    "N = {n}, axis {axis}: D* = {d} = {} / N",
                    d * nf
                );
            }
        }
    }

    /// The tent's inverse distribution inverts its distribution
    /// `F(x) = (1 + x)^2 / 2` below 0, `1 - (1 - x)^2 / 2` above.
    #[test]
    fn the_tents_inverse_cdf_inverts_its_cdf() {
        for i in 0..=100 {
            let x = -1.0 + 0.02 * i as f64;
            let f = if x < 0.0 {
                (1.0 + x).powi(2) / 2.0
            } else {
                1.0 - (1.0 - x).powi(2) / 2.0
            };
            assert!((PixelFilter::Tent.inverse_cdf(f) - x).abs() < 1e-12, "{x}");
        }
    }
}
