//! The preview's frame-time budget (`view --target-fps F`,
//! docs/rendering.md, "The preview's frame budget"; `report preview`
//! measures it): while the view moves,
//! the frame renders at a fraction of the window's width and height,
//! chosen from the GPU time (the passes' timestamps) of the moving frame
//! before, and is stretched to the window by a bilinear blit; once the
//! view is still it renders at the window's size again and accumulates.
//! The pass costs are taken to grow with the pixels, so the scale moves
//! by the square root of budget over time; measured frames correct what
//! that model misses (the shadow pass, fixed costs).

/// The smallest fraction of the window's width and height a moving frame
/// renders at: below it the picture is too coarse to steer by.
pub const MIN_SCALE: f64 = 0.25;

/// Scales are multiples of this: the renderer remakes its targets when
/// the size changes, so the scale moves in steps, not every frame.
pub const SCALE_STEP: f64 = 1.0 / 16.0;

/// The share of a frame's time the renderer's passes may take; the rest
/// is the present, the overlay and the CPU's part of the frame.
pub const PASS_SHARE: f64 = 0.8;

/// The scale of moving frames and the rate it aims at.
#[derive(Clone, Copy, Debug)]
pub struct FrameBudget {
    /// Frames a second (0: no budget, every frame at the window's size).
    pub target_fps: f64,
    scale: f64,
}

impl FrameBudget {
    pub fn new(target_fps: f64) -> Self {
        FrameBudget {
            target_fps,
            scale: 1.0,
        }
    }

    /// The fraction of the window's width and height a moving frame renders at.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The passes' time a frame may take, ms (`None` without a budget).
    pub fn pass_budget_ms(&self) -> Option<f64> {
        (self.target_fps > 0.0).then(|| 1000.0 / self.target_fps * PASS_SHARE)
    }

    /// A moving frame rendered at the current scale took `gpu_ms` on the
    /// GPU: the scale for the next, a step down as soon as the time is
    /// over budget, a step up only once a whole step and a half fits
    /// (so that it does not flip between two sizes).
    pub fn update(&mut self, gpu_ms: f64) {
        let Some(budget) = self.pass_budget_ms() else {
            self.scale = 1.0;
            return;
        };
        if gpu_ms.is_nan() || gpu_ms <= 0.0 {
            return;
        }
        let ideal = self.scale * (budget / gpu_ms).sqrt();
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
    fn the_scale_falls_to_fit_and_rises_only_by_whole_steps() {
        // 30 fps: 26.7 ms for the passes.
        let mut b = FrameBudget::new(30.0);
        b.update(106.0); // 4x over: half the size
        assert_eq!(b.scale(), 0.5);
        assert_eq!(b.size(512, 300), (256, 150));
        b.update(20.0); // fits, ideal 0.577: not a step and a half up
        assert_eq!(b.scale(), 0.5);
        b.update(10.0); // ideal 0.816: up to 0.8125
        assert_eq!(b.scale(), 0.8125);
        b.update(1e6); // hopeless: the floor
        assert_eq!(b.scale(), MIN_SCALE);
        let mut none = FrameBudget::new(0.0);
        none.update(1e6);
        assert_eq!((none.scale(), none.size(64, 48)), (1.0, (64, 48)));
    }
}
