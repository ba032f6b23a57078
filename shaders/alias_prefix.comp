#version 450
// The importance table, pass 3 of 4 (docs/math.md section 12.3.1):
// invocation b adds the blocks' parts before its own, then writes each of
// its texels' inclusive prefix sums uvec4(D, E) of the light texels'
// deficits and the heavy texels' excesses. Exact, in fixed point. Twin:
// sweep_prefix in src/env/alias.rs.
#include "generated/layout.glsl"
#include "inc/fixed64.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_ALIAS_SHARES_IN) readonly buffer Shares {
    uvec2 shares[];
};
layout(std430, set = 0, binding = B_ALIAS_PARTS_IN) readonly buffer Parts {
    uvec4 parts[];
};
layout(std430, set = 0, binding = B_ALIAS_PREFIX) buffer Prefix {
    uvec4 prefix[];
};
layout(push_constant) uniform Push {
    int n;
    int block;
} pc;

void main() {
    int b = int(gl_GlobalInvocationID.x);
    if (b * pc.block >= pc.n) {
        return;
    }
    uvec4 sum = uvec4(0u);
    for (int k = 0; k < b; k++) {
        sum = fixed_add2(sum, parts[k]);
    }
    for (int i = b * pc.block; i < min(pc.n, (b + 1) * pc.block); i++) {
        sum = fixed_add2(sum, sweep_parts(shares[i]));
        prefix[i] = sum;
    }
}
