// Environment irradiance from per-face DCT coefficients (docs/math.md sections 5.1-5.4).
// Twin: src/shading/env_dct.rs (face_linear_factor, sinc_from, dct_side,
// dct_chord, face_dct_sum (here taking the face's data offset and its K,
// so that env-dct-auto's per-face K shares them), env_dct, env_dct_paper).
// Reads env_data (declared by lighting.frag), one block of
// K^2 + 2K + 2 vec4s per face (DctFace::gpu_block):
//   [0, K^2)       w: c_00 at 0, c_ij/(pi i)^2 (i >= 1), c_0j/(pi j)^2 (i = 0) at j K + i;
//   [K^2, K^2+K)   U0_j = sum_(i>=1) c_ij/(pi i)^2          (side x = 0);
//   [K^2+K, +K)    U1_j = sum_(i>=1) (-1)^i c_ij/(pi i)^2   (side x = 1);
//   K^2+2K, +1     T0, T1 = sum_(j>=1) (+-1)^j c_0j/(pi j)^2 (sides y = 0, 1).
// env-dct:K: the blocks of the residual (L - Lbar)/|q|^4, then 6 face
// means, then 6 x 3 face moments (sum_t L_t integral_texel w dw, one vec4
// per channel); env-dct-plain:K and env-dct-paper-*:K: the blocks only;
// env-dct-auto: see env_dct_auto below.
#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/area_lambert.glsl"

const int DCT_FACE_BLOCK = DCT_K * DCT_K + 2 * DCT_K + 2;

vec2 cmul(vec2 a, vec2 b) {
    return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

vec3 face_linear_factor(int face, vec3 n) {
    vec3 f;
    vec3 u;
    vec3 v;
    face_axes(face, f, u, v);
    float nf = dot(n, f);
    float nu = dot(n, u);
    float nv = dot(n, v);
    return vec3(nf - nu - nv, 2.0 * nu, 2.0 * nv);
}

// sin(x)/x given s = sin x from a recurrence: Taylor below |x| = 1/2
// (truncation < x^8/9! = 1.1e-8), s/x above (loses at most 2 ulp of s).
float sinc_from(float s, float x) {
    float x2 = x * x;
    return abs(x) < 0.5 ? 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)) : s / x;
}

// sum_(j<k) env_data[at + j] integral_ya^yb cos(pi j y) dy: a side of the square
// (x = 0 or 1), where the double sum factorises into the column sums U0 or
// U1 times a 1-D sum. cos(pi j ym) and sin(pi j dy/2) by running products
// (the Chebyshev recurrence): no trigonometry in the loop.
vec3 dct_side(float ya, float yb, int at, int k) {
    float dy = yb - ya;
    float ym = 0.5 * (ya + yb);
    vec2 cm = vec2(cos(PI * ym), sin(PI * ym));
    vec2 ch = vec2(cos(0.5 * PI * dy), sin(0.5 * PI * dy));
    vec2 cj = vec2(1.0, 0.0);
    vec2 hj = vec2(1.0, 0.0);
    vec3 s = vec3(0.0);
    for (int j = 0; j < k; j++) {
        s += env_data[at + j].rgb * (cj.x * sinc_from(hj.y, 0.5 * PI * float(j) * dy));
        cj = cmul(cj, cm);
        hj = cmul(hj, ch);
    }
    return s * dy;
}

