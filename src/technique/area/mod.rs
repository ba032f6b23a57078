//! Area-light techniques. Each method of the registry's `AREA_METHODS`
//! (but the frame setting `none`) is one [`AreaTechnique`] in its own file
//! here, beside the GLSL include its registry entry names; [`TECHNIQUES`]
//! lists them and [`AreaMethod`] is the small handle the rest of the crate
//! passes around (a name and a parameter), resolved to its technique in
//! one place, [`AreaMethod::technique`].
//!
//! What a technique states about itself: which quantity it computes
//! ([`Quantity`]: `E`, the lobe integral `S`, or either for Monte Carlo),
//! which method supplies `E` when it shades (its E pairing), whether it
//! takes only integer shininess, its mean kernel in f64 and f32 (the
//! oracle and the CPU f32 twin of its GLSL), and for Monte Carlo its
//! sampler. The reference of a technique is the exact method of its
//! quantity ([`Quantity::reference`]).

mod auto;
pub mod choice;
mod lambert_exact;
mod lambert_paper;
mod monte_carlo;
mod phong_exact;
mod phong_ltc;
mod phong_paper_stable;
pub mod phong_paper_trinomial;
mod point;

use super::{data, handle};
use crate::geometry::real::{Real, V3};
use crate::methods::{self, AREA_METHODS, Entry};
use crate::rng::Rng;
use crate::shading::monte_carlo::{Integrand, McEstimate, Weight};
use crate::shading::{DistanceModel, Emitter, Estimate, LightGeom, Lobe, ShadingError, unit};
use glam::DVec3;

/// What a method computes per unit intensity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The irradiance `E` (docs/math.md section 1).
    Irradiance,
    /// The Phong lobe integral `S` (docs/math.md section 3); needs `r` and `s`.
    Lobe,
    /// Either, chosen by whether a lobe is given (the Monte Carlo estimators).
    Either,
}

/// The timing baseline (the one technique whose
/// [`AreaTechnique::is_baseline`] holds; a test checks it).
pub const BASELINE: AreaMethod = AreaMethod::Point;

/// The area light of a whole frame's reference: `E` and `S` both exact
/// (the lobe's exact method, paired with the irradiance's).
pub const FRAME_REFERENCE: AreaMethod = AreaMethod::PhongExact;

impl Quantity {
    /// The exact method of this quantity, every method's reference:
    /// `lambert-exact` for `E`, `phong-exact` for `S` (both pinned to
    /// quadrature by `tests/area_quadrature.rs`). Monte Carlo estimates `E`
    /// unless given a lobe, so `E`'s.
    pub fn reference(self) -> AreaMethod {
        match self {
            Quantity::Lobe => AreaMethod::PhongExact,
            Quantity::Irradiance | Quantity::Either => AreaMethod::LambertExact,
        }
    }
}

/// A mean kernel's inputs in precision `T`: the light, the shading point
/// and normal, and the lobe's mirror direction and shininess (read only by
/// lobe methods).
pub struct KernelArgs<'a, T> {
    pub g: &'a LightGeom<T>,
    pub p: V3<T>,
    pub n: V3<T>,
    pub r: V3<T>,
    pub s: f64,
    /// The handle's parameter (an auto method's budget `P` of `1e-P`).
    pub param: Option<usize>,
}

/// A Monte Carlo estimator of a one-sided light's mean kernel, each sample
/// weighted by the light's texture channel at its `(u, v)` if given.
pub type Sampler =
    fn(&LightGeom<f64>, DVec3, DVec3, &Integrand, Weight, usize, &mut Rng) -> McEstimate;

