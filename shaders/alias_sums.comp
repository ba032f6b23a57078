#version 450
// The importance table of the environment's shadow rays, pass 1 of 4
// (docs/math.md section 12.3.1): invocation b sums its block of texels'
// weights (mean radiance times solid angle) and solid angles. Twin:
// texel_weight in src/env/alias.rs.
#include "generated/layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_ALIAS_TEXELS) readonly buffer Texels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_ALIAS_BLOCK_SUMS) buffer Sums {
    vec4 sums[];
};
layout(push_constant) uniform Push {
    int n;
    int block;
} pc;

float texel_weight(vec4 t, bool by_area) {
    if (by_area) {
        return t.w;
    }
    // Negative (or NaN) radiance counts as none: GLSL's max leaves NaN
    // undefined, a comparison does not.
    float w = (t.r + t.g + t.b) / 3.0 * t.w;
    return w > 0.0 ? w : 0.0;
}

void main() {
    int b = int(gl_GlobalInvocationID.x);
    if (b * pc.block >= pc.n) {
        return;
    }
    vec2 sum = vec2(0.0);
    for (int i = b * pc.block; i < min(pc.n, (b + 1) * pc.block); i++) {
        sum += vec2(texel_weight(texels[i], false), texels[i].w);
    }
    sums[b] = vec4(sum, 0.0, 0.0);
}
