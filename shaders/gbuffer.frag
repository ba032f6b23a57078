#version 450
// G-buffer pass, fragment stage: world position (w = 1 marks a covered
// pixel; the clear value 0 marks background), unit world normal, albedo,
// specular colour and shininess. All RGBA32F, so the lighting pass and the
// AOVs see exactly the values the oracle is recomputed from. Albedo is the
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

layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_specular;

void main() {
    out_position = vec4(world_position, 1.0);
    out_normal = vec4(normalize(world_normal), 0.0);
    out_albedo = vec4(draw.albedo.rgb * texture(sampler2D(base_color_texture, base_color_sampler), uv).rgb, 1.0);
    out_specular = draw.specular;
}