/// One area-light method. Nothing here has a default but the sampler:
/// a technique that forgets to say what it computes does not compile.
pub trait AreaTechnique: Sync {
    /// Its registry name (`methods::table::AREA_METHODS`).
    fn name(&self) -> &'static str;
    /// The handle of this technique with the parameter the registry parsed.
    fn method(&self, param: Option<usize>) -> AreaMethod;
    fn quantity(&self) -> Quantity;
    /// The method that supplies `E` when a material is shaded with this
    /// one (a lobe method's Lambert partner; itself for an `E` method).
    fn irradiance_pair(&self) -> AreaMethod;
    /// The largest shininess it takes, if it takes only integers.
    fn integer_shininess_max(&self) -> Option<f64>;
    /// The mean kernel `E / I` or `S / I` of one face in f64 (NaN for Monte
    /// Carlo, which is sampled instead).
    fn kernel_f64(&self, a: &KernelArgs<f64>) -> f64;
    /// The same in f32: the CPU twin of the GLSL's arithmetic.
    fn kernel_f32(&self, a: &KernelArgs<f32>) -> f32;
    /// The largest shininess `report gpu-error` renders it at, and why, if
    /// its cost makes a frame impractical above it on lavapipe.
    fn report_limit(&self) -> Option<(f64, String)> {
        None
    }
    /// Monte Carlo only: the estimator.
    fn sampler(&self) -> Option<Sampler> {
        None
    }
    /// The data of `slot`, one of the frame-data slots its registry row
    /// declares (`technique::data`; a test asks every declared slot).
    fn frame_data(&self, _slot: crate::methods::DataSlot) -> Vec<[f32; 4]> {
        Vec::new()
    }
    /// Its GPU form's bounds on `report gpu-stiff`'s regimes where it does
    /// not hold [`super::bounds::DEFAULT_BOUND`] (`technique::bounds`).
    fn stiff_bounds(&self) -> &'static [super::bounds::StiffBound] {
        &[]
    }
    /// Whether it is the timing baseline: a frame shades the rectangles
    /// alone with it (no punctual lights, no shadows, textured lights by
    /// their mean radiance), and no reference measures its error.
    fn is_baseline(&self) -> bool {
        false
    }
    /// Whether its forms depend on where a light may reach (the budgets):
    /// a frame bounds the reach only for such a method.
    fn chooses_per_light(&self) -> bool {
        false
    }
    /// Its forms for one light (edges `e1`, `e2`) in a frame under its
    /// parameter, from where the light may reach (docs/math.md section
    /// 15.1): one form, exact, but for the budgets.
    fn light_choice(
        &self,
        _param: Option<usize>,
        _e1: DVec3,
        _e2: DVec3,
        _reach: &[crate::shading::error_bounds::Reach],
    ) -> choice::LightChoice {
        choice::LightChoice::EXACT
    }
}

/// Writes `kernel_f64` and `kernel_f32` from one generic kernel function.
macro_rules! kernels {
    ($f:path) => {
        fn kernel_f64(&self, a: &super::KernelArgs<f64>) -> f64 {
            $f(self, a)
        }
        fn kernel_f32(&self, a: &super::KernelArgs<f32>) -> f32 {
            $f(self, a)
        }
    };
}
pub(crate) use kernels;

/// Every area technique, in no particular order (the registry's order is
/// the table's; `tests` check that the two name the same methods).
pub static TECHNIQUES: &[&dyn AreaTechnique] = &[
    &lambert_exact::LambertExact,
    &lambert_paper::CENTRE,
    &lambert_paper::MEAN,
    &phong_exact::PhongExact,
    &phong_ltc::PhongLtc,
    &phong_paper_trinomial::CENTRE,
    &phong_paper_trinomial::MEAN,
    &phong_paper_stable::CENTRE,
    &phong_paper_stable::MEAN,
    &point::Point,
    &monte_carlo::AREA,
    &monte_carlo::SOLID_ANGLE,
    &auto::LambertAuto,
    &auto::PhongAuto,
];

/// The technique named `name` (a registry name).
pub fn find(name: &str) -> Option<&'static dyn AreaTechnique> {
    TECHNIQUES.iter().copied().find(|t| t.name() == name)
}

/// A way of evaluating a rectangle light's `E` or `S`: the handle of an
/// [`AreaTechnique`] and its parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AreaMethod {
    LambertExact,
    LambertPaper(DistanceModel),
    PhongExact,
    /// `S` by a linearly transformed cosine (docs/math.md section 16).
    PhongLtc,
    PhongPaperTrinomial(DistanceModel),
    PhongPaperStable(DistanceModel),
    /// Each rectangle as a point light at its centre (GPU timing baseline).
    Point,
    /// Monte Carlo, uniform on the light's area, `N` samples.
    McArea(usize),
    /// Monte Carlo, uniform in the light's solid angle, `N` samples.
    McSolidAngle(usize),
    /// `E` to the budget `1e-P` (docs/math.md section 15).
    LambertAuto(usize),
    /// `S` to the budget `1e-P`.
    PhongAuto(usize),
}

