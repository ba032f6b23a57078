// Environment irradiance from per-face DCT coefficients (docs/math.md sections 5.1-5.3).
// Twin: src/shading/env_dct.rs (face_linear_factor, face_dct_sum, env_dct,
// env_dct_paper). Reads env_data (declared by lighting.frag):
//   env-dct:K (folded, exact parts): [0, 6K^2) residual coefficients of
//     (L - Lbar)/|q|^4, then 6 face means, then 6 x 3 face moments
//     (sum_t L_t integral_texel w dw, one vec4 per channel);
//   env-dct-paper-*:K: [0, 6K^2) coefficients of L.
// Coefficient (i, j) of face f is index (f K + j) K + i (i along x).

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

// One edge a -> b (values (x, y, l, -)) of the clipped face: its term of
// sum_(i,j<K) c_ij J_ij for (i, j) != (0, 0), by the plane-wave edge formula
// of docs/math.md section 5.1 with k = pi (i, +-j), written about the edge's midpoint so
// that no branch is needed: with x = k.d/2,
//   exp(i k.a) E0(2x) = exp(i k.mid) S(x),            S(x) = sin(x)/x,
//   exp(i k.a) E1(2x) = exp(i k.mid) (S(x) + i G(x))/2, G(x) = (sin x - x cos x)/x^2,
// S and G by their Taylor series below |x| = 1/2 (error < x^7/45360 =
// 2e-7 of G there; the direct forms lose at most 6e-7 above). exp(i k.mid)
// and exp(i x) come from running products of exp(i pi mid), exp(i pi d/2)
// (the Chebyshev recurrence): no trigonometry in the loops, no arrays.
// (The f64 twin evaluates E0, E1 at the edge start, series below |t| = 1.)
vec3 dct_edge(vec4 a, vec4 b, float g0, float g1, int base) {
    vec3 outv = vec3(0.0);
    vec2 d = b.xy - a.xy;
    vec2 mid = 0.5 * (a.xy + b.xy);
    vec2 cmx = vec2(cos(PI * mid.x), sin(PI * mid.x));
    vec2 cmy = vec2(cos(PI * mid.y), sin(PI * mid.y));
    vec2 chx = vec2(cos(0.5 * PI * d.x), sin(0.5 * PI * d.x));
    vec2 chy = vec2(cos(0.5 * PI * d.y), sin(0.5 * PI * d.y));
    vec2 m = vec2(d.y, -d.x);
    float gd = g0 * d.x + g1 * d.y;
    float gm = g0 * m.x + g1 * m.y;
    float la = a.z;
    vec2 ymj = vec2(1.0, 0.0);
    vec2 yhj = vec2(1.0, 0.0);
    for (int j = 0; j < DCT_K; j++) {
        vec2 xmi = vec2(1.0, 0.0);
        vec2 xhi = vec2(1.0, 0.0);
        for (int i = 0; i < DCT_K; i++) {
            if (i != 0 || j != 0) {
                float acc = 0.0;
                for (int sgn = 0; sgn < 2; sgn++) {
                    if (j == 0 && sgn == 1) {
                        break;
                    }
                    float sign = sgn == 0 ? 1.0 : -1.0;
                    vec2 kv = vec2(PI * float(i), sign * PI * float(j));
                    float k2 = dot(kv, kv);
                    float km = dot(kv, m);
                    float x = 0.5 * dot(kv, d);
                    vec2 wm = cmul(xmi, vec2(ymj.x, sign * ymj.y));
                    vec2 h = cmul(xhi, vec2(yhj.x, sign * yhj.y));
                    float x2 = x * x;
                    bool small_x = abs(x) < 0.5;
                    float sx = small_x ? 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)) : h.y / x;
                    float gx = small_x ? x / 3.0 - x * x2 / 30.0 + x * x2 * x2 / 840.0 - x * x2 * x2 * x2 / 45360.0 : (h.y - x * h.x) / x2;
                    // (l_a E0 + gd E1) without the common factor, then times -i km/k2, plus gm/k2 E0.
                    vec2 inner = vec2(la * sx + 0.5 * gd * sx, 0.5 * gd * gx);
                    vec2 total = vec2(inner.y * km / k2 + gm / k2 * sx, -inner.x * km / k2);
                    acc += wm.x * total.x - wm.y * total.y;
                }
                outv += env_data[base + j * DCT_K + i].rgb * (j == 0 ? acc : 0.5 * acc);
            }
            xmi = cmul(xmi, cmx);
            xhi = cmul(xhi, chx);
        }
        ymj = cmul(ymj, cmy);
        yhj = cmul(yhj, chy);
    }
    return outv;
}

// sum_(i,j<K) c_ij J_ij for one face (coefficients from env_data[base..]),
// J_ij = integral over the horizon-clipped unit square of
// cos(pi i x) cos(pi j y) l(x, y), edge by edge; the (0, 0) term is the
// integral of l (fan triangles).
vec3 face_dct_sum(vec3 l, int base) {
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
            outv += dct_edge(ka, kb, l.y, l.z, base);
        }
    }
    if (st.crossed) {
        j00 += uv_double_area(apex, st.exitp, st.entryp) * (apex.z + st.exitp.z + st.entryp.z);
        outv += dct_edge(st.exitp, st.entryp, l.y, l.z, base);
    }
    return outv + env_data[base].rgb * (j00 / 6.0);
}

// The paper's model: sum_f 4/d^4 sum c_ij(L_f) J_ij (d^2 = 1 or 5/3).
vec3 env_dct_paper(vec3 n, float d_sq) {
    vec3 e = vec3(0.0);
    for (int face = 0; face < 6; face++) {
        e += 4.0 / (d_sq * d_sq) * face_dct_sum(face_linear_factor(face, n), face * DCT_K * DCT_K);
    }
    return e;
}

// Folded DCT with the untruncated parts exact: whole faces by their
// moments, cut faces by Lbar_f times the exact clipped-face cosine
// integral (Lambert's formula) plus the truncated residual.
vec3 env_dct(vec3 n) {
    vec3 e = vec3(0.0);
    int means = 6 * DCT_K * DCT_K;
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
        e += env_data[means + face].rgb * omega + 4.0 * face_dct_sum(face_linear_factor(face, n), face * DCT_K * DCT_K);
    }
    return e;
}
