//! The report's panels: the scenes each family renders (planes, spheres,
//! the bundled model, textured lights, shadows) at their parameters, and
//! [`scenes`], the list `report gpu-error` runs. What each renders is
//! [`super::scenes`]'s.

use super::scenes::*;
use crate::render::Shadows;
use crate::report::ReportError;
use crate::scene::{EnvironmentRef, Scene};
use crate::shading::light_texture::LightTexture;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The shadow modes of the shadowed panel: the registry's sweep (`quick`:
/// its quick counts).
pub fn shadow_rows(quick: bool) -> Vec<Shadows> {
    crate::technique::shadows::gpu_modes(if quick { |e| e.report } else { |e| e.sweep })
}

/// The sphere (radius 0.6, 0.4 above the floor) over a floor under a
/// 1.5-wide square light 3 up, as the shadow tests have it.
pub fn shadow_sphere_scene() -> Result<Scene, ReportError> {
    let toml = "[camera]\nkind = \"perspective\"\nposition = [0.0, 4.0, 6.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = 12.0\nalbedo = [0.7, 0.7, 0.7]\nspecular = [0.1, 0.1, 0.1]\nshininess = 8.0\n\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.0, 1.0, 0.0]\nradius = 0.6\nalbedo = [0.8, 0.4, 0.3]\nspecular = [0.2, 0.2, 0.2]\nshininess = 20.0\n\n\
         [[area_light]]\ncorner = [-0.75, 3.0, -0.75]\nedge1 = [1.5, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.5]\nradiance = [5.0, 5.0, 5.0]\n";
    Ok(Scene::parse(toml, Path::new("shadow-sphere.toml"))?)
}

/// The shadowed panel's scenes: each geometry under its rectangle light,
/// then under `map` alone.
fn shadow_scenes(map: &Path, quick: bool) -> Result<Vec<ErrScene>, ReportError> {
    let mut geometry = vec![("sphere", shadow_sphere_scene()?)];
    if !quick {
        for (name, model) in [
            ("model", crate::scene::demo::bundled_model()),
            ("bunny", crate::scene::demo::bundled_bunny()),
        ] {
            let mut m = Scene::from_model(&model, None)?;
            m.environment = None;
            geometry.push((name, m));
        }
    }
    let mut v = Vec::new();
    for (name, scene) in geometry {
        let mut lit_by_map = scene.clone();
        lit_by_map.lights.clear();
        lit_by_map.punctual_lights.clear();
        lit_by_map.environment = Some(env_ref(map));
        v.push(ErrScene {
            name: format!("shadow-{name}-light"),
            family: Family::Shadowed,
            scene,
            map: None,
            param: None,
        });
        v.push(ErrScene {
            name: format!("shadow-{name}-{}", map_name(map)),
            family: Family::Shadowed,
            scene: lit_by_map,
            map: Some(0),
            param: None,
        });
    }
    Ok(v)
}

/// Map names (`studio`) from their paths.
fn map_name(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map".into())
}

pub(super) fn env_ref(path: &Path) -> EnvironmentRef {
    EnvironmentRef::equirect(path)
}

/// A number as TOML writes it.
fn v3(v: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
}

/// A Lambertian plane (albedo 0.8) under two unit squares facing down at
/// height `h = sqrt(d2a)`, 1.5 apart, one orange and one teal: with one
/// light a Lambert render's hue and saturation would not depend on the
/// kernel at all (a scalar), so the paper's HSI measures need two colours,
/// chosen so that the saturation depends on the ratio of the two lights'
/// irradiance everywhere (the least channel's weights are not in the
/// proportion of the channel sums: with orange (1, 0.6, 0) and teal
/// (0.3, 0.75, 0.6), `dS/dt` is about 1 at equal irradiance).
pub fn plane_scene(d2a: f64) -> Result<Scene, ReportError> {
    let h = d2a.sqrt();
    // Irradiance about L A / h^2 far away: keep the image's scale near 1.
    let k = 2.0 * d2a.max(1.0);
    let light = |x: f64, c: [f64; 3]| {
        format!(
            "[[area_light]]\ncorner = {}\nedge1 = [1.0, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.0]\nradiance = {}\n",
            v3([x - 0.5, h, -0.5]),
            v3(c.map(|c| c * k))
        )
    };
    let toml = format!(
        "[camera]\nkind = \"perspective\"\nposition = [0.0, 3.0, 3.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = 12.0\nalbedo = [0.8, 0.8, 0.8]\n\n{}\n{}",
        light(-0.75, [1.0, 0.6, 0.0]),
        light(0.75, [0.3, 0.75, 0.6]),
    );
    Ok(Scene::parse(&toml, Path::new("plane.toml"))?)
}

