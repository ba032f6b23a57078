// Textured rectangle lights (docs/math.md section 17): per-channel mean
// kernels, the light's texture weighted by the E or S kernel. Twins:
// src/shading/area_textured.rs (lambert_textured_blocks,
// phong_textured_blocks, lambert_textured_dct,
// ltc_texture_fetch, bilinear, lambert_textured_ltc, phong_textured_ltc).
// Each light's data is at env_data[base..] (TexturedTechnique::gpu_data):
//   blocks:K  (K, -, -, -), then the K^2 block means row by row (rgb);
//   dct:K     (K, mean rgb), then the DctFace::gpu_block face_dct_sum reads;
//   ltc       (levels, -, -, -), one (offset from base, w, h, -) per
//             level, then each level's texels row by row (rgb).
// K is the variant's TEX_K.
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"
#include "inc/area_phong.glsl"
#include "inc/area_ltc.glsl"
#include "inc/env_dct.glsl"

// sum over the K x K cells of mean_c kernel(cell) / K^2, E by lambert_exact.
// Near the light's plane each block by lambert_planar_df from its corner
// as a double-float (planar_block_corner): the blocks' f32 corners moved
// each block's plane by eps |corner| against p's height (docs/math.md
// section 17.2).
vec3 lambert_textured_blocks(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n) {
    vec3 f1 = e1 / float(TEX_K);
    vec3 f2 = e2 / float(TEX_K);
    vec3 sum = vec3(0.0);
#if PLANAR_FORMS
    if (planar_near(corner, e1, e2, p, LAMBERT_PLANAR_ALPHA)) {
        DfV3 v0 = df_vec_sum(corner, -p);
        for (int b = 0; b < TEX_K; b++) {
            for (int a = 0; a < TEX_K; a++) {
                vec3 t = env_data[base + 1 + b * TEX_K + a].rgb;
                if (t.x + t.y + t.z > 0.0) {
                    sum += t * lambert_planar_df(planar_block_corner(v0, e1, e2, a, b, TEX_K), f1, f2, n);
                }
            }
        }
        return sum / float(TEX_K * TEX_K);
    }
#endif
    for (int b = 0; b < TEX_K; b++) {
        for (int a = 0; a < TEX_K; a++) {
            vec3 t = env_data[base + 1 + b * TEX_K + a].rgb;
            if (t.x + t.y + t.z > 0.0) {
                sum += t * lambert_exact(corner + f1 * float(a) + f2 * float(b), f1, f2, p, n);
            }
        }
    }
    return sum / float(TEX_K * TEX_K);
}

// The same for S, each cell by phong_exact_df (integer s) from its corner
// relative to p as a double-float, at the light's height: near the light's
// plane (planar_near) a cell takes phong_planar_df unless it is small enough
// for phong_small_light (docs/math.md section 17.2).
vec3 phong_textured_blocks(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n, vec3 r, int s) {
    vec3 f1 = e1 / float(TEX_K);
    vec3 f2 = e2 / float(TEX_K);
    vec3 sum = vec3(0.0);
    bool near = PLANAR_FORMS != 0 && planar_near(corner, e1, e2, p, PHONG_PLANAR_ALPHA);
    float h = light_height(corner, e1, e2, p);
    DfV3 v0 = df_vec_sum(corner, -p);
    for (int b = 0; b < TEX_K; b++) {
        for (int a = 0; a < TEX_K; a++) {
            vec3 t = env_data[base + 1 + b * TEX_K + a].rgb;
            if (t.x + t.y + t.z > 0.0) {
                sum += t * phong_exact_df(planar_block_corner(v0, e1, e2, a, b, TEX_K), f1, f2, n, r, s, h, near, true);
            }
        }
    }
    return sum / float(TEX_K * TEX_K);
}

// E_exact x sum c_ij J_ij / J_00 (docs/math.md section 17.3), clamped at 0.
vec3 lambert_textured_dct(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n) {
    float e = lambert_exact(corner, e1, e2, p, n);
    if (!(e > 0.0)) {
        return vec3(0.0);
    }
    vec3 l = vec3(dot(n, corner - p), dot(n, e1), dot(n, e2));
    float m = max(abs(l.x), max(abs(l.y), abs(l.z)));
    if (m > 0.0) {
        l /= m;
    }
    float j00 = square_linear_integral(l.x, l.y, l.z);
    if (!(j00 > 0.0)) {
        return env_data[base].yzw * e;
    }
    return max(face_dct_sum(l, base + 1, TEX_K) * (e / j00), vec3(0.0));
}

