#version 450
// The SH projection of a cube, pass 2 of 2 (docs/math.md section 5.7):
// invocation i sums coefficient i over the rows sh_project.comp wrote, in
// row order, and multiplies it by the basis function's normalisation.
// Twins: src/env/sh.rs (sh_reduce), src/shading/env_sh.rs (sh_norm).
#include "generated/layout.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_SH_ROWS_IN) readonly buffer Rows {
    vec4 rows[];
};
layout(std430, set = 0, binding = B_SH_COEFFS) buffer Coeffs {
    vec4 coeffs[];
};
layout(push_constant) uniform Push {
    int row_count;
} pc;

#define SH_N ((SH_PROJECT_ORDER + 1) * (SH_PROJECT_ORDER + 1))

// K_lm = sqrt((2l + 1) / (4 pi) (l - |m|)! / (l + |m|)!), times sqrt 2 for
// m != 0.
float sh_norm(int l, int m) {
    int a = abs(m);
    float ratio = 1.0;
    for (int k = l - a + 1; k <= l + a; k++) {
        ratio /= float(k);
    }
    float k = sqrt(float(2 * l + 1) / 12.566370614359172 * ratio);
    return (m == 0) ? k : 1.4142135623730951 * k;
}

void sh_reduce(int i, int n) {
    int l = int(sqrt(float(i)));
    if ((l + 1) * (l + 1) <= i) {
        l += 1;
    }
    if (l * l > i) {
        l -= 1;
    }
    int m = i - l * l - l;
    vec3 s = vec3(0.0);
    for (int r = 0; r < n; r++) {
        s += rows[r * SH_N + i].rgb;
    }
    coeffs[i] = vec4(s * sh_norm(l, m), 0.0);
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= SH_N) {
        return;
    }
    sh_reduce(i, pc.row_count);
}
