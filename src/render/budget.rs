//! The preview's frame-time budget (`view --target-fps F`,
//! docs/rendering.md, "The preview's frame budget"; `report preview`
//! measures it): while the view moves,
//! the frame renders at a fraction of the window's width and height,
//! chosen from the GPU time (the passes' timestamps) of the moving frame
//! before, and is stretched to the window by a bilinear blit; once the
//! view is still it renders at the window's size again and accumulates.
//! The pass costs are taken to grow with the pixels: each moving frame's
//! time over its scale squared is a sample of the full-size cost, the
//! samples are smoothed ([`SMOOTHING`]) so that a few milliseconds of
//! noise do not remake the targets, and the scale is the square root of
//! budget over that cost; measured frames correct what the model misses
//! (the shadow pass, fixed costs). The budget is the frame's period less
//! the rest of a moving frame (its wall-clock time less its passes',
//! [`FrameBudget::note_frame`]).

use super::RenderSettings;

/// The motion tier's default error level, as `view --motion-error` spells it.
pub const MOTION_ERROR: &str = "1e-2";

/// The tier the preview's `m` key steps to from `p`: off, `1e-1`,
/// `1e-2`, `1e-3`, off (a tier given as `1e-4` and below goes off).
pub fn next_motion_tier(p: Option<usize>) -> Option<usize> {
    match p {
        None => Some(1),
        Some(p) if p < 3 => Some(p + 1),
        Some(_) => None,
    }
}

/// `view --motion-error`: `0` (no tier: a moving frame keeps the still
/// frame's methods) or `1e-P`, `P` in 1 ..= 6 (the area budgets' levels),
/// returned as `P`.
pub fn parse_motion_error(s: &str) -> Result<Option<usize>, String> {
    let bad = || format!("--motion-error must be 0 or a power of ten 1e-1 .. 1e-6, got {s:?}");
    let x: f64 = s.trim().parse().map_err(|_| bad())?;
    if x == 0.0 {
        return Ok(None);
    }
    let p = -x.log10().round();
    if !(1.0..=6.0).contains(&p) || (x / 10f64.powf(-p) - 1.0).abs() > 1e-9 {
        return Err(bad());
    }
    Ok(Some(p as usize))
}

/// A moving frame's settings at the motion tier `1e-p` (`view
/// --motion-error`; docs/rendering.md, "The preview's frame budget"): the
/// area method by its family's error budget at `1e-p`
/// ([`crate::technique::AreaMethod::within`]: each light by the cheapest
/// form whose bound holds over the whole view, so a frame is within `1e-p`
/// of the exact method's by the budgets' measure), and ray-traced shadows
/// at one ray ([`crate::technique::shadows::Shadows::for_motion`]). The
/// environment's methods are kept: a budgeted one (`env-auto:EPS`) is
/// measured on the map at its own level, and the defaults are already the
/// cheapest per pixel.
pub fn motion_settings(s: &RenderSettings, p: usize) -> RenderSettings {
    RenderSettings {
        area_method: s.area_method.map(|m| m.within(p)),
        shadows: s.shadows.for_motion(),
        ..s.clone()
    }
}

/// The smallest fraction of the window's width and height a moving frame
/// renders at: below it the picture is too coarse to steer by.
pub const MIN_SCALE: f64 = 0.25;

/// Scales are multiples of this: the renderer remakes its targets when
/// the size changes, so the scale moves in steps, not every frame.
pub const SCALE_STEP: f64 = 1.0 / 16.0;

/// The share of a frame's time the renderer's passes may take until the
/// rest (the present, the overlay and the CPU's part of the frame) has
/// been measured ([`FrameBudget::note_frame`]).
pub const PASS_SHARE: f64 = 0.8;

/// The least share the passes keep however long the rest measures: past
/// it, a smaller frame cannot make up for the rest.
pub const MIN_PASS_SHARE: f64 = 0.5;

/// The weight of each new frame in the smoothed full-size cost: a frame
/// 15% off the mean moves it by 4%, one twice the mean by 25%.
pub const SMOOTHING: f64 = 0.25;

/// The scale of moving frames and the rate it aims at.
#[derive(Clone, Copy, Debug)]
pub struct FrameBudget {
    /// Frames a second (0: no budget, every frame at the window's size).
    pub target_fps: f64,
    /// The motion tier, `1e-P` as `P` (`None`: a moving frame keeps the
    /// still frame's methods).
    pub motion_p: Option<usize>,
    scale: f64,
    /// The smoothed passes' time of a full-size frame, ms.
    cost: Option<f64>,
    /// The smoothed time of a moving frame beyond its passes, ms.
    overhead: Option<f64>,
}