// The horizon chord a -> b (l = 0 on it), the one edge that needs the
// double sum (docs/math.md section 5.4): with d = b - a, mid = (xm, ym),
//   g0 d.y sum_(i>=1,j) w_ij (1/2) sum_(+-) cos(pi(i xm +- j ym)) S(pi(i d.x +- j d.y)/2)
//   - g1 d.x sum_(j>=1) w_0j cos(pi j ym) S(pi j d.y/2),   S(x) = sin(x)/x.
// cos(A +- B) and sin(a +- b) from running products of exp(i pi xm),
// exp(i pi ym), exp(i pi d/2): two products and two sincs per (i, j).
vec3 dct_chord(vec2 a, vec2 b, float g0, float g1, int base, int k) {
    vec2 d = b - a;
    vec2 mid = 0.5 * (a + b);
    vec2 cmx = vec2(cos(PI * mid.x), sin(PI * mid.x));
    vec2 cmy = vec2(cos(PI * mid.y), sin(PI * mid.y));
    vec2 chx = vec2(cos(0.5 * PI * d.x), sin(0.5 * PI * d.x));
    vec2 chy = vec2(cos(0.5 * PI * d.y), sin(0.5 * PI * d.y));
    vec3 col = vec3(0.0);
    vec3 rest = vec3(0.0);
    vec2 ymj = vec2(1.0, 0.0);
    vec2 yhj = vec2(1.0, 0.0);
    for (int j = 0; j < k; j++) {
        float yb = 0.5 * PI * float(j) * d.y;
        if (j > 0) {
            col += env_data[base + j * k].rgb * (ymj.x * sinc_from(yhj.y, yb));
        }
        vec2 xmi = cmx;
        vec2 xhi = chx;
        for (int i = 1; i < k; i++) {
            float xa = 0.5 * PI * float(i) * d.x;
            float p = xmi.x * ymj.x;
            float q = xmi.y * ymj.y;
            float sp = xhi.y * yhj.x + xhi.x * yhj.y;
            float sm = xhi.y * yhj.x - xhi.x * yhj.y;
            float t = 0.5 * ((p - q) * sinc_from(sp, xa + yb) + (p + q) * sinc_from(sm, xa - yb));
            rest += env_data[base + j * k + i].rgb * t;
            xmi = cmul(xmi, cmx);
            xhi = cmul(xhi, chx);
        }
        ymj = cmul(ymj, cmy);
        yhj = cmul(yhj, chy);
    }
    return g0 * d.y * rest - g1 * d.x * col;
}

// sum_(i,j<k) c_ij J_ij for one face, J_ij = integral over the
// horizon-clipped unit square of cos(pi i x) cos(pi j y) l(x, y). Green's
// theorem (docs/math.md section 5.4): the sides x = 0, 1 cost O(k), the
// sides y = 0, 1 one constant each, the chord O(k^2); c_00 times the
// integral of l (fan triangles). The face's block at env_data[base..]
// (DctFace::gpu_block): w (k^2), U0, U1 (k each), T0, T1.
vec3 face_dct_sum(vec3 l, int base, int k) {
    int u0 = base + k * k;
    int t0 = u0 + 2 * k;
    // l is linear: its extremes over the square are at the corners.
    float lo = l.x + min(l.y, 0.0) + min(l.z, 0.0);
    float hi = l.x + max(l.y, 0.0) + max(l.z, 0.0);
    if (hi <= 0.0) {
        return vec3(0.0);
    }
    // K = 1: only c_00 (every table is zero).
    bool tables = k > 1;
    if (lo >= 0.0) {
        // Unclipped: whole sides only, integral of l = l(1/2, 1/2).
        vec3 s = env_data[base].rgb * (l.x + 0.5 * (l.y + l.z));
        if (tables) {
            s += l.y * (env_data[u0 + k].rgb - env_data[u0].rgb);
            s += l.z * (env_data[t0 + 1].rgb - env_data[t0].rgb);
        }
        return s;
    }
    vec3 c1 = vec3(1.0, 0.0, 0.0);
    Clip4 st = clip4_start();
    vec3 outv = vec3(0.0);
    float j00 = 0.0;
    vec4 apex = vec4(0.0);
    bool has_apex = false;
    for (int e = 0; e < 4; e++) {
        vec4 ka;
        vec4 kb;
        if (clip_edge4(unit_square_corner(e, l, c1), unit_square_corner((e + 1) & 3, l, c1), 2, st, ka, kb)) {
            if (!has_apex) {
                apex = ka;
                has_apex = true;
            }
            j00 += uv_double_area(apex, ka, kb) * (apex.z + ka.z + kb.z);
            if (!tables) {
                continue;
            }
            if (e == 0 || e == 2) {
                outv -= l.z * (kb.x - ka.x) * env_data[t0 + e / 2].rgb;
            } else {
                int at = u0 + (e == 1 ? k : 0);
                // A whole side: integral_0^1 cos(pi j y) dy = [j = 0].
                if (abs(kb.y - ka.y) == 1.0) {
                    outv += l.y * (kb.y - ka.y) * env_data[at].rgb;
                } else {
                    outv += l.y * dct_side(ka.y, kb.y, at, k);
                }
            }
        }
    }
    if (st.crossed) {
        j00 += uv_double_area(apex, st.exitp, st.entryp) * (apex.z + st.exitp.z + st.entryp.z);
        if (tables) {
            outv += dct_chord(st.exitp.xy, st.entryp.xy, l.y, l.z, base, k);
        }
    }
    return outv + env_data[base].rgb * (j00 / 6.0);
}

