#version 450
// Tonemap: linear HDR radiance to display sRGB. Operator: exposure scale,
// then Reinhard per channel, c / (1 + c), then the sRGB transfer function
// (IEC 61966-2-1). Per channel, so hue shifts in bright areas; chosen
// because it is simple to state and to invert: the EXR output is the
// linear value, the PNG only a preview.
#include "generated/layout.glsl"

layout(set = 0, binding = B_TONEMAP_HDR) uniform texture2D hdr_image;
layout(set = 0, binding = B_TONEMAP_SAMPLER) uniform sampler hdr_sampler;

layout(push_constant) uniform Params {
    vec4 exposure; // x
} params;

layout(location = 0) out vec4 out_color;

float srgb_encode(float c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

void main() {
    vec3 c = texelFetch(sampler2D(hdr_image, hdr_sampler), ivec2(gl_FragCoord.xy), 0).rgb;
    c = max(c * params.exposure.x, vec3(0.0));
    c = c / (1.0 + c);
    out_color = vec4(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b), 1.0);
}