/// The textured panel's two textures: `photo`, the bundled forest map (a
/// photograph) as exact 32 x 16 block means; `checker`, 8 x 8 texels of
/// 0.2 and 1 with one texel (row 2, column 5) at 40, a hot spot the
/// light's cheap forms must place.
pub fn panel_textures(
    forest: &Path,
) -> Result<[(&'static str, Arc<LightTexture>); 2], ReportError> {
    let photo = LightTexture::load(forest)
        .map_err(|e| ReportError::Render(crate::render::RenderError::Unsupported(e.to_string())))?;
    let photo = LightTexture::new(
        "photo (forest.exr, 32x16 block means)",
        32,
        16,
        photo.block_means(32, 16),
    )
    .map_err(|e| ReportError::Render(crate::render::RenderError::Unsupported(e.to_string())))?;
    let checker: Vec<[f64; 3]> = (0..64)
        .map(|k| match (k / 8, k % 8) {
            (2, 5) => [40.0; 3],
            (i, j) if (i + j) % 2 == 0 => [1.0; 3],
            _ => [0.2; 3],
        })
        .collect();
    let checker = LightTexture::new("checker with one hot texel", 8, 8, checker)
        .map_err(|e| ReportError::Render(crate::render::RenderError::Unsupported(e.to_string())))?;
    Ok([("photo", Arc::new(photo)), ("checker", Arc::new(checker))])
}

/// A plane (albedo 0.8, specular 0.2 at s = 16) under one unit square
/// light facing down at height `sqrt(d2a)`, textured by `tex` (its
/// radiance scaled by `2 max(d2a, 1)` over the texture's mean luminance,
/// as the plane panel's, to keep the image's scale near 1).
pub fn textured_plane_scene(d2a: f64, tex: &Arc<LightTexture>) -> Result<Scene, ReportError> {
    let h = d2a.sqrt();
    let mean = (tex.mean[0] + tex.mean[1] + tex.mean[2]) / 3.0;
    let k = 2.0 * d2a.max(1.0) / mean.max(1e-9);
    let toml = format!(
        "[camera]\nkind = \"perspective\"\nposition = [0.0, 3.0, 3.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 50.0\n\n\
         [[object]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nsize = 12.0\nalbedo = [0.8, 0.8, 0.8]\nspecular = [0.2, 0.2, 0.2]\nshininess = 16.0\n\n\
         [[area_light]]\ncorner = {}\nedge1 = [1.0, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.0]\nradiance = {}\n",
        v3([-0.5, h, -0.5]),
        v3([k, k, k]),
    );
    let mut scene = Scene::parse(&toml, Path::new("textured-plane.toml"))?;
    scene.lights[0] = scene.lights[0]
        .clone()
        .with_texture(tex.clone())
        .map_err(|e| ReportError::Render(crate::render::RenderError::Unsupported(e.to_string())))?;
    Ok(scene)
}

/// A unit sphere with albedo 0 and specular 1 (only the lobe integral `S`
/// shows) under a 1.5 x 1 light above and in front of it, facing it.
pub fn phong_sphere_scene(s: u32) -> Result<Scene, ReportError> {
    // d = (0, 0.6, 0.8): centre 3 d; e1 = 1.5 x, e2 = x cross d (so that
    // e1 x e2 = -1.5 d: toward the sphere).
    let centre = [0.0, 1.8, 2.4];
    let (e1, e2) = ([1.5, 0.0, 0.0], [0.0, -0.8, 0.6]);
    let corner = std::array::from_fn(|c| centre[c] - 0.5 * (e1[c] + e2[c]));
    let toml = format!(
        "[camera]\nkind = \"perspective\"\nposition = [0.0, 0.3, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 35.0\n\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nalbedo = [0.0, 0.0, 0.0]\nspecular = [1.0, 1.0, 1.0]\nshininess = {s}.0\n\n\
         [[area_light]]\ncorner = {}\nedge1 = {}\nedge2 = {}\nradiance = [4.0, 4.0, 4.0]\n",
        v3(corner),
        v3(e1),
        v3(e2)
    );
    Ok(Scene::parse(&toml, Path::new("phong-sphere.toml"))?)
}

/// A Lambertian sphere (albedo 0.8) filling most of the frame, with the
/// demo's rectangle light (used only by the point-light baseline).
pub fn lambert_sphere_scene(map: &Path) -> Result<Scene, ReportError> {
    let toml = "[camera]\nkind = \"perspective\"\nposition = [0.0, 0.0, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y_degrees = 40.0\n\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nalbedo = [0.8, 0.8, 0.8]\n\n\
         [[area_light]]\ncorner = [-0.75, 2.5, -0.5]\nedge1 = [1.5, 0.0, 0.0]\nedge2 = [0.0, 0.0, 1.0]\nradiance = [12.0, 11.0, 10.0]\n";
    let mut scene = Scene::parse(toml, Path::new("sphere.toml"))?;
    scene.environment = Some(env_ref(map));
    Ok(scene)
}

/// A unit sphere with albedo 0 and specular 1 at shininess `s` under `map`
/// (the glossy term alone), framed as the Lambertian sphere, with its
/// rectangle light (used only by the point-light baseline).
pub fn phong_sphere_env_scene(map: &Path, s: u32) -> Result<Scene, ReportError> {
    let mut scene = lambert_sphere_scene(map)?;
    for o in &mut scene.objects {
        o.material.albedo = [0.0; 3];
        o.material.specular = [1.0; 3];
        o.material.shininess = s as f64;
    }
    Ok(scene)
}

/// The bundled model under `map`, made metallic: glTF materials get
/// metallic 1 and roughness 0.3 (shininess 245 by docs/math.md section
/// 13.1's mapping, their textures kept), the others specular gold at the
/// same shininess.
pub fn glossy_model_scene(model: &Path, map: &Path) -> Result<Scene, ReportError> {
    let mut scene = Scene::from_model(model, Some(map))?;
    scene.environment = Some(env_ref(map));
    for o in &mut scene.objects {
        let m = &mut o.material;
        match &mut m.pbr {
            Some(p) => {
                p.metallic = 1.0;
                p.roughness = 0.3;
            }
            None => {
                m.albedo = [0.05, 0.04, 0.02];
                m.specular = [1.0, 0.78, 0.34];
                m.shininess = 245.0;
            }
        }
    }
    Ok(scene)
}

/// The `d^2/A` values of the plane and the shininesses of the Phong sphere
/// (under a rectangle light, and under a map).
pub const PLANE_D2A: [f64; 9] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
pub const PHONG_S: [u32; 5] = [1, 8, 24, 100, 1000];
/// The textured panel's heights (fewer than the plane's: every row's
/// reference sums every texel's rectangle at every pixel).
pub const TEXTURED_D2A: [f64; 5] = [0.25, 1.0, 4.0, 16.0, 64.0];
pub const PHONG_ENV_S: [u32; 5] = [1, 8, 64, 512, 10_000];

/// The report's scenes under `maps` (`quick`: one of each area family but
/// the model's, the demo and the Lambertian sphere under each map).
pub fn scenes(maps: &[PathBuf], quick: bool) -> Result<Vec<ErrScene>, ReportError> {
    let demo = crate::scene::demo::scene()?;
    let model = crate::scene::demo::bundled_model();
    let mut v = vec![ErrScene {
        name: "demo".into(),
        family: Family::DemoArea,
        scene: demo.clone(),
        map: None,
        param: None,
    }];
    let d2as: &[f64] = if quick { &[1.0] } else { &PLANE_D2A };
    for &d in d2as {
        v.push(ErrScene {
            name: format!("plane-d2a-{d}"),
            family: Family::Plane,
            scene: plane_scene(d)?,
            map: None,
            param: Some(d),
        });
    }
    let forest = crate::scene::demo::bundled_maps()
        .into_iter()
        .find(|m| map_name(m) == "forest");
    if let Some(forest) = forest {
        let d2as: &[f64] = if quick { &[1.0] } else { &TEXTURED_D2A };
        for (name, tex) in panel_textures(&forest)? {
            for &d in d2as {
                v.push(ErrScene {
                    name: format!("textured-{name}-d2a-{d}"),
                    family: Family::TexturedPlane,
                    scene: textured_plane_scene(d, &tex)?,
                    map: None,
                    param: Some(d),
                });
            }
        }
    }
    let ss: &[u32] = if quick { &[24] } else { &PHONG_S };
    for &s in ss {
        v.push(ErrScene {
            name: format!("phong-sphere-s{s}"),
            family: Family::PhongSphere,
            scene: phong_sphere_scene(s)?,
            map: None,
            param: Some(s as f64),
        });
    }
    if !quick {
        let mut m = Scene::from_model(&model, None)?;
        m.environment = None;
        v.push(ErrScene {
            name: "model".into(),
            family: Family::ModelArea,
            scene: m,
            map: None,
            param: None,
        });
    }
    for (k, map) in maps.iter().enumerate() {
        let name = map_name(map);
        let mut d = demo.clone();
        d.environment = Some(env_ref(map));
        v.push(ErrScene {
            name: format!("demo-{name}"),
            family: Family::DemoEnv,
            scene: d,
            map: Some(k),
            param: None,
        });
        v.push(ErrScene {
            name: format!("sphere-{name}"),
            family: Family::SphereEnv,
            scene: lambert_sphere_scene(map)?,
            map: Some(k),
            param: None,
        });
        if !quick {
            let mut m = Scene::from_model(&model, Some(map))?;
            m.environment = Some(env_ref(map));
            v.push(ErrScene {
                name: format!("model-{name}"),
                family: Family::ModelEnv,
                scene: m,
                map: Some(k),
                param: None,
            });
        }
        let ss: &[u32] = if quick { &[64] } else { &PHONG_ENV_S };
        for &sh in ss {
            v.push(ErrScene {
                name: format!("phong-sphere-{name}-s{sh}"),
                family: Family::PhongSphereEnv,
                scene: phong_sphere_env_scene(map, sh)?,
                map: Some(k),
                param: Some(sh as f64),
            });
        }
        if !quick {
            v.push(ErrScene {
                name: format!("model-glossy-{name}"),
                family: Family::ModelEnvGlossy,
                scene: glossy_model_scene(&model, map)?,
                map: Some(k),
                param: None,
            });
        }
    }
    if let Some(map) = maps.first() {
        v.extend(shadow_scenes(map, quick)?);
    }
    Ok(v)
}