// Level `level`'s bilinear value at uv (texel centres at (j + 1/2)/w,
// clamped to the edge texels).
vec3 bilinear(int base, int level, vec2 uv) {
    vec4 hd = env_data[base + 1 + level];
    int at = base + int(hd.x + 0.5);
    int w = int(hd.y + 0.5);
    int h = int(hd.z + 0.5);
    float x = clamp(uv.x * float(w) - 0.5, 0.0, float(w - 1));
    float y = clamp(uv.y * float(h) - 0.5, 0.0, float(h - 1));
    int x0 = int(floor(x));
    int y0 = int(floor(y));
    int x1 = min(x0 + 1, w - 1);
    int y1 = min(y0 + 1, h - 1);
    float fx = x - float(x0);
    float fy = y - float(y0);
    vec3 top = mix(env_data[at + y0 * w + x0].rgb, env_data[at + y0 * w + x1].rgb, fx);
    vec3 bot = mix(env_data[at + y1 * w + x0].rgb, env_data[at + y1 * w + x1].rgb, fx);
    return mix(top, bot, fy);
}

// The prefiltered texture at the origin's foot on the parallelogram
// corner + u e1 + v e2 (u, v clamped), at the level of a footprint twice
// the origin's distance to the plane, trilinear (docs/math.md section 17.4).
vec3 ltc_texture_fetch(vec3 corner, vec3 e1, vec3 e2, int base) {
    int levels = int(env_data[base].x + 0.5);
    vec3 nrm = cross(e1, e2);
    float a2 = dot(nrm, nrm);
    if (!(a2 > 0.0)) {
        return bilinear(base, levels - 1, vec2(0.5));
    }
    float nc = dot(nrm, corner);
    vec3 rel = nrm * (nc / a2) - corner;
    float g11 = dot(e1, e1);
    float g12 = dot(e1, e2);
    float g22 = dot(e2, e2);
    float r1 = dot(e1, rel);
    float r2 = dot(e2, rel);
    float det = g11 * g22 - g12 * g12;
    vec2 uv = clamp(vec2(g22 * r1 - g12 * r2, g11 * r2 - g12 * r1) / det, 0.0, 1.0);
    float dist = abs(nc) / sqrt(a2);
    float side = sqrt(sqrt(a2));
    vec4 h0 = env_data[base + 1];
    float size = max(h0.y, h0.z);
    float lod = min(log2(max(2.0 * dist / side * size, 1.0)), float(levels - 1));
    int l0 = int(floor(lod));
    float f = lod - float(l0);
    vec3 a = bilinear(base, l0, uv);
    if (f == 0.0 || l0 + 1 >= levels) {
        return a;
    }
    return mix(a, bilinear(base, l0 + 1, uv), f);
}

// E x the prefiltered texture at p's foot on the light (Heitz et al. 2016, 5.3).
vec3 lambert_textured_ltc(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n) {
    float e = lambert_exact(corner, e1, e2, p, n);
    if (!(e > 0.0)) {
        return vec3(0.0);
    }
    return e * ltc_texture_fetch(corner - p, e1, e2, base);
}

// phong-ltc's S x the prefiltered texture fetched after the LTC's M^-1
// (the light transformed once, for both).
vec3 phong_textured_ltc(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n, vec3 r, float s) {
    vec4 a;
    vec4 b;
    ltc_lookup(s, dot(n, r), a, b);
    vec3 t1;
    vec3 t2;
    ltc_frame(n, r, t1, t2);
    vec3 f1 = ltc_apply(a, b, t1, t2, n, e1);
    vec3 f2 = ltc_apply(a, b, t1, t2, n, e2);
    vec3 c = ltc_apply(a, b, t1, t2, n, corner - p);
    float k = ltc_kernel_moved(c, f1, f2, length(cross(e1, e2)), b);
    if (!(k > 0.0)) {
        return vec3(0.0);
    }
    return k * ltc_texture_fetch(c, f1, f2, base);
}
