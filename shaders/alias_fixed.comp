#version 450
// The importance table, pass 2 of 4 (docs/math.md section 12.3.1):
// invocation b adds every block's sums (the same order in each, so each
// finds the same total), makes its texels' shares s = n w / W in fixed
// point (by solid angle where the map is black) and sums its block's
// deficits and excesses. Twins: texel_weight, to_fixed and sweep_prefix in
// src/env/alias.rs.
#include "generated/layout.glsl"
#include "inc/fixed64.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_ALIAS_FIXED_TEXELS) readonly buffer Texels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_ALIAS_SUMS_IN) readonly buffer Sums {
    vec4 sums[];
};
layout(std430, set = 0, binding = B_ALIAS_SHARES) buffer Shares {
    uvec2 shares[];
};
layout(std430, set = 0, binding = B_ALIAS_BLOCK_PARTS) buffer Parts {
    uvec4 parts[];
};
layout(push_constant) uniform Push {
    int n;
    int block;
} pc;

// As alias_sums.comp's.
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
    int blocks = (pc.n + pc.block - 1) / pc.block;
    if (b >= blocks) {
        return;
    }
    vec2 total = vec2(0.0);
    for (int k = 0; k < blocks; k++) {
        total += sums[k].xy;
    }
    bool by_area = !(total.x > 0.0);
    float scale = float(pc.n) / (by_area ? total.y : total.x);
    uvec4 part = uvec4(0u);
    for (int i = b * pc.block; i < min(pc.n, (b + 1) * pc.block); i++) {
        uvec2 q = to_fixed(texel_weight(texels[i], by_area) * scale);
        shares[i] = q;
        part = fixed_add2(part, sweep_parts(q));
    }
    parts[b] = part;
}
