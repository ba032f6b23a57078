//! A frame's lights in the lighting pass's loop order, and the pipelines
//! a frame would use made ahead of it ([`Renderer::warm`]).

use super::{Renderer, Variant, fingerprint, gbuffer_variant};
use crate::env::Environment;
use crate::render::{RenderError, RenderSettings};
use crate::scene::Scene;
use crate::shading::light::Emitter;

/// What [`Renderer::light_order`] returns: the lights in loop order, each
/// record's (word, shadow slot), the first two loops' counts.
pub(super) type LightOrder = (Vec<Emitter>, Vec<(f32, u32)>, [u32; 2]);

impl Renderer {
    /// The lighting variant of a frame of `scene` at `s` before its lights
    /// are ordered ([`Renderer::light_order`] sets its loops), checked
    /// against the device and the frame.
    pub(super) fn frame_variant(
        &self,
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<Variant, RenderError> {
        let mut variant = Variant::for_frame(scene, env, s)?;
        // Without independent blending the AOVs would blend as the image does.
        if variant.accumulate && variant.aov && !self.gpu.independent_blend {
            variant.accumulate = false;
            variant.fused_tonemap = !s.readback.hdr && !variant.denoise;
        }
        crate::render::check_frame(scene, s, variant, (&self.gpu.device_name, env.is_some()))?;
        Ok(variant)
    }

    /// The shaded lights (culled, in the scene's order), and those lights in
    /// the lighting pass's loop order with each record's (word, shadow
    /// slot) and the first two loops' counts ([`crate::render::in_loop_order`]),
    /// for a frame of the scene uploaded last; `variant`'s loops set from
    /// them and its lighting pipeline made.
    pub(super) fn light_order(
        &mut self,
        scene: &Scene,
        s: &RenderSettings,
        variant: &mut Variant,
    ) -> Result<(Vec<Emitter>, LightOrder), RenderError> {
        let bounds = self.scene.as_ref().map_or(&[][..], |g| &g.bounds[..]);
        let shaded = crate::render::shaded_lights(&scene.lights, bounds, s.omit.light_culling);
        let order = crate::render::in_loop_order(s, &shaded, bounds, !self.gpu.cpu_device);
        variant.area_loops = crate::render::area_loops(s, order.2, order.0.len());
        self.lighting_pipeline(*variant)?;
        Ok((shaded, order))
    }

    /// Makes the pipelines a frame of `scene` at `s` would use, without
    /// rendering it: the preview warms its moving frames' (the motion
    /// tier's variant) during its first frame, which the frame rate does
    /// not count, instead of stalling the first moving frame (377 ms on
    /// lavapipe). `scene` must be the one the last frame rendered (its
    /// lights' reach is the uploaded boxes); otherwise this does nothing.
    pub fn warm(
        &mut self,
        scene: &Scene,
        env: Option<&Environment>,
        s: &RenderSettings,
    ) -> Result<(), RenderError> {
        if self
            .scene
            .as_ref()
            .is_none_or(|g| g.fingerprint != fingerprint(scene))
        {
            return Ok(());
        }
        let mut variant = self.frame_variant(scene, env, s)?;
        self.light_order(scene, s, &mut variant)?;
        self.gbuffer_pipeline(gbuffer_variant(scene, variant))?;
        Ok(())
    }
}