impl AreaMethod {
    /// The technique this handle names: the one place a handle is matched.
    pub fn technique(self) -> &'static dyn AreaTechnique {
        use DistanceModel::{Centre, Mean};
        match self {
            AreaMethod::LambertExact => &lambert_exact::LambertExact,
            AreaMethod::LambertPaper(Centre) => &lambert_paper::CENTRE,
            AreaMethod::LambertPaper(Mean) => &lambert_paper::MEAN,
            AreaMethod::PhongExact => &phong_exact::PhongExact,
            AreaMethod::PhongLtc => &phong_ltc::PhongLtc,
            AreaMethod::PhongPaperTrinomial(Centre) => &phong_paper_trinomial::CENTRE,
            AreaMethod::PhongPaperTrinomial(Mean) => &phong_paper_trinomial::MEAN,
            AreaMethod::PhongPaperStable(Centre) => &phong_paper_stable::CENTRE,
            AreaMethod::PhongPaperStable(Mean) => &phong_paper_stable::MEAN,
            AreaMethod::Point => &point::Point,
            AreaMethod::McArea(_) => &monte_carlo::AREA,
            AreaMethod::McSolidAngle(_) => &monte_carlo::SOLID_ANGLE,
            AreaMethod::LambertAuto(_) => &auto::LambertAuto,
            AreaMethod::PhongAuto(_) => &auto::PhongAuto,
        }
    }

    /// Its parameter (Monte Carlo's sample count, an auto method's `P`).
    pub fn param(self) -> Option<usize> {
        match self {
            AreaMethod::McArea(n)
            | AreaMethod::McSolidAngle(n)
            | AreaMethod::LambertAuto(n)
            | AreaMethod::PhongAuto(n) => Some(n),
            _ => None,
        }
    }

    /// Its registry entry.
    pub fn entry(self) -> &'static Entry {
        methods::find(AREA_METHODS, self.technique().name()).expect("every technique is registered")
    }

    pub fn quantity(self) -> Quantity {
        self.technique().quantity()
    }

    /// Whether the method computes the lobe integral `S` (needs `r`, `shininess`).
    pub fn is_phong(self) -> bool {
        self.quantity() == Quantity::Lobe
    }

    /// Its GPU form's stated bounds ([`AreaTechnique::stiff_bounds`]).
    pub fn stiff_bounds(self) -> &'static [super::bounds::StiffBound] {
        self.technique().stiff_bounds()
    }

    /// Whether the method is a Monte Carlo estimator (integrand chosen by the lobe).
    pub fn is_monte_carlo(self) -> bool {
        self.technique().sampler().is_some()
    }

    /// The largest shininess it takes, if it takes only integers.
    pub fn integer_shininess_max(self) -> Option<f64> {
        self.technique().integer_shininess_max()
    }

    /// The method that gives `E` when shading with this one.
    pub fn irradiance_method(self) -> AreaMethod {
        match self.quantity() {
            // Monte Carlo estimates E with its own sample count.
            Quantity::Either => self,
            // The pair takes this method's parameter where it has one
            // (phong-auto's budget for lambert-auto).
            _ => {
                let pair = self.technique().irradiance_pair();
                match pair.param() {
                    Some(_) => pair.technique().method(self.param()),
                    None => pair,
                }
            }
        }
    }

    /// Its forms for `light` in a frame whose objects lie in `boxes`
    /// (world-space bounds), before [`choice::LightChoice::resolved`].
    pub fn light_choice(
        self,
        light: &crate::shading::Emitter,
        boxes: &[(DVec3, DVec3)],
    ) -> choice::LightChoice {
        if !self.technique().chooses_per_light() {
            return choice::LightChoice::EXACT;
        }
        let (c, e1, e2) = (light.corner(), light.edge1(), light.edge2());
        let reach: Vec<_> = boxes
            .iter()
            .filter_map(|&(lo, hi)| crate::shading::error_bounds::box_reach(c, e1, e2, lo, hi))
            .collect();
        self.technique().light_choice(self.param(), e1, e2, &reach)
    }

    /// The exact method of the same quantity: its reference.
    pub fn reference(self) -> AreaMethod {
        self.quantity().reference()
    }

    /// Parses a name the shader accepts (a GPU method of the registry but `none`).
    pub fn parse_gpu(s: &str) -> Result<AreaMethod, ShadingError> {
        handle::parse(s, true)
    }
}

impl AreaMethod {
    /// A `render`/`view --area-method` value: a GPU method of the registry
    /// (`point`, the timing baseline, among them), or `None` for its frame
    /// setting `none` (no area lighting).
    pub fn parse_frame(s: &str) -> Result<Option<AreaMethod>, ShadingError> {
        if s == methods::NONE_NAME {
            return Ok(None);
        }
        let m = AreaMethod::parse_gpu(s).map_err(|gpu_err| {
            // A CPU-only method: say so, not "unknown".
            match s.parse::<AreaMethod>() {
                Ok(m) => ShadingError::Invalid(format!("{m} is CPU-only (closedlight eval)")),
                Err(_) => gpu_err,
            }
        })?;
        Ok(Some(m))
    }

