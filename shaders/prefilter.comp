#version 450
// The glossy prefilter, one level (docs/math.md section 14.2.1):
// invocation i is the level's texel i, the normalised lobe integral
// (s+1)/(2 pi) sum_t L_t integral_t max(0, d.w)^s dw about its centre d,
// s = 2^j, over the tiles and texels of the level's mip that the lobe
// reaches, each texel by a q x q Gauss-Legendre rule; a dispatch adds the
// tiles k0..k1 to what the level's earlier dispatches wrote. Twins:
// src/env/prefilter_plan.rs (same names).
#include "generated/layout.glsl"
#include "inc/cubemap.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_PREFILTER_MIPS) readonly buffer Mips {
    vec4 mips[];
};
layout(std430, set = 0, binding = B_PREFILTER_TILES) readonly buffer Tiles {
    vec4 tiles[];
};
layout(std430, set = 0, binding = B_PREFILTER_RULES) readonly buffer Rules {
    vec4 rules[];
};
layout(std430, set = 0, binding = B_PREFILTER_OUT) buffer Out {
    vec4 levels[];
};
layout(push_constant) uniform Push {
    int j;
    int size;
    int src;
    int q;
    int mip_off;
    int tile_off;
    int rule_off;
    int out_off;
    int k0;
    int k1;
} pc;

const float PI = 3.14159265358979;

float lobe_power(float x, float s) {
    if (x >= 1.0) {
        return 0.0;
    }
    float ln_c = x < 0.05 ? -x * (1.0 + x * (0.5 + x * (1.0 / 3.0 + 0.25 * x))) : log(1.0 - x);
    return exp(s * ln_c);
}

// lavapipe ends a shader invocation's loops after 65535 iterations in all
// (llvmpipe's LP_MAX_TGSI_LOOP_ITERATIONS), so the host bounds each
// dispatch's count; one node (q = 1) takes no loop.
float texel_lobe(vec3 d, int tf, float sc, float tcn, float half_w, float s) {
    if (pc.q == 1) {
        vec3 p = face_point(tf, sc, tcn);
        float len = length(p);
        vec3 u = d - p / len;
        return 4.0 * lobe_power(0.5 * dot(u, u), s) / (len * len * len);
    }
    float w = 0.0;
    for (int a = 0; a < pc.q; a++) {
        vec2 ra = rules[pc.rule_off + a].xy;
        for (int b = 0; b < pc.q; b++) {
            vec2 rb = rules[pc.rule_off + b].xy;
            vec3 p = face_point(tf, sc + half_w * ra.x, tcn + half_w * rb.x);
            float len = length(p);
            vec3 u = d - p / len;
            w += ra.y * rb.y * lobe_power(0.5 * dot(u, u), s) / (len * len * len);
        }
    }
    return w;
}

// The tiles k0..k1 of the sum (the host splits a level's tiles so that no
// invocation loops 65535 times).
vec3 prefilter_texel(int i) {
    int size = pc.size;
    int src = pc.src;
    float s = float(1 << pc.j);
    int face = i / (size * size);
    int rest = i % (size * size);
    float h = 1.0 / float(size);
    vec3 d = normalize(face_point(face, -1.0 + 2.0 * float(rest % size) * h + h, -1.0 + 2.0 * float(rest / size) * h + h));
    int tile = min(src, PREFILTER_TILE);
    int per = (src + tile - 1) / tile;
    float half_w = 1.0 / float(src);
    vec3 acc = vec3(0.0);
    for (int k = pc.k0; k < pc.k1; k++) {
        vec4 t0 = tiles[pc.tile_off + 2 * k];
        if (dot(d, t0.xyz) >= t0.w) {
            float texel_cut = tiles[pc.tile_off + 2 * k + 1].x;
            int tf = k / (per * per);
            int tr = (k % (per * per)) / per;
            int tc = k % per;
            for (int row = tr * tile; row < min((tr + 1) * tile, src); row++) {
                for (int col = tc * tile; col < min((tc + 1) * tile, src); col++) {
                    vec3 l = mips[pc.mip_off + (tf * src + row) * src + col].rgb;
                    float sc = -1.0 + 2.0 * float(col) * half_w + half_w;
                    float tcn = -1.0 + 2.0 * float(row) * half_w + half_w;
                    if (l != vec3(0.0) && dot(d, normalize(face_point(tf, sc, tcn))) >= texel_cut) {
                        acc += l * (half_w * half_w * texel_lobe(d, tf, sc, tcn, half_w, s));
                    }
                }
            }
        }
    }
    return acc * ((s + 1.0) / (2.0 * PI));
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= 6 * pc.size * pc.size) {
        return;
    }
    vec3 before = pc.k0 == 0 ? vec3(0.0) : levels[pc.out_off + i].rgb;
    levels[pc.out_off + i] = vec4(before + prefilter_texel(i), 0.0);
}
