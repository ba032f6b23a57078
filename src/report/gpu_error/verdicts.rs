//! The paper's claims as verdicts, one claim per function: Fig. 4 (the
//! Lambertian model's PSNR against `d^2/A`), Table II (the paper's DCT on
//! each map), Fig. 5 (the DCT against SH and Monte Carlo).

use super::paper::{Fig4Row, Fig5, Fig5Point, MC_TRUTH, Table2Row, Verdict};
use crate::shading::DistanceModel;
use crate::technique::EnvMethod;

/// The paper's two DCT models (Table II's rows; the parameter is unused).
pub(super) const PAPER_DCT: [EnvMethod; 2] = [
    EnvMethod::DctPaper(DistanceModel::Centre, 1),
    EnvMethod::DctPaper(DistanceModel::Mean, 1),
];

/// Fig. 4: saturation PSNR over 33 dB at every `d^2/A`.
pub(super) fn fig4_saturation(mean: &[&Fig4Row]) -> Verdict {
    let first = mean[0];
    let min_s = mean.iter().map(|r| r.vs_mc.s).fold(f64::INFINITY, f64::min);
    Verdict {
        experiment: "Fig. 4".into(),
        claim: "saturation PSNR over 33 dB even at small d^2/A (against MC with 1000+ samples)"
            .into(),
        ours: format!(
            "lambert-paper-mean: {:.1} dB at d^2/A = {} against MC-{MC_TRUTH} ({:.1} dB against the exact image); lowest {:.1} dB",
            first.vs_mc.s, first.d2a, first.vs_exact.s, min_s
        ),
        holds: min_s >= 33.0,
    }
}

/// Fig. 4: PSNR rises sharply with `d^2/A` to about 40 dB.
pub(super) fn fig4_rise(mean: &[&Fig4Row]) -> Verdict {
    let (first, last) = (mean[0], mean[mean.len() - 1]);
    // Where the model first reaches 40 dB (within 2 dB), against MC.
    let reach = mean.iter().find(|r| r.vs_mc.s >= 38.0);
    Verdict {
        experiment: "Fig. 4".into(),
        claim: "saturation PSNR increases sharply with d^2/A to about 40 dB".into(),
        ours: match reach {
            Some(r) => format!(
                "{:.1} dB at d^2/A = {} against MC-{MC_TRUTH}, {:.1} dB at d^2/A = {} ({:.1} dB against the exact image)",
                first.vs_mc.s, first.d2a, r.vs_mc.s, r.d2a, r.vs_exact.s
            ),
            None => format!(
                "{:.1} to {:.1} dB against MC-{MC_TRUTH} over d^2/A = {} to {}",
                first.vs_mc.s, last.vs_mc.s, first.d2a, last.d2a
            ),
        },
        holds: reach.is_some_and(|r| r.d2a > first.d2a),
    }
}

/// Fig. 4: and stays about stable past where it reaches 38 dB.
pub(super) fn fig4_stable(mean: &[&Fig4Row]) -> Option<Verdict> {
    let (first, last) = (mean[0], mean[mean.len() - 1]);
    let reach = mean.iter().find(|r| r.vs_mc.s >= 38.0);
    let r = reach.filter(|r| r.d2a < last.d2a)?;
    Some(Verdict {
        experiment: "Fig. 4".into(),
        claim: "and remains approximately stable thereafter".into(),
        ours: format!(
            "from {:.1} dB at d^2/A = {} it keeps rising to {:.1} dB at {} against MC-{MC_TRUTH} ({:.1} dB against the exact image; MC-{MC_TRUTH} itself is {:.1} dB from exact there, {:.1} dB at d^2/A = {}): a flat curve would be the ground truth's noise, not the model",
            r.vs_mc.s,
            r.d2a,
            last.vs_mc.s,
            last.d2a,
            last.vs_exact.s,
            last.mc_vs_exact.s,
            first.mc_vs_exact.s,
            first.d2a
        ),
        holds: last.vs_mc.s - r.vs_mc.s <= 6.0,
    })
}

/// Fig. 4: no hue or intensity error at any `d^2/A`.
pub(super) fn fig4_hue_intensity(mean: &[&Fig4Row]) -> Verdict {
    let first = mean[0];
    let min_i = mean
        .iter()
        .map(|r| r.vs_exact.i.min(r.vs_exact.h))
        .fold(f64::INFINITY, f64::min);
    Verdict {
        experiment: "Fig. 4".into(),
        claim: "0% error in hue and intensity, independent of d^2/A".into(),
        ours: format!(
            "lowest hue or intensity PSNR against the exact image {min_i:.1} dB (at d^2/A = {}: H {:.1} dB, I {:.1} dB)",
            first.d2a, first.vs_exact.h, first.vs_exact.i
        ),
        holds: min_i >= 60.0,
    }
}

/// Table II: the paper's relative error and SNR for `fam` on `map`.
pub(super) fn table2_error(map: &str, fam: &str, best: &Table2Row) -> Verdict {
    Verdict {
        experiment: "Table II".into(),
        claim: format!(
            "{map}: relative error 0.0075% (R, G) and 0.0049% (B); SNR 42.5 dB (H), 55.0 dB (S) ({fam})"
        ),
        ours: format!(
            "lowest relative error over K {:.3} ({:.1}%) at K = {}, SNR {:.1} dB, S SNR {:.1} dB",
            best.rel_exact,
            100.0 * best.rel_exact,
            best.k,
            best.snr_exact,
            best.snr_s_exact
        ),
        holds: best.rel_exact <= 7.5e-4,
    }
}

