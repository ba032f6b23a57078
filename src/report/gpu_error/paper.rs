//! The paper's three experiments (its section IV), reproduced on the GPU
//! renders of `report gpu-error` and set beside what the paper states:
//! Fig. 4 (HSI PSNR of the Lambert model against `d^2/A`), Table II (the
//! DCT model on a Lambertian sphere against `K`) and Fig. 5 (DCT against SH
//! against Monte Carlo at matched coefficient count and GPU time). The
//! measures and the HSI conversion are docs/math.md section 10.1.

use super::verdicts::*;
use super::{ErrScene, Family, ResultRow, Row};
use crate::env::Environment;
use crate::render::Frame;
use crate::shading::DistanceModel;
use crate::technique::AreaMethod;
use crate::technique::EnvMethod;
use crate::technique::env::Coefficients;
use std::fmt::Write as _;

/// Monte Carlo samples of the paper-style ground truth ("more than 1000").
pub const MC_TRUTH: usize = 1024;

/// HSI of linear RGB: hue in turns `[0, 1)`, saturation `1 - min/I`,
/// intensity `(R + G + B) / 3` (Gonzalez and Woods' definition).
pub fn hsi(c: [f64; 3]) -> [f64; 3] {
    let [r, g, b] = c;
    let i = (r + g + b) / 3.0;
    let min = r.min(g).min(b);
    let s = if i > 0.0 { 1.0 - min / i } else { 0.0 };
    let num = 0.5 * ((r - g) + (r - b));
    let den = ((r - g) * (r - g) + (r - b) * (g - b)).sqrt();
    let theta = if den > 0.0 {
        (num / den).clamp(-1.0, 1.0).acos()
    } else {
        0.0
    };
    let h = if b > g {
        std::f64::consts::TAU - theta
    } else {
        theta
    };
    [h / std::f64::consts::TAU, s, i]
}

/// PSNR in dB per HSI channel of `x` against `r` over covered pixels:
/// peak the reference's largest S and I, 1 turn for H; hue differences
/// wrapped, and left out where the reference is grey (S < 1e-6).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct HsiPsnr {
    pub h: f64,
    pub s: f64,
    pub i: f64,
}

fn psnr(peak: f64, mse: f64) -> f64 {
    if mse > 0.0 {
        10.0 * (peak * peak / mse).log10()
    } else {
        f64::INFINITY
    }
}

pub fn hsi_psnr(x: &[[f64; 3]], r: &[[f64; 3]]) -> HsiPsnr {
    let (mut se, mut n, mut nh) = ([0.0f64; 3], 0usize, 0usize);
    let mut peak = [1.0f64, 0.0, 0.0];
    for (a, b) in x.iter().zip(r) {
        let (ha, hb) = (hsi(*a), hsi(*b));
        peak[1] = peak[1].max(hb[1]);
        peak[2] = peak[2].max(hb[2]);
        if hb[1] >= 1e-6 {
            let d = (ha[0] - hb[0]).abs();
            let d = d.min(1.0 - d);
            se[0] += d * d;
            nh += 1;
        }
        se[1] += (ha[1] - hb[1]).powi(2);
        se[2] += (ha[2] - hb[2]).powi(2);
        n += 1;
    }
    HsiPsnr {
        h: psnr(peak[0], se[0] / nh.max(1) as f64),
        s: psnr(peak[1], se[1] / n.max(1) as f64),
        i: psnr(peak[2], se[2] / n.max(1) as f64),
    }
}

/// Pooled relative error `sqrt(sum |x - r|^2 / sum |r|^2)` over RGB and
/// SNR `10 log10(sum r^2 / sum (x - r)^2)` dB (docs/math.md section 10).
pub fn pooled(x: &[[f64; 3]], r: &[[f64; 3]]) -> (f64, f64) {
    let (mut e2, mut r2) = (0.0, 0.0);
    for (a, b) in x.iter().zip(r) {
        for c in 0..3 {
            e2 += (a[c] - b[c]).powi(2);
            r2 += b[c] * b[c];
        }
    }
    (
        (e2 / r2).sqrt(),
        if e2 > 0.0 {
            10.0 * (r2 / e2).log10()
        } else {
            f64::INFINITY
        },
    )
}

