//! The scenes of `report gpu-error` (the demo, the plane at each `d^2/A`,
//! the Phong sphere at each shininess, a Lambertian sphere under each
//! bundled map, the bundled glTF model, and for the glossy environment a
//! Phong sphere under each map at each shininess and the model made
//! metallic) and the rows each renders (every GPU method of its kind, from
//! the registry).

use crate::env::Environment;
use crate::methods::{self, AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, TEXTURED_METHODS};
use crate::reference::image::EnvLight;
use crate::render::Shadows;
use crate::scene::Scene;
use crate::technique::area::{BASELINE, FRAME_REFERENCE};
use crate::technique::{
    AreaMethod, EnvMethod, EnvPhongMethod, Quantity, TexturedMethod, closed_form_methods, env,
    env_phong, textured,
};

/// A panel of the Pareto chart: scenes that differ in one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// The demo (glossy sphere on a floor) under its rectangle light.
    DemoArea,
    /// A Lambertian plane under two square lights (warm, cool) at `d^2/A`.
    Plane,
    /// A purely specular Phong sphere under a rectangle light, per `s`.
    PhongSphere,
    /// The bundled glTF model under its default rectangle light.
    ModelArea,
    /// The demo under each bundled map.
    DemoEnv,
    /// A Lambertian sphere under each bundled map (the paper's Table II).
    SphereEnv,
    /// The bundled glTF model under each bundled map.
    ModelEnv,
    /// A purely specular Phong sphere under each bundled map, per `s`
    /// (the glossy term `S_env` alone).
    PhongSphereEnv,
    /// The bundled glTF model made metallic under each bundled map (the
    /// glossy term alone).
    ModelEnvGlossy,
    /// Shadows: a sphere over a floor, the bundled model and the bunny on
    /// a floor, each under a rectangle light and under the first map, with
    /// every shadow mode (the shading methods fixed, so the error is the
    /// visibility's).
    Shadowed,
    /// A glossy plane under one textured square light at `d^2/A`, the
    /// texture a photo or a checker with one hot texel (docs/math.md
    /// section 17): the textured methods against the texel sums.
    TexturedPlane,
}

impl Family {
    pub const ALL: [Family; 11] = [
        Family::DemoArea,
        Family::Plane,
        Family::PhongSphere,
        Family::ModelArea,
        Family::DemoEnv,
        Family::SphereEnv,
        Family::ModelEnv,
        Family::PhongSphereEnv,
        Family::ModelEnvGlossy,
        Family::Shadowed,
        Family::TexturedPlane,
    ];
    /// Its name for `report gpu-error --panels` (as `results.json` writes it).
    pub fn name(self) -> &'static str {
        match self {
            Family::DemoArea => "demo-area",
            Family::Plane => "plane",
            Family::PhongSphere => "phong-sphere",
            Family::ModelArea => "model-area",
            Family::DemoEnv => "demo-env",
            Family::SphereEnv => "sphere-env",
            Family::ModelEnv => "model-env",
            Family::PhongSphereEnv => "phong-sphere-env",
            Family::ModelEnvGlossy => "model-env-glossy",
            Family::Shadowed => "shadowed",
            Family::TexturedPlane => "textured-plane",
        }
    }
    pub fn title(self) -> &'static str {
        match self {
            Family::DemoArea => "demo, rectangle light",
            Family::Plane => "Lambertian plane, d^2/A 0.25..64",
            Family::PhongSphere => "Phong sphere, s 1..1000",
            Family::ModelArea => "glTF model, rectangle light",
            Family::DemoEnv => "demo, environment maps",
            Family::SphereEnv => "Lambertian sphere, environment maps",
            Family::ModelEnv => "glTF model, environment maps",
            Family::PhongSphereEnv => "Phong sphere under maps, s 1..1e4",
            Family::ModelEnvGlossy => "glTF model under maps, glossy",
            Family::Shadowed => "shadows: sphere, model, bunny on a floor",
            Family::TexturedPlane => "textured light over a plane, d^2/A 0.25..64",
        }
    }
    /// Whether its scenes are lit by a map (diffuse or glossy rows).
    pub fn is_env(self) -> bool {
        matches!(self, Family::DemoEnv | Family::SphereEnv | Family::ModelEnv) || self.is_glossy()
    }
    /// Whether its rows are glossy environment methods.
    pub fn is_glossy(self) -> bool {
        matches!(self, Family::PhongSphereEnv | Family::ModelEnvGlossy)
    }
    /// The report's frame size is divided by this for the family's scenes:
    /// 4 for the glossy ones, whose f64 reference (`env-phong-reference`,
    /// every texel of the cube at every pixel) costs up to 80 ms a pixel
    /// (`s = 8` on a 64-sized cube).
    /// 2 for the shadowed one, whose exact reference traces 1024 rays per
    /// light and 2048 per map term at every pixel, and for the textured
    /// planes, whose `phong-textured-reference` takes every texel by
    /// `phong-exact`, most of them by its quadrature fallback (texels are
    /// small lights, where Arvo's recurrence cancels): about half of the
    /// quick report's time at full size.
    pub fn size_divisor(self) -> u32 {
        match self {
            _ if self.is_glossy() => 4,
            Family::Shadowed | Family::TexturedPlane => 2,
            _ => 1,
        }
    }
}