impl FrameBudget {
    pub fn new(target_fps: f64) -> Self {
        FrameBudget {
            target_fps,
            motion_p: None,
            scale: 1.0,
            cost: None,
            overhead: None,
        }
    }

    /// With the motion tier `1e-p` ([`motion_settings`]).
    pub fn with_motion_tier(self, p: Option<usize>) -> Self {
        FrameBudget {
            motion_p: p,
            ..self
        }
    }

    /// A moving frame's settings: the still frame's at the motion tier
    /// (the size is the caller's, [`FrameBudget::size`]); the still
    /// frame's without a budget (`--target-fps 0` turns both off).
    pub fn moving(&self, s: &RenderSettings) -> RenderSettings {
        match self.motion_p {
            Some(p) if self.target_fps > 0.0 => motion_settings(s, p),
            _ => s.clone(),
        }
    }

    /// The fraction of the window's width and height a moving frame renders at.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The passes' time a frame may take, ms (`None` without a budget):
    /// the frame's period less the measured rest of a moving frame, at
    /// least [`MIN_PASS_SHARE`] of it; [`PASS_SHARE`] of it before a
    /// frame has been measured.
    pub fn pass_budget_ms(&self) -> Option<f64> {
        (self.target_fps > 0.0).then(|| {
            let period = 1000.0 / self.target_fps;
            self.overhead.map_or(period * PASS_SHARE, |o| {
                (period - o).max(period * MIN_PASS_SHARE)
            })
        })
    }

    /// A moving frame took `frame_ms` of wall-clock time from the end of
    /// the frame before, `gpu_ms` of it in the passes (their timestamps):
    /// the rest, smoothed as the cost is, each sample at most one period
    /// (a stall, a pipeline compiled, moves it by a quarter period at
    /// most).
    pub fn note_frame(&mut self, frame_ms: f64, gpu_ms: f64) {
        if self.target_fps <= 0.0 || !(frame_ms.is_finite() && gpu_ms.is_finite()) {
            return;
        }
        let sample = (frame_ms - gpu_ms).clamp(0.0, 1000.0 / self.target_fps);
        self.overhead = Some(match self.overhead {
            Some(o) => o + SMOOTHING * (sample - o),
            None => sample,
        });
    }

    /// A moving frame rendered at the current scale took `gpu_ms` on the
    /// GPU: the scale for the next, a step down as soon as the smoothed
    /// cost is over budget, a step up only once a whole step and a half
    /// fits (so that it does not flip between two sizes).
    pub fn update(&mut self, gpu_ms: f64) {
        let Some(budget) = self.pass_budget_ms() else {
            self.scale = 1.0;
            return;
        };
        if gpu_ms.is_nan() || gpu_ms <= 0.0 {
            return;
        }
        let sample = gpu_ms / (self.scale * self.scale);
        let cost = match self.cost {
            Some(c) => c + SMOOTHING * (sample - c),
            None => sample,
        };
        self.cost = Some(cost);
        let ideal = (budget / cost).sqrt();
        let stepped = ((ideal / SCALE_STEP).floor() * SCALE_STEP).clamp(MIN_SCALE, 1.0);
        if stepped < self.scale || ideal >= self.scale + 1.5 * SCALE_STEP {
            self.scale = stepped.max(MIN_SCALE);
        }
    }