/// One row of Fig. 4.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Fig4Row {
    pub d2a: f64,
    pub method: String,
    pub vs_exact: HsiPsnr,
    pub vs_mc: HsiPsnr,
    /// The Monte Carlo ground truth itself against the exact image.
    pub mc_vs_exact: HsiPsnr,
}

/// One row of Table II.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Table2Row {
    pub map: String,
    pub method: String,
    pub family: String,
    pub k: usize,
    pub rel_exact: f64,
    pub snr_exact: f64,
    pub snr_s_exact: f64,
    pub rel_mc: f64,
    pub snr_mc: f64,
    /// The Monte Carlo ground truth against the exact image.
    pub mc_rel_exact: f64,
}

/// One method of Fig. 5: its coefficient (or sample) count, time, error.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Fig5Point {
    pub method: String,
    pub family: String,
    /// Coefficients per channel (DCT `6 K^2`, SH `(L+1)^2`, irradiance map
    /// `6 R^2`) or samples per pixel (MC).
    pub count: usize,
    pub gpu_ms: f64,
    pub rel_rms: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Fig5 {
    pub scene: String,
    pub points: Vec<Fig5Point>,
}

/// A claim of the paper, our figure and whether it holds.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    pub experiment: String,
    pub claim: String,
    pub ours: String,
    pub holds: bool,
}

#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PaperResults {
    pub fig4: Vec<Fig4Row>,
    pub table2: Vec<Table2Row>,
    pub fig5: Vec<Fig5>,
    pub verdicts: Vec<Verdict>,
}

/// The covered pixels' HDR values of `frame`, and the reference's.
fn covered(frame: &Frame, r: &[[f64; 3]]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    (0..frame.beauty.len())
        .filter(|&i| frame.position[i][3] == 1.0)
        .map(|i| {
            let b = frame.beauty[i];
            ([b[0] as f64, b[1] as f64, b[2] as f64], r[i])
        })
        .unzip()
}

/// The parameter after `:` of a method name (`dct:4` -> 4).
fn param(method: &str) -> Option<usize> {
    method.split_once(':').and_then(|(_, p)| p.parse().ok())
}

/// Callback for a further reference of the current scene:
/// `(key, area method, environment method)`.
pub type MoreRefs<'a> =
    dyn FnMut(&str, Option<AreaMethod>, Option<(&Environment, EnvMethod)>) -> Vec<[f64; 3]> + 'a;

impl PaperResults {
    /// Takes what the experiments need from one rendered row.
    pub fn observe(
        &mut self,
        s: &ErrScene,
        row: &Row,
        frame: &Frame,
        exact: &[[f64; 3]],
        env: Option<&Environment>,
        more: &mut MoreRefs<'_>,
    ) {
        match s.family {
            Family::Plane
                if matches!(row.area, Some(AreaMethod::LambertPaper(_))) && !row.point =>
            {
                let truth = AreaMethod::McArea(MC_TRUTH);
                let mc = more(&truth.to_string(), Some(truth), None);
                let (x, r) = covered(frame, exact);
                let (_, m) = covered(frame, &mc);
                self.fig4.push(Fig4Row {
                    d2a: s.param.unwrap_or(f64::NAN),
                    method: row.method.clone(),
                    vs_exact: hsi_psnr(&x, &r),
                    vs_mc: hsi_psnr(&x, &m),
                    mc_vs_exact: hsi_psnr(&m, &r),
                });
            }
            Family::SphereEnv
                if matches!(row.env, Some(EnvMethod::Dct(_) | EnvMethod::DctPaper(..))) =>
            {
                let Some(e) = env else { return };
                let truth = EnvMethod::Mc(MC_TRUTH);
                let mc = more(&truth.to_string(), None, Some((e, truth)));
                let (x, r) = covered(frame, exact);
                let (_, m) = covered(frame, &mc);
                let (rel_exact, snr_exact) = pooled(&x, &r);
                let (rel_mc, snr_mc) = pooled(&x, &m);
                let (mc_rel_exact, _) = pooled(&m, &r);
                self.table2.push(Table2Row {
                    map: s.name.trim_start_matches("sphere-").to_string(),
                    method: row.method.clone(),
                    family: row.family.to_string(),
                    k: param(&row.method).unwrap_or(0),
                    rel_exact,
                    snr_exact,
                    snr_s_exact: hsi_psnr(&x, &r).s,
                    rel_mc,
                    snr_mc,
                    mc_rel_exact,
                });
            }
            _ => {}
        }
    }

