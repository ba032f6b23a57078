#version 450
// Tonemap: linear HDR radiance to display sRGB by the operator and exposure
// in the push constants (shaders/inc/tonemap.glsl). The EXR output is the
// linear value before this pass; only the PNG and the window see it.
#include "generated/layout.glsl"

layout(set = 0, binding = B_TONEMAP_HDR) uniform texture2D hdr_image;
layout(set = 0, binding = B_TONEMAP_SAMPLER) uniform sampler hdr_sampler;

layout(push_constant) uniform Params {
    vec4 exposure; // x: linear scale 2^EV
    ivec4 op;      // x: TONEMAP_* id
} params;

#include "inc/tonemap.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    vec3 c = texelFetch(sampler2D(hdr_image, hdr_sampler), ivec2(gl_FragCoord.xy), 0).rgb;
    out_color = vec4(display_transform(c, params.exposure.x, params.op.x), 1.0);
}
