#version 450
// The faces' DCT tables, pass 2 of 2 (docs/math.md section 5.7):
// invocation r = (face * M + j) * M + i sums pass 1's row sums of
// frequency i down the face's rows against cos(pi j (row + 1/2) / M), and
// scales them to the cosine series through the texel centres: c_ij =
// alpha_i^2 alpha_j^2 X_ij, alpha_0^2 = 1/M, alpha_k^2 = 2/M (as
// src/env/dct.rs). Twin: dct_col_sums in src/env/dct.rs.
#include "generated/layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_DCT_ROWS_IN) readonly buffer Rows {
    vec4 rows[];
};
layout(std430, set = 0, binding = B_DCT_OUT) buffer Out {
    vec4 tables[];
};
layout(push_constant) uniform Push {
    int m;
} pc;

// As dct_rows.comp's.
float dct_cos(int i, int c, int m) {
    int n = (i * (2 * c + 1)) % (4 * m);
    if (n > 2 * m) {
        n -= 4 * m;
    }
    return cos(3.14159265358979 * float(n) / float(2 * m));
}

float alpha2(int k, int m) {
    return (k == 0 ? 1.0 : 2.0) / float(m);
}

void dct_col_sums(int face, int j, int i, int m) {
    vec4 s[3] = vec4[3](vec4(0.0), vec4(0.0), vec4(0.0));
    for (int row = 0; row < m; row++) {
        float c = dct_cos(j, row, m);
        int at = 3 * ((face * m + row) * m + i);
        s[0] += c * rows[at];
        s[1] += c * rows[at + 1];
        s[2] += c * rows[at + 2];
    }
    float a = alpha2(i, m) * alpha2(j, m);
    int out_at = 3 * ((face * m + j) * m + i);
    tables[out_at] = a * s[0];
    tables[out_at + 1] = a * s[1];
    tables[out_at + 2] = a * s[2];
}

void main() {
    int m = pc.m;
    int r = int(gl_GlobalInvocationID.x);
    if (r >= 6 * m * m) {
        return;
    }
    dct_col_sums(r / (m * m), (r / m) % m, r % m, m);
}