    /// The size a moving frame of a `width x height` window renders at.
    pub fn size(&self, width: u32, height: u32) -> (u32, u32) {
        let s = |n: u32| ((n as f64 * self.scale).round() as u32).clamp(1, n.max(1));
        (s(width), s(height))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motion_tier_loosens_the_area_budget_and_the_rays_alone() {
        // What each method becomes is its technique's (AreaMethod::within,
        // Shadows::for_motion, tested there); the tier takes both and
        // keeps the rest of the still frame's settings.
        let still = RenderSettings {
            area_method: crate::technique::AreaMethod::parse_frame(crate::methods::defaults::AREA)
                .unwrap(),
            shadows: crate::technique::shadows::Shadows::parse_frame(
                crate::methods::defaults::RENDER_SHADOWS,
            )
            .unwrap(),
            ..RenderSettings::default()
        };
        let moving = motion_settings(&still, 2);
        assert_eq!(moving.area_method, still.area_method.map(|m| m.within(2)));
        assert_ne!(
            moving.area_method, still.area_method,
            "the default is exact"
        );
        assert_eq!(moving.shadows, still.shadows.for_motion());
        assert_ne!(moving.shadows, still.shadows, "rt:4 takes one ray");
        assert_eq!(
            (moving.env_method, moving.seed),
            (still.env_method, still.seed)
        );
        // Off without a frame budget, and with --motion-error 0.
        let budget = |fps, p| {
            FrameBudget::new(fps)
                .with_motion_tier(p)
                .moving(&still)
                .area_method
        };
        assert_eq!(budget(30.0, Some(2)), moving.area_method);
        assert_eq!(budget(0.0, Some(2)), still.area_method);
        assert_eq!(budget(30.0, None), still.area_method);
        let mut p = None;
        let stepped: Vec<_> = (0..5)
            .map(|_| {
                p = next_motion_tier(p);
                p
            })
            .collect();
        assert_eq!(stepped, [Some(1), Some(2), Some(3), None, Some(1)]);
        assert_eq!(next_motion_tier(Some(5)), None);
        assert_eq!(parse_motion_error("1e-2"), Ok(Some(2)));
        assert_eq!(parse_motion_error("0.001"), Ok(Some(3)));
        assert_eq!(parse_motion_error("0"), Ok(None));
        for bad in ["2e-2", "1", "1e-7", "-1e-2", "NaN", "x"] {
            assert!(parse_motion_error(bad).is_err(), "{bad}");
        }
    }

    /// A device whose passes take `full` ms at the window's size, with a
    /// repeating noise of `noise` (fractions), `frames` moving frames:
    /// the scales it renders at.
    fn run(b: &mut FrameBudget, full: f64, noise: &[f64], frames: usize) -> Vec<f64> {
        (0..frames)
            .map(|i| {
                let s = b.scale();
                b.update(full * s * s * (1.0 + noise[i % noise.len()]));
                s
            })
            .collect()
    }

    #[test]
    fn the_scale_settles_where_the_frame_fits_and_holds_through_noise() {
        // 30 fps: 26.7 ms of passes. A 106 ms frame: half the size fits.
        let mut b = FrameBudget::new(30.0);
        let scales = run(&mut b, 106.0, &[0.0], 10);
        assert_eq!(scales[1..], [0.5; 9]);
        assert_eq!(b.size(512, 300), (256, 150));
        // 15% noise either way about a frame that fits by 16% (90 ms full
        // size, 22.5 at half): the size stays put. (At 106 ms, 0.6% inside
        // the budget, the noise takes it a step down, and it stays there.)
        let scales = run(&mut b, 90.0, &[0.15, -0.15, 0.1, -0.1], 100);
        assert!(scales.iter().all(|&s| s == 0.5), "{scales:?}");
        // A frame 2.25x cheaper (40 ms full size; 0.8165 would fit): up
        // within ten frames, to 0.75, since the step beyond (0.8125) is
        // taken only where a step and a half fits (0.84).
        let scales = run(&mut b, 40.0, &[0.0], 30);
        assert_eq!(scales[10..], [0.75; 20], "{scales:?}");
        // Twice as dear: down at the next frame.
        let scales = run(&mut b, 80.0, &[0.0], 2);
        assert!(scales[1] < 0.75, "{scales:?}");
        // Hopeless: the floor.
        run(&mut b, 1e6, &[0.0], 3);
        assert_eq!(b.scale(), MIN_SCALE);
        // The measured rest of the frame sets the passes' share: 3 ms of
        // 33.3 leaves 30.3; a stall counts one period at most; a rest over
        // half the period leaves half.
        let mut b = FrameBudget::new(30.0);
        assert_eq!(b.pass_budget_ms(), Some(1000.0 / 30.0 * PASS_SHARE));
        for _ in 0..40 {
            b.note_frame(23.0, 20.0);
        }
        assert!((b.pass_budget_ms().unwrap() - (1000.0 / 30.0 - 3.0)).abs() < 1e-9);
        b.note_frame(400.0, 20.0);
        let after_stall = b.pass_budget_ms().unwrap();
        assert!((after_stall - (1000.0 / 30.0 - 3.0 - 0.25 * (1000.0 / 30.0 - 3.0))).abs() < 1e-9);
        for _ in 0..40 {
            b.note_frame(45.0, 20.0);
        }
        assert!((b.pass_budget_ms().unwrap() - 1000.0 / 30.0 * MIN_PASS_SHARE).abs() < 1e-6);
        // A rest of 10 ms settles a 106 ms frame a step lower than the
        // default share (23.3 ms of passes: 0.4375, against 0.5).
        let mut b = FrameBudget::new(30.0);
        for _ in 0..40 {
            b.note_frame(30.0, 20.0);
        }
        let scales = run(&mut b, 106.0, &[0.0], 10);
        assert_eq!(scales[9], 0.4375, "{scales:?}");
        let mut none = FrameBudget::new(0.0);
        none.note_frame(100.0, 1.0);
        assert_eq!(none.pass_budget_ms(), None);
        none.update(1e6);
        assert_eq!((none.scale(), none.size(64, 48)), (1.0, (64, 48)));
    }
}
