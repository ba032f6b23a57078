#version 450
// The faces' DCT tables, pass 1 of 2 (docs/math.md section 5.7):
// invocation r = (face * M + row) * M + i sums row `row` of face `face`
// against cos(pi i (col + 1/2) / M), for the three images the DCT methods
// read: the radiance L, the folded L / |q|^4 and the weight 1 / |q|^4
// (the residual's tables are the folded minus the face's mean times the
// weight's: linear, so made on the CPU from these). Twin: dct_row_sums in
// src/env/dct.rs.
#include "generated/layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_DCT_CUBE) readonly buffer CubeTexels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_DCT_ROWS) buffer Rows {
    vec4 rows[];
};
layout(push_constant) uniform Push {
    int m;
} pc;

// |q|^4 at the centre of texel (col, row) of an m-sized face, q = (s, t, 1).
float cube_point_length4(int col, int row, int m) {
    float s = -1.0 + (2.0 * float(col) + 1.0) / float(m);
    float t = -1.0 + (2.0 * float(row) + 1.0) / float(m);
    float q2 = 1.0 + s * s + t * t;
    return q2 * q2;
}

// cos(pi i (2 c + 1) / (2 m)), its argument reduced in integers to
// (-pi, pi], where Vulkan bounds cos's error (an f32 argument up to pi m
// is not).
float dct_cos(int i, int c, int m) {
    int n = (i * (2 * c + 1)) % (4 * m);
    if (n > 2 * m) {
        n -= 4 * m;
    }
    return cos(3.14159265358979 * float(n) / float(2 * m));
}

void dct_row_sums(int face, int row, int i, int m) {
    vec3 radiance = vec3(0.0);
    vec3 folded = vec3(0.0);
    float weight = 0.0;
    for (int col = 0; col < m; col++) {
        float c = dct_cos(i, col, m);
        float w = 1.0 / cube_point_length4(col, row, m);
        vec3 l = texels[(face * m + row) * m + col].rgb;
        radiance += c * l;
        folded += (c * w) * l;
        weight += c * w;
    }
    int at = 3 * ((face * m + row) * m + i);
    rows[at] = vec4(radiance, 0.0);
    rows[at + 1] = vec4(folded, 0.0);
    rows[at + 2] = vec4(weight, 0.0, 0.0, 0.0);
}

void main() {
    int m = pc.m;
    int r = int(gl_GlobalInvocationID.x);
    if (r >= 6 * m * m) {
        return;
    }
    dct_row_sums(r / (m * m), (r / m) % m, r % m, m);
}