/// One scene of the report.
pub struct ErrScene {
    /// File-name safe: `plane-d2a-0.25`, `demo-studio`.
    pub name: String,
    pub family: Family,
    pub scene: Scene,
    /// Index into the loaded maps (environment families).
    pub map: Option<usize>,
    /// `d^2/A` (plane) or `s` (Phong sphere).
    pub param: Option<f64>,
}

/// The exact method a row is compared against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RefKind {
    /// `lambert-exact` (E only: Lambert methods and the point baseline).
    Lambert,
    /// `lambert-exact` for E and `phong-exact` for S.
    Phong,
    /// `env-reference`, the cube's exact texel sum.
    Env,
    /// `env-phong-reference`, the glossy term's exact texel sum.
    EnvPhong,
    /// The row's own shading methods with the exact shadowed visibility
    /// (docs/math.md section 12.2): the shadows' error alone.
    Shadowed,
    /// `lambert-textured-reference` (E of textured lights only).
    TexturedLambert,
    /// `lambert-textured-reference` for E, `phong-textured-reference` for S.
    TexturedPhong,
}

impl RefKind {
    /// The `kind` column of its rows.
    pub(super) fn kind(self) -> &'static str {
        match self {
            RefKind::Env => "env",
            RefKind::EnvPhong => "glossy",
            RefKind::Shadowed => "shadow",
            RefKind::Lambert | RefKind::Phong => "area",
            RefKind::TexturedLambert | RefKind::TexturedPhong => "textured",
        }
    }

    /// The map's light by its source texels, for the second reference of
    /// the environment kinds (`None`: the kind has none).
    pub(super) fn source_light(self, e: &Environment) -> Option<EnvLight<'_>> {
        match self {
            RefKind::Env => Some(EnvLight::diffuse(e, env::SOURCE_REFERENCE)),
            RefKind::EnvPhong => Some(EnvLight {
                env: e,
                diffuse: None,
                glossy: Some(env_phong::SOURCE_REFERENCE),
                turn: crate::env::rotation::UNTURNED,
            }),
            RefKind::Lambert
            | RefKind::Phong
            | RefKind::Shadowed
            | RefKind::TexturedLambert
            | RefKind::TexturedPhong => None,
        }
    }

    pub(super) fn methods(self) -> (Option<AreaMethod>, Option<EnvMethod>) {
        match self {
            RefKind::Lambert => (Some(Quantity::Irradiance.reference()), None),
            RefKind::Phong => (Some(Quantity::Lobe.reference()), None),
            RefKind::Env => (None, Some(env::REFERENCE)),
            RefKind::EnvPhong
            | RefKind::Shadowed
            | RefKind::TexturedLambert
            | RefKind::TexturedPhong => (None, None),
        }
    }
    /// The reference's textured-light method.
    pub(super) fn textured(self) -> Option<TexturedMethod> {
        match self {
            RefKind::TexturedLambert => Some(textured::reference_of(Quantity::Irradiance)),
            RefKind::TexturedPhong => Some(textured::reference_of(Quantity::Lobe)),
            _ => None,
        }
    }
    pub(super) fn name(self) -> &'static str {
        if self == RefKind::Shadowed {
            return crate::technique::shadows::UNSHADOWED
                .reference()
                .entry()
                .name;
        }
        if let Some(t) = self.textured() {
            return t.technique().name();
        }
        match self.methods() {
            (Some(a), _) => a.technique().name(),
            (_, Some(e)) => e.technique().name(),
            (None, None) => env_phong::REFERENCE.technique().name(),
        }
    }
    /// The reference's environment light on `env` (`None` for area references).
    pub(super) fn env_light(self, env: &Environment) -> Option<EnvLight<'_>> {
        match self {
            RefKind::Env => Some(EnvLight::diffuse(env, env::REFERENCE)),
            RefKind::EnvPhong => Some(EnvLight {
                env,
                diffuse: None,
                glossy: Some(env_phong::REFERENCE),
                turn: crate::env::rotation::UNTURNED,
            }),
            RefKind::Lambert
            | RefKind::Phong
            | RefKind::Shadowed
            | RefKind::TexturedLambert
            | RefKind::TexturedPhong => None,
        }
    }
}