    /// Whether it is the timing baseline ([`AreaTechnique::is_baseline`]).
    pub fn is_baseline(self) -> bool {
        self.technique().is_baseline()
    }
}

handle::kind_handle!(
    AreaMethod,
    AREA_METHODS,
    "method",
    "",
    ShadingError,
    ShadingError::Invalid
);

data::method_frame_data!(AreaMethod, |m, slot, _env| Ok(Some(
    m.technique().frame_data(slot)
)));

/// Every closed-form method without a parameter (an area method of the
/// registry with both a CPU twin and a GPU form), in registry order: the
/// reports' rows (the auto methods have theirs, by budget).
pub fn closed_form_methods() -> Vec<AreaMethod> {
    AREA_METHODS
        .iter()
        .filter(|e| e.cpu && e.gpu.is_some() && e.param.is_none())
        .filter_map(|e| find(e.name).map(|t| t.method(None)))
        .collect()
}

/// `report area-error`'s rows: the closed forms, then each method at the
/// parameters its registry row's `report` lists (Monte Carlo's counts).
pub fn report_methods() -> Vec<AreaMethod> {
    let mut out = closed_form_methods();
    for e in AREA_METHODS {
        for &p in e.report {
            out.extend(find(e.name).map(|t| t.method(Some(p))));
        }
    }
    out
}

/// Every GPU area method but `none`, in registry order: the rows of the
/// gpu-stiff sweep and the GPU-vs-oracle tests.
pub fn gpu_methods() -> Vec<AreaMethod> {
    AREA_METHODS
        .iter()
        .filter(|e| e.gpu.is_some() && e.param.is_none())
        .filter_map(|e| find(e.name).map(|t| t.method(None)))
        .collect()
}

/// A float type a kernel runs in (f64: the oracle; f32: the shader's twin).
pub trait KernelFloat: Real {
    fn kernel(t: &dyn AreaTechnique, a: &KernelArgs<Self>) -> Self;
}
impl KernelFloat for f64 {
    fn kernel(t: &dyn AreaTechnique, a: &KernelArgs<f64>) -> f64 {
        t.kernel_f64(a)
    }
}
impl KernelFloat for f32 {
    fn kernel(t: &dyn AreaTechnique, a: &KernelArgs<f32>) -> f32 {
        t.kernel_f32(a)
    }
}

/// The mean kernel of `method` on one face of `c`'s light, in precision `T`
/// (NaN for Monte Carlo).
pub fn mean_kernel<T: KernelFloat>(method: AreaMethod, c: &super::cases::Case) -> T {
    let g: LightGeom<T> = c.light.geom();
    let a = KernelArgs {
        g: &g,
        p: V3::from_d(c.p),
        n: V3::from_d(c.n),
        r: V3::from_d(c.r),
        s: c.s as f64,
        param: method.param(),
    };
    T::kernel(method.technique(), &a)
}

fn integer_shininess(method: AreaMethod, s: f64, max: f64) -> Result<u32, ShadingError> {
    if s.fract() != 0.0 || s > max {
        return Err(ShadingError::Invalid(format!(
            "{method} needs an integer shininess <= {max}, got {s}"
        )));
    }
    Ok(s as u32)
}

/// The checks [`evaluate_area`] makes before it evaluates, shared with the
/// GPU's `eval --gpu`: `p` finite, `n` and `r` non-zero and finite (returned
/// normalized), shininess finite and non-negative, a lobe for lobe
/// methods, and an integer shininess where the method needs one.
pub fn check_area_inputs(
    method: AreaMethod,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
) -> Result<(DVec3, Option<Lobe>), ShadingError> {
    if !p.is_finite() {
        return Err(ShadingError::Invalid(format!(
            "p must be finite, got {:?}",
            p.to_array()
        )));
    }
    let n = unit("n", n)?;
    let lobe = match lobe {
        Some(l) => {
            if !(l.shininess.is_finite() && l.shininess >= 0.0) {
                return Err(ShadingError::Invalid(format!(
                    "shininess must be finite and >= 0, got {}",
                    l.shininess
                )));
            }
            Some(Lobe {
                r: unit("r", l.r)?,
                shininess: l.shininess,
            })
        }
        None => None,
    };
    if method.is_phong() && lobe.is_none() {
        return Err(ShadingError::Invalid(format!(
            "{method} needs \"r\" and \"shininess\""
        )));
    }
    if let (Some(l), Some(max)) = (lobe, method.technique().integer_shininess_max()) {
        integer_shininess(method, l.shininess, max)?;
    }
    Ok((n, lobe))
}

