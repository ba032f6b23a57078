#version 450
// G-buffer pass, fragment stage: what lighting reads and no more. The unit
// world normal, octahedral in R16G16_SNORM; albedo in R16G16B16A16_UNORM;
// specular colour and shininess in R16G16B16A16_SFLOAT (shininess exact to
// 2048, to 1 part in 2048 above). Position is not stored: lighting
// reconstructs it from the depth buffer (reversed Z, 0 = background). The
// AOVs and the tests read what lighting decoded. Albedo is the
// material's base colour factor times its base colour texture (an sRGB
// image, so the sampler returns linear values; a white 1x1 texture when the
// material has none), sampled with the glTF sampler's filters and wrap
// modes and a CPU-built mip chain.
#include "generated/layout.glsl"

layout(set = 0, binding = B_GBUF_TEXTURE) uniform texture2D base_color_texture;
layout(set = 0, binding = B_GBUF_TEXTURE_SAMPLER) uniform sampler base_color_sampler;

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 albedo;
    vec4 specular;
} draw;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec2 uv;

// SPECULAR 0 (built as gbuffer_matte.frag.spv): no material of the scene
// has a specular term, and the pass has no specular attachment.
#ifndef SPECULAR
#define SPECULAR 1
#endif

layout(location = 0) out vec2 out_normal;
layout(location = 1) out vec4 out_albedo;
#if SPECULAR
layout(location = 2) out vec4 out_specular;
#endif

#include "inc/octahedral.glsl"

void main() {
    out_normal = oct_encode(normalize(world_normal));
    out_albedo = vec4(draw.albedo.rgb * texture(sampler2D(base_color_texture, base_color_sampler), uv).rgb, 1.0);
#if SPECULAR
    out_specular = draw.specular;
#endif
}