    /// Fig. 5 from the results, and the verdicts.
    pub fn finish(&mut self, results: &[ResultRow]) {
        let mut scenes: Vec<&str> = results
            .iter()
            .filter(|r| r.scene_family == Family::SphereEnv)
            .map(|r| r.scene.as_str())
            .collect();
        scenes.dedup();
        for scene in scenes {
            let points = results
                .iter()
                .filter(|r| r.scene == scene)
                .filter_map(|r| {
                    let p = param(&r.method)?;
                    let count = match crate::technique::env::find(&r.method_family)?.coefficients(p)
                    {
                        Coefficients::Count(c) => c,
                        Coefficients::Adaptive | Coefficients::None => return None,
                    };
                    Some(Fig5Point {
                        method: r.method.clone(),
                        family: r.method_family.clone(),
                        count,
                        gpu_ms: r.gpu_ms,
                        rel_rms: r.error.rel_rms,
                    })
                })
                .collect();
            self.fig5.push(Fig5 {
                scene: scene.to_string(),
                points,
            });
        }
        self.verdicts = self.judge();
    }

    fn judge(&self) -> Vec<Verdict> {
        let mut v = Vec::new();
        // Fig. 4: the paper's model is the mean-distance one.
        let mean: Vec<&Fig4Row> = self
            .fig4
            .iter()
            .filter(|r| r.method == AreaMethod::LambertPaper(DistanceModel::Mean).to_string())
            .collect();
        if !mean.is_empty() {
            v.push(fig4_saturation(&mean));
            v.push(fig4_rise(&mean));
            v.extend(fig4_stable(&mean));
            v.push(fig4_hue_intensity(&mean));
        }
        // Table II, per map and paper model.
        let mut maps: Vec<&str> = self.table2.iter().map(|r| r.map.as_str()).collect();
        maps.dedup();
        for map in maps {
            for fam in PAPER_DCT {
                let rows: Vec<&Table2Row> = self
                    .table2
                    .iter()
                    .filter(|r| r.map == map && r.family == fam.technique().name())
                    .collect();
                let Some(k1) = rows.iter().find(|r| r.k == 1) else {
                    continue;
                };
                let best = rows
                    .iter()
                    .min_by(|a, b| a.rel_exact.total_cmp(&b.rel_exact))
                    .expect("non-empty");
                let fam = fam.technique().name();
                v.push(table2_error(map, fam, best));
                v.push(table2_one_coefficient(map, fam, k1, best));
            }
        }
        // Fig. 5, per scene: the paper's DCT (centre) and ours against SH
        // and Monte Carlo.
        for f in &self.fig5 {
            for fam in [
                EnvMethod::DctPaper(DistanceModel::Centre, 1),
                EnvMethod::Dct(1),
            ] {
                let fam = fam.technique().name();
                let Some(sh) = fig5_vs_sh(f, fam) else {
                    continue;
                };
                v.extend(fig5_vs_mc(f, fam));
                v.push(sh);
            }
        }
        v
    }

