//! `render --error-vs`: a frame measured against its f64 reference
//! ([`closedlight::reference::image`]).

use anyhow::{Result, bail};
use closedlight::render::{Readback, Renderer};
use closedlight::technique::{AreaMethod, EnvMethod, EnvPhongMethod};
use std::path::Path;

/// `render --error-vs`: the frame again with every G-buffer AOV and the HDR
/// image read back (shadows kept against `exact`, which is then the exact
/// shadowed reference; off against named methods), the reference per
/// pixel in f64 (two threads, Monte Carlo seeded per pixel), the summary
/// on stdout and the error image if asked.
pub(super) fn error_vs(
    renderer: &mut Renderer,
    scene: &closedlight::scene::Scene,
    env: Option<&closedlight::env::Environment>,
    settings: &closedlight::render::RenderSettings,
    reference: &str,
    out: Option<&Path>,
) -> Result<()> {
    use closedlight::reference::image::{error_image, frame_error, reference_image_textured};
    let mut area = settings.area_method.map(AreaMethod::reference);
    // Textured lights against their texel sums (their method's quantity).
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
    let compared = closedlight::render::RenderSettings {
        shadows,
        readback: Readback::ALL,
        ..settings.clone()
    };
    let frame = renderer.render(scene, env, &compared)?;
    let light = env.map(|e| closedlight::reference::image::EnvLight {
        env: e,
        diffuse: env_ref,
        glossy: glossy_ref,
    });
    // The truth shadows the map too (PCSS does not: that is its error).
    let occluders = shadows
        .is_on()
        .then(|| closedlight::reference::visibility::Occluders::new(scene, env))
        .transpose()?;
    let occlusion = occluders.as_ref().map(|o| o.exact());
    let refs = reference_image_textured(&frame, scene, (area, textured), light, occlusion, None);
    let name = if shadows.is_on() {
        format!("{name},{}", shadows.reference())
    } else {
        name
    };
    let (per_pixel, summary) = frame_error(&frame, &refs, &name);
    if let Some(path) = out {
        error_image(&per_pixel, frame.width, frame.height)
            .save(path)
            .map_err(|e| anyhow::anyhow!("--error-out {}: {e}", path.display()))?;
    }
    println!("{}", serde_json::to_string(&summary)?);
    Ok(())
}