/// One method as a row renders it.
#[derive(Clone, Debug)]
pub struct Row {
    /// As on the render CLI (`lambert-exact`, `point`, `dct:4`).
    pub method: String,
    /// The registry entry's name (`env-dct`): the chart's colour.
    pub family: &'static str,
    pub area: Option<AreaMethod>,
    /// A textured-light row's method.
    pub textured: Option<TexturedMethod>,
    pub env: Option<EnvMethod>,
    /// A glossy row's method (its diffuse environment term off).
    pub glossy: Option<EnvPhongMethod>,
    pub point: bool,
    /// The shadow mode (off but in the shadowed panel).
    pub shadows: Shadows,
    pub reference: RefKind,
}

impl Row {
    fn area(m: AreaMethod) -> Row {
        Row {
            method: m.to_string(),
            family: m.entry().name,
            area: Some(m),
            textured: None,
            env: None,
            glossy: None,
            point: false,
            shadows: Shadows::Off,
            reference: if m.reference().is_phong() {
                RefKind::Phong
            } else {
                RefKind::Lambert
            },
        }
    }
    fn point() -> Row {
        Row {
            method: BASELINE.to_string(),
            family: BASELINE.technique().name(),
            area: Some(Quantity::Irradiance.reference()),
            textured: None,
            env: None,
            glossy: None,
            point: true,
            shadows: Shadows::Off,
            reference: RefKind::Lambert,
        }
    }
    fn env(m: EnvMethod) -> Row {
        let name = m.to_string();
        Row {
            method: name
                .strip_prefix(methods::ENV_PREFIX)
                .unwrap_or(&name)
                .to_string(),
            family: m.entry().name,
            area: None,
            textured: None,
            env: Some(m),
            glossy: None,
            point: false,
            shadows: Shadows::Off,
            reference: RefKind::Env,
        }
    }
    fn glossy(m: EnvPhongMethod) -> Row {
        let name = m.to_string();
        Row {
            method: name
                .strip_prefix(crate::technique::env_phong::PREFIX)
                .unwrap_or(&name)
                .to_string(),
            family: m.entry().name,
            area: None,
            textured: None,
            env: None,
            glossy: Some(m),
            point: false,
            shadows: Shadows::Off,
            reference: RefKind::EnvPhong,
        }
    }
}

impl Row {
    /// A textured-light method (its untextured lights off: the panel has none).
    fn textured(m: TexturedMethod) -> Row {
        Row {
            method: m.to_string(),
            family: m.entry().name,
            area: None,
            textured: Some(m),
            env: None,
            glossy: None,
            point: false,
            shadows: Shadows::Off,
            reference: if m.is_phong() {
                RefKind::TexturedPhong
            } else {
                RefKind::TexturedLambert
            },
        }
    }

    /// Shadow mode `shadows` with the shadowed panel's fixed shading: the
    /// exact frame reference for rectangle lights, `env-dct:8` for the map.
    fn shadow(shadows: Shadows) -> Row {
        Row {
            method: shadows.to_string(),
            family: shadows.entry().name,
            area: Some(FRAME_REFERENCE),
            textured: None,
            env: Some(EnvMethod::Dct(8)),
            glossy: None,
            point: false,
            shadows,
            reference: RefKind::Shadowed,
        }
    }
}