// The paper's model: sum_f 4/d^4 sum c_ij(L_f) J_ij (d^2 = 1 or 5/3).
vec3 env_dct_paper(vec3 n, float d_sq) {
    vec3 e = vec3(0.0);
    for (int face = 0; face < 6; face++) {
        e += 4.0 / (d_sq * d_sq) * face_dct_sum(face_linear_factor(face, n), face * DCT_FACE_BLOCK, DCT_K);
    }
    return e;
}

// Folded DCT with the untruncated parts exact: whole faces by their
// moments, cut faces by Lbar_f times the exact clipped-face cosine
// integral (Lambert's formula) plus the truncated residual. The 6 means at
// env_data[means..], the 6 x 3 moments after them; the residual's blocks
// DCT_K x DCT_K each, face after face (per_face false), or at the offset
// and with the K_f of each face's header env_data[face] (per_face true).
vec3 env_dct_exact(vec3 n, int means, bool per_face) {
    vec3 e = vec3(0.0);
    int moments = means + 6;
    for (int face = 0; face < 6; face++) {
        vec3 f;
        vec3 u;
        vec3 v;
        face_axes(face, f, u, v);
        vec3 q0 = f - u - v;
        vec3 q1 = f + u - v;
        vec3 q2 = f + u + v;
        vec3 q3 = f - u + v;
        int above = (dot(n, q0) > 0.0 ? 1 : 0) + (dot(n, q1) > 0.0 ? 1 : 0) + (dot(n, q2) > 0.0 ? 1 : 0) + (dot(n, q3) > 0.0 ? 1 : 0);
        if (above == 0) {
            continue;
        }
        if (above == 4) {
            e += vec3(dot(n, env_data[moments + 3 * face].xyz), dot(n, env_data[moments + 3 * face + 1].xyz), dot(n, env_data[moments + 3 * face + 2].xyz));
            continue;
        }
        // Lambert's formula over the face clipped by the horizon (Lbar_f's exact part).
        float omega = abs(quad_tau1_clipped(q0, q1, q2, q3, n, n));
        vec3 l = face_linear_factor(face, n);
        vec4 hd = env_data[face];
        vec3 s = per_face ? face_dct_sum(l, int(hd.x + 0.5), int(hd.y + 0.5))
                          : face_dct_sum(l, face * DCT_FACE_BLOCK, DCT_K);
        e += env_data[means + face].rgb * omega + 4.0 * s;
    }
    return e;
}

vec3 env_dct(vec3 n) {
    return env_dct_exact(n, 6 * DCT_FACE_BLOCK, false);
}

// env-dct-auto (docs/math.md section 5.5): env_dct with face f's residual
// truncated to K_f x K_f, the K_f chosen per map from measured errors.
// Twin: DctTables::per_face, env_dct in src/shading/env_dct.rs. env_data: 6
// face headers (offset, K_f, -, -), 6 face means, 6 x 3 face moments, then
// each face's block (K_f^2 + 2 K_f + 2 vec4s) at its offset.
vec3 env_dct_auto(vec3 n) {
    return env_dct_exact(n, 6, true);
}
