#version 450
// The block means of env-phong-blocks:K on the GPU (docs/math.md section
// 5.7): invocation r = (face * K + row) * K + col is the solid-angle-
// weighted mean radiance of the block's M/K x M/K texels, the texels read
// row by row (each texel's exact solid angle in w: the cube's geometry,
// the same for every map of its size). Twin: block_mean in
// src/shading/env_phong.rs.
#include "generated/layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_BLOCK_CUBE) readonly buffer CubeTexels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_BLOCK_OUT) buffer Out {
    vec4 means[];
};
layout(push_constant) uniform Push {
    int m;
    int k;
} pc;

vec3 block_mean(int face, int row, int col, int m, int k) {
    int b = m / k;
    vec3 sum = vec3(0.0);
    float w = 0.0;
    for (int tr = row * b; tr < (row + 1) * b; tr++) {
        for (int tc = col * b; tc < (col + 1) * b; tc++) {
            vec4 t = texels[(face * m + tr) * m + tc];
            sum += t.rgb * t.w;
            w += t.w;
        }
    }
    return sum / w;
}

void main() {
    int k = pc.k;
    int r = int(gl_GlobalInvocationID.x);
    if (r >= 6 * k * k) {
        return;
    }
    means[r] = vec4(block_mean(r / (k * k), (r / k) % k, r % k, pc.m, k), 0.0);
}