/// Table II: one coefficient per face already reaches the error's floor.
pub(super) fn table2_one_coefficient(
    map: &str,
    fam: &str,
    k1: &Table2Row,
    best: &Table2Row,
) -> Verdict {
    Verdict {
        experiment: "Table II".into(),
        claim: format!(
            "{map}: one coefficient per face already reaches the lower bound of the error ({fam})"
        ),
        ours: format!(
            "K = 1: relative error {:.3} (SNR {:.1} dB); lowest {:.3} at K = {} (SNR {:.1} dB); against MC-{MC_TRUTH}: {:.3} at K = 1",
            k1.rel_exact, k1.snr_exact, best.rel_exact, best.k, best.snr_exact, k1.rel_mc
        ),
        holds: k1.rel_exact <= 1.1 * best.rel_exact,
    }
}

/// Fig. 5: `fam` against the nearest SH order at matched coefficient count
/// and matched GPU time; `None` if no point of `fam` has an SH match.
pub(super) fn fig5_vs_sh(f: &Fig5, fam: &str) -> Option<Verdict> {
    let (mut wins_n, mut wins_t, mut n) = (0, 0, 0);
    let mut worst = String::new();
    for d in f.points.iter().filter(|p| p.family == fam) {
        let sh = |key: &dyn Fn(&Fig5Point) -> f64| {
            f.points
                .iter()
                .filter(|p| p.family == EnvMethod::Sh(0).technique().name())
                .min_by(|a, b| key(a).total_cmp(&key(b)))
        };
        let by_count = sh(&|p| ((p.count as f64) / d.count as f64).ln().abs());
        let by_time = sh(&|p| (p.gpu_ms / d.gpu_ms).ln().abs());
        let (Some(c), Some(t)) = (by_count, by_time) else {
            continue;
        };
        n += 1;
        wins_n += usize::from(d.rel_rms < c.rel_rms);
        wins_t += usize::from(d.rel_rms < t.rel_rms);
        if worst.is_empty() && d.rel_rms >= t.rel_rms {
            worst = format!(
                "; e.g. {} {:.2e} against {} {:.2e} at {:.1} vs {:.1} ms",
                d.method, d.rel_rms, t.method, t.rel_rms, d.gpu_ms, t.gpu_ms
            );
        }
    }
    if n == 0 {
        return None;
    }
    Some(Verdict {
        experiment: "Fig. 5".into(),
        claim: format!(
            "{}: the DCT ({fam}) is more accurate than spherical harmonics",
            f.scene
        ),
        ours: format!(
            "{fam} beats the nearest SH order in {wins_n} of {n} K at matched coefficient count and in {wins_t} of {n} at matched GPU time{worst}"
        ),
        holds: wins_n == n && wins_t == n,
    })
}

/// Fig. 5: an order of magnitude or more in time over Monte Carlo at the
/// same error, at K = 1 (the sweep's range beside it).
pub(super) fn fig5_vs_mc(f: &Fig5, fam: &str) -> Option<Verdict> {
    // Against Monte Carlo: the cheapest env-mc at least as
    // accurate, or (none in the sweep) the largest N as a bound.
    let mc: Vec<&Fig5Point> = f
        .points
        .iter()
        .filter(|p| EnvMethod::Mc(1).technique().name() == p.family)
        .collect();
    let mut speedups = Vec::new();
    for d in f.points.iter().filter(|p| p.family == fam) {
        let matched = mc
            .iter()
            .filter(|m| m.rel_rms <= d.rel_rms)
            .min_by(|a, b| a.gpu_ms.total_cmp(&b.gpu_ms));
        let (t, bound) = match matched {
            Some(m) => (m.gpu_ms, ""),
            None => match mc.iter().max_by_key(|m| m.count) {
                Some(m) => (m.gpu_ms, ">"),
                None => continue,
            },
        };
        speedups.push((t / d.gpu_ms, bound, d.method.clone()));
    }
    let pick = |better: fn(f64, f64) -> bool| {
        speedups
            .iter()
            .fold(None::<&(f64, &str, String)>, |best, x| match best {
                Some(b) if !better(x.0, b.0) => Some(b),
                _ => Some(x),
            })
    };
    let k1 = speedups.iter().find(|x| x.2.ends_with(":1"));
    let (Some(lo), Some(hi), Some(k1)) = (pick(|a, b| a < b), pick(|a, b| a > b), k1) else {
        return None;
    };
    Some(Verdict {
        experiment: "Fig. 5".into(),
        claim: format!(
            "{}: an order of magnitude or more in time over Monte Carlo at the same error ({fam})",
            f.scene
        ),
        ours: format!(
            "the cheapest env-mc as accurate takes {}{:.1}x the time of {} (K = 1); over K from {}{:.1}x ({}) to {}{:.1}x ({})",
            k1.1, k1.0, k1.2, lo.1, lo.0, lo.2, hi.1, hi.0, hi.2
        ),
        holds: k1.0 >= 10.0,
    })
}