pub use super::panels::*;

/// The rows of a scene: on the plane the Lambert methods and the point
/// baseline, on the Phong sphere the Phong methods, on the demo and the
/// model every closed form and the point baseline; under a map every
/// environment method at each parameter of its registry `sweep` (`quick`:
/// of its `timing` list), and in the glossy families every glossy method
/// the same way.
pub fn rows(family: Family, quick: bool) -> Vec<Row> {
    if family == Family::TexturedPlane {
        return TEXTURED_METHODS
            .iter()
            .filter(|e| e.gpu.is_some() && e.cpu)
            .flat_map(|e| spelled(e, quick))
            .filter_map(|name| name.parse::<TexturedMethod>().ok())
            .map(Row::textured)
            .collect();
    }
    if family == Family::Shadowed {
        return shadow_rows(quick).into_iter().map(Row::shadow).collect();
    }
    if family.is_glossy() {
        let mut v = Vec::new();
        for e in ENV_PHONG_METHODS
            .iter()
            .filter(|e| e.gpu.is_some() && e.cpu)
        {
            let list = if quick { e.timing } else { e.sweep };
            for &p in list {
                if let Ok(m) = methods::spell(e, p).parse::<EnvPhongMethod>() {
                    v.push(Row::glossy(m));
                }
            }
        }
        return v;
    }
    if family.is_env() {
        let mut v = Vec::new();
        for e in ENV_METHODS.iter().filter(|e| e.gpu.is_some() && e.cpu) {
            for name in spelled(e, quick) {
                if let Ok(m) = name.parse::<EnvMethod>() {
                    v.push(Row::env(m));
                }
            }
        }
        return v;
    }
    let mut closed = closed_form_methods();
    // The auto methods at their budgets (the sweep's, or the timing ones
    // with --quick).
    for e in AREA_METHODS.iter().filter(|e| e.gpu.is_some() && e.cpu) {
        if e.param.is_some_and(|p| p.decades) {
            for &v in if quick { e.timing } else { e.sweep } {
                if let Ok(m) = methods::spell(e, v).parse::<AreaMethod>() {
                    closed.push(m);
                }
            }
        }
    }
    let mut v: Vec<Row> = match family {
        Family::Plane => closed
            .into_iter()
            .filter(|m| !m.is_phong())
            .map(Row::area)
            .collect(),
        Family::PhongSphere => closed
            .into_iter()
            .filter(|m| m.is_phong())
            .map(Row::area)
            .collect(),
        _ => closed.into_iter().map(Row::area).collect(),
    };
    if family != Family::PhongSphere {
        v.push(Row::point());
    }
    v
}

/// `e` as each row writes it: its name, or with a parameter each of its
/// `sweep` values (its `timing` ones when `quick`).
fn spelled(e: &methods::Entry, quick: bool) -> Vec<String> {
    match e.param {
        None => vec![e.name.to_string()],
        Some(_) => {
            let list = if quick { e.timing } else { e.sweep };
            list.iter().map(|&p| methods::spell(e, p)).collect()
        }
    }
}

/// Why `row` is not rendered on `s`, if it is not: its technique's
/// [`crate::technique::AreaTechnique::report_limit`].
pub fn skip_reason(s: &ErrScene, row: &Row) -> Option<String> {
    let (max_s, why) = row
        .area
        .filter(|_| !row.point)?
        .technique()
        .report_limit()?;
    s.param.is_some_and(|p| p > max_s).then_some(why)
}

/// The rows `s` renders (those without a [`skip_reason`]).
pub fn scene_rows(s: &ErrScene, quick: bool) -> Vec<Row> {
    rows(s.family, quick)
        .into_iter()
        .filter(|r| skip_reason(s, r).is_none())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::Family;

    #[test]
    fn panel_names_are_the_serialised_names() {
        for f in Family::ALL {
            let json = serde_json::to_string(&f).unwrap();
            assert_eq!(json, format!("\"{}\"", f.name()));
        }
    }
}