/// Evaluates `method` for `light` at `p` with normal `n`: the irradiance `E`
/// for Lambert methods, the lobe integral `S` for Phong methods, and for Monte
/// Carlo whichever `lobe` selects (`S` if given, else `E`). Directions are
/// normalized; `seed` only affects Monte Carlo.
pub fn evaluate_area(
    method: AreaMethod,
    light: &Emitter,
    p: DVec3,
    n: DVec3,
    lobe: Option<Lobe>,
    seed: u64,
) -> Result<Estimate, ShadingError> {
    let (n, lobe) = check_area_inputs(method, p, n, lobe)?;
    let t = method.technique();
    if light.texture().is_some() && t.sampler().is_none() {
        return Err(ShadingError::Invalid(format!(
            "the light has a texture and {method} takes constant lights: use a textured method (lambert-textured-*, phong-textured-*) or mc-area:N / mc-solid-angle:N"
        )));
    }
    let Some(sample) = t.sampler() else {
        // Only lobe methods read `r` and `s`, and they were checked above to have a lobe.
        let l = lobe.unwrap_or(Lobe {
            r: n,
            shininess: 0.0,
        });
        let rgb = light.apply(|g| {
            t.kernel_f64(&KernelArgs {
                g,
                p: V3::from_d(p),
                n: V3::from_d(n),
                r: V3::from_d(l.r),
                s: l.shininess,
                param: method.param(),
            })
        });
        return Ok(Estimate { rgb, stderr: None });
    };
    let f = match lobe {
        Some(l) => Integrand::Lobe {
            r: l.r,
            shininess: l.shininess,
        },
        None => Integrand::Irradiance,
    };
    let samples = method.param().unwrap_or(1);
    let geom = light.geom::<f64>();
    let i = light.intensity();
    if let Some(tex) = light.texture() {
        if light.is_two_sided() {
            return Err(ShadingError::Invalid(
                "a textured light is one-sided (\"two_sided\" with a texture)".into(),
            ));
        }
        // One estimate per channel on the same samples (the same seed),
        // each weighted by that channel of the texture.
        let mut rgb = [0.0; 3];
        let mut err = [0.0; 3];
        for c in 0..3 {
            let w = |u: f64, v: f64| tex.at(u, v)[c];
            let est = sample(&geom, p, n, &f, Some(&w), samples, &mut Rng::new(seed));
            rgb[c] = i[c] * est.mean;
            err[c] = i[c] * est.stderr;
        }
        return Ok(Estimate {
            rgb,
            stderr: Some(err),
        });
    }
    let mut rng = Rng::new(seed);
    let mut est = sample(&geom, p, n, &f, None, samples, &mut rng);
    if light.is_two_sided() {
        let back = sample(&geom.flipped(), p, n, &f, None, samples, &mut rng);
        est = McEstimate {
            mean: est.mean + back.mean,
            stderr: est.stderr.hypot(back.stderr),
        };
    }
    Ok(Estimate {
        rgb: i.map(|x| x * est.mean),
        stderr: Some(i.map(|x| x * est.stderr)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lobe_methods_pair_with_an_irradiance_method_and_monte_carlo_samples() {
        for t in TECHNIQUES {
            let pair = t.irradiance_pair();
            assert_ne!(pair.quantity(), Quantity::Lobe, "{}", t.name());
            if t.quantity() != Quantity::Lobe {
                assert_eq!(
                    pair.technique().name(),
                    t.name(),
                    "an E method is its own pair"
                );
            }
            assert_eq!(t.sampler().is_some(), t.quantity() == Quantity::Either);
        }
    }

    /// One technique is the baseline, `BASELINE`; the frame reference is
    /// the lobe's reference, which pairs with the irradiance's.
    #[test]
    fn one_baseline_and_an_exact_frame_reference() {
        let baselines: Vec<&str> = TECHNIQUES
            .iter()
            .filter(|t| t.is_baseline())
            .map(|t| t.name())
            .collect();
        assert_eq!(baselines, [BASELINE.entry().name]);
        assert_eq!(FRAME_REFERENCE, Quantity::Lobe.reference());
        assert_eq!(
            FRAME_REFERENCE.irradiance_method(),
            Quantity::Irradiance.reference()
        );
    }
}
