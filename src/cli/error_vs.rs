//! `render --error-vs`: a frame measured against its f64 reference
//! ([`closedlight::reference::image`]), or with `--footprint` the
//! accumulated picture against its footprint reference
//! ([`closedlight::reference::footprint`]).

use anyhow::{Result, bail};
use closedlight::reference::footprint::{Footprint, Lights, footprint_image, picture_error};
use closedlight::reference::surface::SceneSurfaces;
use closedlight::render::background::background_along;
use closedlight::render::{Accumulation, Readback, Renderer, render_accumulated};
use closedlight::technique::{AreaMethod, EnvMethod, EnvPhongMethod};
use std::path::Path;

/// `render --error-vs`: the frame again with every G-buffer AOV and the HDR
/// image read back (shadows kept against `exact`, which is then the exact
/// shadowed reference; off against named methods), the reference per
/// pixel in f64 (two threads, Monte Carlo seeded per pixel), the summary
/// on stdout and the error image if asked. With `footprint`, the mean of
/// the accumulation's samples instead, against the reference integrated
/// over each pixel's footprint, with its error by region.
pub(super) fn error_vs(
    renderer: &mut Renderer,
    scene: &closedlight::scene::Scene,
    env: Option<&closedlight::env::Environment>,
    settings: &closedlight::render::RenderSettings,
    reference: &str,
    out: Option<&Path>,
    footprint: Option<(Footprint, &Accumulation)>,
) -> Result<()> {
    use closedlight::reference::image::{error_image, frame_error, reference_image_textured};
    let (area, textured, env_ref, glossy_ref) = reference_methods(settings, reference)?;
    if settings.area_method.is_some_and(AreaMethod::is_baseline) {
        bail!("--error-vs: the point baseline has no reference; render a closed-form method");
    }
    let has_textured = scene.lights.iter().any(|l| l.texture().is_some());
    let name = [
        area.map(|m| m.to_string()),
        textured.filter(|_| has_textured).map(|m| m.to_string()),
        env.and(env_ref).map(|m| m.to_string()),
        env.and(glossy_ref).map(|m| m.to_string()),
    ]
    .into_iter()
    .flatten()
    .collect::<Vec<_>>()
    .join(",");
    // Against the exact reference, a shadowed frame is compared with the
    // exact shadowed reference (section 12.2); against a named method, the
    // shading alone, unshadowed.
    let shadows = match settings.shadows {
        s if reference == "exact" => s,
        _ => closedlight::technique::shadows::UNSHADOWED,
    };
    let light = env.map(|e| closedlight::reference::image::EnvLight {
        env: e,
        diffuse: env_ref,
        glossy: glossy_ref,
        turn: closedlight::env::rotation::rotation_cos_sin(settings.env_rotation_deg),
    });
    // The truth shadows the map too (PCSS does not: that is its error).
    let occluders = shadows
        .is_on()
        .then(|| closedlight::reference::visibility::Occluders::new(scene, env))
        .transpose()?;
    let turn = closedlight::env::rotation::rotation_cos_sin(settings.env_rotation_deg);
    let occlusion = occluders.as_ref().map(|o| o.exact().turned(turn));
    let name = if shadows.is_on() {
        format!("{name},{}", shadows.reference())
    } else {
        name
    };
    let (per_pixel, size, summary) = match footprint {
        Some((fp, acc)) => {
            // run() refuses --footprint without `exact` before any frame.
            debug_assert_eq!(reference, "exact");
            // The picture: the accumulated mean, against its footprint.
            let compared = closedlight::render::RenderSettings {
                readback: Readback {
                    hdr: true,
                    ..Readback::NONE
                },
                ..settings.clone()
            };
            let frame = render_accumulated(renderer, scene, env, &compared, acc)?;
            let lights = Lights {
                area,
                textured,
                env: light,
                shadow: occlusion,
            };
            let scale = scene.environment.as_ref().map_or(1.0, |e| e.intensity);
            let along = background_along(settings.background, env.map(|e| &e.cube), scale);
            let background = |d| along(closedlight::env::rotation::env_to_map(d, turn));
            let surfaces = SceneSurfaces::new(scene)?;
            let size = (frame.width, frame.height);
            let refs = footprint_image(scene, &surfaces, size, fp, lights, &background);
            let (per_pixel, summary) = picture_error(&frame.beauty, &refs, fp, &name);
            (per_pixel, size, serde_json::to_string(&summary)?)
        }
        None => {
            let compared = closedlight::render::RenderSettings {
                shadows,
                readback: Readback::ALL,
                ..settings.clone()
            };
            let frame = renderer.render(scene, env, &compared)?;
            let methods = (area, textured);
            let refs = reference_image_textured(&frame, scene, methods, light, occlusion, None);
            let (per_pixel, summary) = frame_error(&frame, &refs, &name);
            let size = (frame.width, frame.height);
            (per_pixel, size, serde_json::to_string(&summary)?)
        }
    };
    if let Some(path) = out {
        error_image(&per_pixel, size.0, size.1)
            .save(path)
            .map_err(|e| anyhow::anyhow!("--error-out {}: {e}", path.display()))?;
    }
    println!("{summary}");
    Ok(())
}

/// The methods the reference computes each quantity by: each setting's
/// exact method (textured lights against their texel sums), or for
/// `reference` other than `exact` the comma-separated methods it names,
/// each in place of its kind's.
type ReferenceMethods = (
    Option<AreaMethod>,
    Option<closedlight::technique::TexturedMethod>,
    Option<EnvMethod>,
    Option<EnvPhongMethod>,
);

fn reference_methods(
    settings: &closedlight::render::RenderSettings,
    reference: &str,
) -> Result<ReferenceMethods> {
    let mut area = settings.area_method.map(AreaMethod::reference);
    let mut textured = settings
        .textured_method
        .map(closedlight::technique::TexturedMethod::reference);
    let mut env_ref = settings.env_method.map(EnvMethod::reference);
    let mut glossy_ref = settings.env_phong_method.map(EnvPhongMethod::reference);
    if reference != "exact" {
        for part in reference.split(',').map(str::trim) {
            let family = part.split_once(':').map_or(part, |(name, _)| name);
            if closedlight::methods::find(closedlight::methods::ENV_PHONG_METHODS, family).is_some()
            {
                glossy_ref = Some(
                    part.parse()
                        .map_err(|e| anyhow::anyhow!("--error-vs {part}: {e}"))?,
                );
            } else if closedlight::methods::find(closedlight::methods::TEXTURED_METHODS, family)
                .is_some()
            {
                textured = Some(
                    part.parse()
                        .map_err(|e| anyhow::anyhow!("--error-vs {part}: {e}"))?,
                );
            } else if closedlight::methods::find(closedlight::methods::ENV_METHODS, family)
                .is_some()
            {
                env_ref = Some(
                    part.parse()
                        .map_err(|e| anyhow::anyhow!("--error-vs {part}: {e}"))?,
                );
            } else {
                area = Some(
                    part.parse()
                        .map_err(|e| anyhow::anyhow!("--error-vs {part}: {e}"))?,
                );
            }
        }
    }
    Ok((area, textured, env_ref, glossy_ref))
}