    /// The experiments' tables and verdicts for `report.md`.
    pub fn markdown(&self) -> String {
        let mut m = String::new();
        let _ = writeln!(m, "## The paper's experiments (its section IV)\n");
        let _ = writeln!(
            m,
            "### Fig. 4: the Lambert model against d^2/A, HSI PSNR\n\nA Lambertian plane under an orange and a teal unit square at height h, h^2/A = d^2/A (one colour would leave hue and saturation independent of the kernel; these two make the saturation depend on the ratio of their irradiances everywhere). PSNR in dB per HSI channel against the exact image (`lambert-exact` in f64) and against Monte Carlo with {MC_TRUTH} area samples per light and pixel, as the paper's ground truth; the last columns are that Monte Carlo image against the exact one. The paper reports the saturation PSNR of its model rising from ~33 dB at small d^2/A to ~40 dB.\n"
        );
        let _ = writeln!(
            m,
            "| d^2/A | method | S vs exact | S vs MC | H vs exact | I vs exact | I vs MC | MC: S, I vs exact |\n|---|---|---|---|---|---|---|---|"
        );
        for r in &self.fig4 {
            let _ = writeln!(
                m,
                "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1}, {:.1} |",
                r.d2a,
                r.method,
                r.vs_exact.s,
                r.vs_mc.s,
                r.vs_exact.h,
                r.vs_exact.i,
                r.vs_mc.i,
                r.mc_vs_exact.s,
                r.mc_vs_exact.i
            );
        }
        let _ = writeln!(
            m,
            "\n### Table II: a Lambertian sphere under each map, the DCT model against K\n\nRelative error `sqrt(sum |x - r|^2 / sum |r|^2)` over RGB and SNR in dB, against `env-reference` (exact over the cube's texels) and against Monte Carlo with {MC_TRUTH} cosine-weighted samples per pixel (the paper's ground truth). The paper's claim: one coefficient per face already reaches the lower bound of the error.\n"
        );
        let _ = writeln!(
            m,
            "| map | method | rel. error | SNR dB | S SNR dB | vs MC: rel. error | vs MC: SNR dB | MC vs exact |\n|---|---|---|---|---|---|---|---|"
        );
        for r in &self.table2 {
            let _ = writeln!(
                m,
                "| {} | {} | {:.2e} | {:.1} | {:.1} | {:.2e} | {:.1} | {:.2e} |",
                r.map,
                r.method,
                r.rel_exact,
                r.snr_exact,
                r.snr_s_exact,
                r.rel_mc,
                r.snr_mc,
                r.mc_rel_exact
            );
        }
        let _ = writeln!(
            m,
            "\n### Fig. 5: DCT against SH against Monte Carlo\n\nOn the Lambertian sphere: coefficients per channel (DCT 6K^2, SH (L+1)^2, irradiance map 6R^2) or samples per pixel (MC), lighting-pass GPU time, and `rel_rms` against `env-reference`. Sorted by GPU time.\n"
        );
        for f in &self.fig5 {
            let _ = writeln!(
                m,
                "#### {}\n\n| method | count | GPU ms | rel_rms |\n|---|---|---|---|",
                f.scene
            );
            let mut pts: Vec<&Fig5Point> = f.points.iter().collect();
            pts.sort_by(|a, b| a.gpu_ms.total_cmp(&b.gpu_ms));
            for p in pts {
                let _ = writeln!(
                    m,
                    "| {} | {} | {:.2} | {:.2e} |",
                    p.method, p.count, p.gpu_ms, p.rel_rms
                );
            }
            m.push('\n');
        }
        let _ = writeln!(
            m,
            "### The paper's claims and ours\n\n| experiment | claim | ours | holds |\n|---|---|---|---|"
        );
        for v in &self.verdicts {
            let _ = writeln!(
                m,
                "| {} | {} | {} | {} |",
                v.experiment,
                v.claim,
                v.ours,
                if v.holds { "yes" } else { "no" }
            );
        }
        m.push('\n');
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hsi_of_primaries_and_grey() {
        // Red: hue 0, saturation 1; green 1/3 turn; blue 2/3; grey S = 0.
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|c| (a[c] - b[c]).abs() < 1e-12);
        assert!(close(hsi([1.0, 0.0, 0.0]), [0.0, 1.0, 1.0 / 3.0]));
        assert!(close(hsi([0.0, 1.0, 0.0]), [1.0 / 3.0, 1.0, 1.0 / 3.0]));
        assert!(close(hsi([0.0, 0.0, 1.0]), [2.0 / 3.0, 1.0, 1.0 / 3.0]));
        assert!(close(hsi([0.5, 0.5, 0.5]), [0.0, 0.0, 0.5]));
    }

    #[test]
    fn a_scaled_image_keeps_hue_and_saturation() {
        // One light's Lambert render is colour x scalar kernel: only I moves.
        let r: Vec<[f64; 3]> = (0..50).map(|k| [0.9, 0.5, 0.2 + 0.01 * k as f64]).collect();
        let x: Vec<[f64; 3]> = r.iter().map(|c| c.map(|v| v * 1.1)).collect();
        let p = hsi_psnr(&x, &r);
        assert!(p.h > 200.0 && p.s > 200.0, "{p:?}");
        assert!(p.i < 30.0, "{p:?}");
    }

    #[test]
    fn pooled_error_of_a_ten_percent_offset() {
        let r = vec![[1.0, 2.0, 3.0]; 10];
        let x: Vec<[f64; 3]> = r.iter().map(|c| c.map(|v| v * 1.1)).collect();
        let (rel, snr) = pooled(&x, &r);
        assert!((rel - 0.1).abs() < 1e-12 && (snr - 20.0).abs() < 1e-9);
    }
}
