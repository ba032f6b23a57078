//! What the renderer's pipelines are made from: the SPIR-V `build.rs`
//! compiled (the G-buffer in each variant, the fullscreen, shadow and
//! tonemap passes), the include-resolved lighting and probe sources it
//! compiles per variant at run time, the vertex layout and each set's
//! bindings.

use super::Variant;
use super::layout::*;
use crate::scene::Scene;
use crate::shader_compiler::Resolved;
use ash::vk;

pub(super) const GBUFFER_VERT: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer.vert.spv"));
/// The G-buffer fragment shader in each variant, indexed by
/// `specular + 2 emissive + 4 textured` (see [`gbuffer_variant`]).
pub(super) const GBUFFER_FRAGS: [&[u8]; 8] = [
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_000.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_100.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_010.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_110.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_001.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_101.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_011.frag.spv")),
    include_bytes!(concat!(env!("OUT_DIR"), "/gbuffer_111.frag.spv")),
];

/// The G-buffer variant of a frame: `specular + 2 emissive + 4 textured`,
/// textured when some material has a texture in any slot.
pub(super) fn gbuffer_variant(scene: &Scene, variant: Variant) -> usize {
    let textured = scene
        .objects
        .iter()
        .any(|o| o.material.texture_slots().iter().any(Option::is_some));
    variant.specular as usize + 2 * variant.emissive as usize + 4 * textured as usize
}
/// The vertex layout of the G-buffer and shadow passes: position, normal,
/// uv, tangent (48 bytes).
pub(super) const VERTEX_ATTRIBUTES: [(u32, vk::Format, u32); 4] = [
    (0, vk::Format::R32G32B32_SFLOAT, 0),
    (1, vk::Format::R32G32B32_SFLOAT, 12),
    (2, vk::Format::R32G32_SFLOAT, 24),
    (3, vk::Format::R32G32B32A32_SFLOAT, 32),
];
pub(super) const VERTEX_STRIDE: u32 = 48;

/// The G-buffer pass's targets for a frame with (`specular`, `emissive`):
/// indices into [`Targets::gbuffer`], in location order.
pub(super) fn gbuffer_channels(specular: bool, emissive: bool) -> Vec<usize> {
    let mut c = vec![0, 1];
    if specular {
        c.push(2);
    }
    if emissive {
        c.push(3);
    }
    c
}

/// The G-buffer set's bindings: five textures, their samplers, the
/// material records (`shaders/layout.txt`, set `gbuffer`).
pub(super) fn gbuffer_bindings() -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    set_layout(GbufferBinding::ALL.map(|b| (b.binding(), b.kind())))
}
pub(super) const FULLSCREEN_VERT: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/fullscreen.vert.spv"));
pub(super) const SHADOW_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/shadow.frag.spv"));
pub(super) const TONEMAP_FRAG: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/tonemap.frag.spv"));
pub(super) const LIGHTING_SRC: &str = include_str!(concat!(env!("OUT_DIR"), "/lighting.frag.glsl"));
pub(super) const LIGHTING_LINES: &str =
    include_str!(concat!(env!("OUT_DIR"), "/lighting.frag.lines"));
pub(super) const PROBE_SRC: &str = include_str!(concat!(env!("OUT_DIR"), "/probe.frag.glsl"));
pub(super) const PROBE_LINES: &str = include_str!(concat!(env!("OUT_DIR"), "/probe.frag.lines"));

/// SPIR-V bytes as the 32-bit words Vulkan takes.
pub(super) fn spirv_words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// The lighting set's layout (`shaders/layout.txt`, set `lighting`).
pub(super) fn lighting_bindings() -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    set_layout(LightingBinding::ALL.map(|b| (b.binding(), b.kind())))
}

/// The probe's set layout (`shaders/layout.txt`, set `probe`).
pub(super) fn probe_bindings() -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    set_layout(ProbeBinding::ALL.map(|b| (b.binding(), b.kind())))
}

/// An embedded include-resolved shader source and its line map.
pub(super) fn resolved(text: &str, lines: &str) -> Resolved {
    Resolved {
        text: text.to_string(),
        lines: lines
            .lines()
            .map(|l| {
                let (f, n) = l.rsplit_once(':').unwrap_or((l, "0"));
                (f.to_string(), n.parse().unwrap_or(0))
            })
            .collect(),
        files: Vec::new(),
    }
}
