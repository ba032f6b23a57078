// Environment irradiance from per-face DCT coefficients (math.md 5, 5b).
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

// E0(t) = (exp(it) - 1)/(it), E1(t) = integral_0^1 tau exp(i t tau) dtau;
// Taylor series below |t| = 1 (edges parallel to the wave fronts), where
// the closed forms cancel. eit = exp(i t).
void e0_e1(float t, vec2 eit, out vec2 e0, out vec2 e1) {
    if (abs(t) < 1.0) {
        e0 = vec2(0.0);
        e1 = vec2(0.0);
        vec2 powv = vec2(1.0, 0.0);
        for (int n = 0; n < 12; n++) {
            float nf = float(n);
            e0 += powv / (nf + 1.0);
            e1 += powv / (nf + 2.0);
            powv = cmul(powv, vec2(0.0, t)) / (nf + 1.0);
        }
        return;
    }
    e0 = cmul(vec2(eit.x - 1.0, eit.y), vec2(0.0, -1.0 / t));
    e1 = (cmul(eit, vec2(1.0, -t)) + vec2(-1.0, 0.0)) / (t * t);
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

// sum_(i,j<K) c_ij J_ij for one face (coefficients from env_data[base..]),
// J_ij = integral over the horizon-clipped unit square of
// cos(pi i x) cos(pi j y) l(x, y), by plane-wave edge sums with per-vertex
// exp tables (no trigonometry in the inner loop).
vec3 face_dct_sum(vec3 l, int base) {
    PolyUv q = clip_unit_square(l, vec3(1.0, 0.0, 0.0));
    vec3 outv = vec3(0.0);
    if (q.n == 0) {
        return outv;
    }
    float j00 = 0.0;
    for (int t = 1; t + 1 < q.n; t++) {
        j00 += uv_double_area(q.v[0], q.v[t], q.v[t + 1]) / 6.0 * (q.v[0].z + q.v[t].z + q.v[t + 1].z);
    }
    outv += env_data[base].rgb * j00;
    vec2 xs[DCT_K * MAX_POLY];
    vec2 ys[DCT_K * MAX_POLY];
    for (int v = 0; v < q.n; v++) {
        vec2 cx = vec2(cos(PI * q.v[v].x), sin(PI * q.v[v].x));
        vec2 cy = vec2(cos(PI * q.v[v].y), sin(PI * q.v[v].y));
        xs[v] = vec2(1.0, 0.0);
        ys[v] = vec2(1.0, 0.0);
        for (int i = 1; i < DCT_K; i++) {
            xs[i * MAX_POLY + v] = cmul(xs[(i - 1) * MAX_POLY + v], cx);
            ys[i * MAX_POLY + v] = cmul(ys[(i - 1) * MAX_POLY + v], cy);
        }
    }
    float g0 = l.y;
    float g1 = l.z;
    for (int j = 0; j < DCT_K; j++) {
        for (int i = 0; i < DCT_K; i++) {
            if (i == 0 && j == 0) {
                continue;
            }
            float acc = 0.0;
            for (int sgn = 0; sgn < 2; sgn++) {
                float sign = sgn == 0 ? 1.0 : -1.0;
                if (j == 0 && sgn == 1) {
                    continue;
                }
                vec2 kv = vec2(PI * float(i), sign * PI * float(j));
                float k2 = dot(kv, kv);
                vec2 sum = vec2(0.0);
                for (int e = 0; e < q.n; e++) {
                    int b = (e + 1 == q.n) ? 0 : e + 1;
                    vec4 pa = q.v[e];
                    vec4 pb = q.v[b];
                    vec2 ya = ys[j * MAX_POLY + e];
                    vec2 yb = ys[j * MAX_POLY + b];
                    if (sgn == 1) {
                        ya.y = -ya.y;
                        yb.y = -yb.y;
                    }
                    vec2 wa = cmul(xs[i * MAX_POLY + e], ya);
                    vec2 wb = cmul(xs[i * MAX_POLY + b], yb);
                    vec2 d = pb.xy - pa.xy;
                    float t = dot(kv, d);
                    vec2 eit = cmul(wb, vec2(wa.x, -wa.y));
                    vec2 e0;
                    vec2 e1;
                    e0_e1(t, eit, e0, e1);
                    vec2 m = vec2(d.y, -d.x);
                    float km = dot(kv, m);
                    float gd = g0 * d.x + g1 * d.y;
                    float gm = g0 * m.x + g1 * m.y;
                    vec2 first = cmul(e0 * pa.z + e1 * gd, vec2(0.0, -km / k2));
                    sum += cmul(wa, first + e0 * (gm / k2));
                }
                acc += j == 0 ? sum.x : 0.5 * sum.x;
            }
            outv += env_data[base + j * DCT_K + i].rgb * acc;
        }
    }
    return outv;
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
        Poly3 q;
        q.n = 4;
        q.v[0] = f - u - v;
        q.v[1] = f + u - v;
        q.v[2] = f + u + v;
        q.v[3] = f - u + v;
        int above = 0;
        for (int k = 0; k < 4; k++) {
            above += dot(n, q.v[k]) > 0.0 ? 1 : 0;
        }
        if (above == 0) {
            continue;
        }
        if (above == 4) {
            e += vec3(dot(n, env_data[moments + 3 * face].xyz), dot(n, env_data[moments + 3 * face + 1].xyz), dot(n, env_data[moments + 3 * face + 2].xyz));
            continue;
        }
        Poly3 c = clip_plane(q, n);
        float omega = c.n == 0 ? 0.0 : abs(polygon_tau1(c, n));
        e += env_data[means + face].rgb * omega + 4.0 * face_dct_sum(face_linear_factor(face, n), face * DCT_K * DCT_K);
    }
    return e;
}
