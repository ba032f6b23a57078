//! Per light and frame, which form an area budget (`lambert-auto:EPS`,
//! `phong-auto:EPS`) shades a light by (docs/math.md section 15.1): one
//! form for every pixel wherever a bound over all the light may reach in
//! the frame decides it, so that no pixel's shader runs two, and the
//! per-pixel choice only where the decision varies over the view. The
//! shader reads the choice from the light's record ([`LightChoice::word`];
//! `shaders/inc/area_auto.glsl`, `AUTO_*`).

use crate::shading::error_bounds::Reach;

/// One term's form for one light in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameForm {
    /// The exact form at every pixel: no cheap form's bound can be within
    /// the budget anywhere the light reaches.
    Exact,
    /// The paper's mean-distance model at every pixel: its bound is within
    /// the budget everywhere the light reaches.
    Paper,
    /// Neither holds over the whole reach: the choice is the pixel's.
    Varies,
    /// Each pixel takes the cheapest form its own bounds allow (how a
    /// frame resolves [`FrameForm::Varies`] on a device whose branches
    /// diverge per pixel cheaply, and how a probe of one point shades).
    PerPixel,
}

impl FrameForm {
    /// The shader's `AUTO_*` id.
    fn id(self) -> u32 {
        match self {
            FrameForm::Exact | FrameForm::Varies => 0,
            FrameForm::Paper => 1,
            FrameForm::PerPixel => 2,
        }
    }
}

/// A light's forms of `E` and of `S` in a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightChoice {
    pub e: FrameForm,
    pub s: FrameForm,
}

impl LightChoice {
    /// Both terms exact (every method but the budgets ignores the choice).
    pub const EXACT: LightChoice = LightChoice {
        e: FrameForm::Exact,
        s: FrameForm::Exact,
    };
    /// `E` by the paper's model, `S` exact: the one other choice a frame
    /// makes for every pixel (its lighting pass's second loop).
    pub const PAPER_E: LightChoice = LightChoice {
        e: FrameForm::Paper,
        s: FrameForm::Exact,
    };
    /// Both terms chosen per pixel (a probe's one point: the f64 twins'
    /// per-point choice).
    pub const PER_PIXEL: LightChoice = LightChoice {
        e: FrameForm::PerPixel,
        s: FrameForm::PerPixel,
    };

    /// [`FrameForm::Varies`] resolved: per pixel where `per_pixel` (a
    /// device whose divergent branches cost only the pixels that take
    /// them), else exact (lavapipe runs both sides of a divergent branch,
    /// so a per-pixel choice there costs more than the exact form alone).
    pub fn resolved(self, per_pixel: bool) -> LightChoice {
        let r = |f: FrameForm| match (f, per_pixel) {
            (FrameForm::Varies, true) => FrameForm::PerPixel,
            (FrameForm::Varies, false) => FrameForm::Exact,
            (f, _) => f,
        };
        LightChoice {
            e: r(self.e),
            s: r(self.s),
        }
    }

    /// The record's word: `E`'s id in bits 0-1, `S`'s in bits 2-3, as a
    /// float (the light record is `vec4`s).
    pub fn word(self) -> f32 {
        (self.e.id() | (self.s.id() << 2)) as f32
    }
}

/// The form of `E` under budget `eps` over `reach` (every box in front
/// of the light): the paper's model where its largest bound is within
/// `eps` everywhere, exact where the least bound of every cheap form is
/// over it everywhere, else varying. No reach (nothing in front): exact,
/// which is 0 there.
pub fn irradiance_form(eps: f64, e1: glam::DVec3, e2: glam::DVec3, reach: &[Reach]) -> FrameForm {
    use crate::shading::error_bounds::{cheap_e_bound_least, paper_bound_over};
    if !reach.is_empty() && reach.iter().all(|r| paper_bound_over(e1, e2, r) <= eps) {
        FrameForm::Paper
    } else if reach.iter().all(|r| cheap_e_bound_least(e1, e2, r) > eps) {
        FrameForm::Exact
    } else {
        FrameForm::Varies
    }
}

/// The form of `S` under `eps` over `reach`: its one cheap form, the
/// point form, depends on the normal and the view, so it is never chosen
/// for a whole light; exact where its least bound is over `eps`
/// everywhere, else varying.
pub fn lobe_form(eps: f64, e1: glam::DVec3, e2: glam::DVec3, reach: &[Reach]) -> FrameForm {
    use crate::shading::error_bounds::lobe_point_bound_least;
    if reach
        .iter()
        .all(|r| lobe_point_bound_least(e1, e2, r) > eps)
    {
        FrameForm::Exact
    } else {
        FrameForm::Varies
    }
}
