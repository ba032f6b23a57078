#version 450
// The SH projection of a cube, pass 1 of 2 (docs/math.md section 5.7):
// invocation r is row r % M of face r / M, and writes that row's
// sum_texel L_t sum_gauss w P_lm(q) for every coefficient (the polynomial
// part of each real basis function, as shaders/inc/env_sh.glsl evaluates
// it; sh_reduce.comp applies the normalisation). Each texel by 2 x 2 Gauss
// points with the Jacobian |q|^-3, as the f64 projection. Twin:
// sh_project_row in src/env/sh.rs.
#include "generated/layout.glsl"
#include "inc/cubemap.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_SH_CUBE) readonly buffer CubeTexels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_SH_ROWS) buffer Rows {
    vec4 rows[];
};
layout(push_constant) uniform Push {
    int m;
} pc;

#define SH_N ((SH_PROJECT_ORDER + 1) * (SH_PROJECT_ORDER + 1))

void sh_project_row(int face, int row, int m) {
    vec3 acc[SH_N];
    for (int i = 0; i < SH_N; i++) {
        acc[i] = vec3(0.0);
    }
    float h = 1.0 / float(m);
    float g = h * 0.57735026918962576;
    float tc = -1.0 + 2.0 * float(row) / float(m) + h;
    for (int col = 0; col < m; col++) {
        float sc = -1.0 + 2.0 * float(col) / float(m) + h;
        vec3 l = texels[(face * m + row) * m + col].rgb;
        for (int k = 0; k < 4; k++) {
            float ds = ((k & 1) == 0) ? -g : g;
            float dt = (k < 2) ? -g : g;
            vec3 q = face_point(face, sc + ds, tc + dt);
            float r2 = dot(q, q);
            vec3 d = q * inversesqrt(r2);
            vec3 lw = l * (h * h / (r2 * sqrt(r2)));
            // The associated Legendre recurrence in z times Re/Im (x + iy)^m.
            float re = 1.0;
            float im = 0.0;
            float pmm = 1.0;
            for (int mm = 0; mm <= SH_PROJECT_ORDER; mm++) {
                float p_prev = 0.0;
                float p = pmm;
                for (int ll = mm; ll <= SH_PROJECT_ORDER; ll++) {
                    if (ll > mm) {
                        float next = (ll == mm + 1) ? d.z * float(2 * mm + 1) * p : (float(2 * ll - 1) * d.z * p - float(ll + mm - 1) * p_prev) / float(ll - mm);
                        p_prev = p;
                        p = next;
                    }
                    int base = ll * ll + ll;
                    if (mm == 0) {
                        acc[base] += lw * p;
                    } else {
                        acc[base + mm] += lw * (p * re);
                        acc[base - mm] += lw * (p * im);
                    }
                }
                float r_next = re * d.x - im * d.y;
                float i_next = re * d.y + im * d.x;
                re = r_next;
                im = i_next;
                pmm *= float(2 * mm + 1);
            }
        }
    }
    int r = face * m + row;
    for (int i = 0; i < SH_N; i++) {
        rows[r * SH_N + i] = vec4(acc[i], 0.0);
    }
}

void main() {
    int r = int(gl_GlobalInvocationID.x);
    if (r >= 6 * pc.m) {
        return;
    }
    sh_project_row(r / pc.m, r % pc.m, pc.m);
}
