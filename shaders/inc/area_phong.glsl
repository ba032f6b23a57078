// The Phong-like lobe integral S = integral L max(0, R.w)^s dw over n.w >= 0
// from a rectangle light. Twins: src/shading/area_phong.rs
// (phong_paper_trinomial, phong_paper_stable, phong_exact, phong_small_light) and
// src/shading/moments.rs (solid_angle, polygon_moment). Each returns the
// mean kernel g: S = radiance * area * g.
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"
#include "inc/phong_planar.glsl"

// Arvo (1995), "Applications of irradiance tensors...", section 5, edge by
// edge. The recurrence
//   tau_m = [(m-1) tau_(m-2) - sum_k (u.nu_k) E_(k,m-1)] / (m+1),
//   E_(k,j) = (j-1)/j c^2 E_(k,j-2) - [g^(j-1) g' |_0^theta] / j
// is linear in the per-edge terms, so it splits into the start value times
// prod (mm+1)/(mm+3) (which telescopes to 2/(m+1) from tau_1, 1/(m+1) from
// tau_0) plus one scalar recurrence per edge: no per-edge arrays. Same
// quantity as polygon_moment in src/shading/moments.rs (there without the
// split, and with a running error bound and a quadrature fallback that the
// shader does not have).
struct Moment {
    float tau1;     // sum of the edges' Lambert terms
    float omega;    // solid angle, Van Oosterom-Strackee fan from apex
    float edges;    // sum of the edges' recurrence contributions
    vec3 apex;
    bool has_apex;
};

// apex: the solid angle's fan apex, the light's centre (relative to the
// eye): its triangles stay well-conditioned where those from a vertex of a
// near-hemisphere polygon are nearly flat (docs/math.md section 4).
Moment moment_start(vec3 apex) {
    Moment mo;
    mo.tau1 = 0.0;
    mo.omega = 0.0;
    mo.edges = 0.0;
    mo.apex = apex;
    mo.has_apex = false;
    return mo;
}

// Adds edge a -> b of the (clipped) polygon for axis u and order m.
void moment_edge(inout Moment mo, vec3 a, vec3 b, vec3 u, int m) {
    mo.has_apex = true;
    vec3 cr = cross(a, b - a);
    float sl = length(cr);
    if (sl == 0.0) {
        return;
    }
    // Signed solid angle of the fan triangle (apex, a, b) (Van Oosterom and
    // Strackee 1983), triple product from edge vectors.
    vec3 x = mo.apex;
    float num = dot(x, cross(a - x, b - x));
    float lx = length(x);
    float la = length(a);
    float lb = length(b);
    float den = lx * la * lb + dot(x, a) * lb + dot(x, b) * la + dot(a, b) * lx;
    mo.omega += 2.0 * atan2_(num, den);
    vec3 nu = cr / sl;
    vec3 wa = a / la;
    vec3 wb = b / lb;
    float theta = atan_pos(sl, dot(a, b));
    float u_nu = dot(u, nu);
    mo.tau1 -= 0.5 * theta * u_nu;
    if (m <= 1) {
        return;
    }
    float ga = dot(u, wa);
    float dga = dot(u, cross(nu, wa));
    float gb = dot(u, wb);
    float dgb = dot(u, cross(nu, wb));
    float c2 = ga * ga + dga * dga;
    bool odd = (m % 2) == 1;
    float e;
    float pa;
    float pb;
    if (odd) {
        e = (ga * dga - gb * dgb) * 0.5 + c2 * theta * 0.5;
        pa = ga * ga * ga;
        pb = gb * gb * gb;
    } else {
        e = dga - dgb;
        pa = ga * ga;
        pb = gb * gb;
    }
    float contrib = 0.0;
    int mm = odd ? 1 : 0;
    while (mm < m) {
        contrib = (float(mm + 1) * contrib - u_nu * e) / float(mm + 3);
        mm += 2;
        if (mm >= m) {
            break;
        }
        float j = float(mm + 1);
        e = (pa * dga - pb * dgb) / j + (j - 1.0) / j * c2 * e;
        pa *= ga * ga;
        pb *= gb * gb;
    }
    mo.edges += contrib;
}

// tau_m of the accumulated polygon.
float moment_value(Moment mo, int m) {
    if (m == 0) {
        return abs(mo.omega);
    }
    if (m == 1) {
        return mo.tau1;
    }
    float start = (m % 2 == 1) ? 2.0 * mo.tau1 : abs(mo.omega);
    return start / float(m + 1) + mo.edges;
}

// Edge a -> b clipped by the second plane (m2.x >= 0) into the moment.
void moment_edge_clip2(inout Moment mo, inout Clip3 st2, vec3 a, vec3 b, vec3 m2, vec3 u, int m) {
    vec3 ka;
    vec3 kb;
    if (clip_edge3(a, b, dot(m2, a), dot(m2, b), st2, ka, kb)) {
        moment_edge(mo, ka, kb, u, m);
    }
}

// Gauss-Legendre rules on [0, 1], 3, 6 and 8 points one after another.
// Twins: SMALL_LIGHT_NODES, SMALL_LIGHT_WEIGHTS in src/shading/area_phong.rs.
const float SMALL_LIGHT_NODES[17] = float[17](
    0.1127016653792583, 0.5, 0.8872983346207417,
    0.03376524289842403, 0.16939530676686776, 0.38069040695840156, 0.61930959304159849, 0.83060469323313224, 0.96623475710157591,
    0.019855071751231912, 0.10166676129318664, 0.2372337950418355, 0.40828267875217511, 0.59171732124782483, 0.7627662049581645, 0.89833323870681336, 0.98014492824876809);
const float SMALL_LIGHT_WEIGHTS[17] = float[17](
    0.27777777777777785, 0.44444444444444442, 0.27777777777777785,
    0.085662246189585137, 0.18038078652406936, 0.23395696728634552, 0.23395696728634552, 0.18038078652406936, 0.085662246189585137,
    0.050614268145188532, 0.11119051722668721, 0.15685332293894344, 0.18134189168918083, 0.18134189168918083, 0.15685332293894344, 0.11119051722668721, 0.050614268145188532);

// Node and weight k of the rules above.
vec2 small_light_node(int k) {
    return vec2(SMALL_LIGHT_NODES[k], SMALL_LIGHT_WEIGHTS[k]);
}

// Twins: SMALL_LIGHT_ALPHA, SMALL_LIGHT_TRUST in src/shading/area_phong.rs.
const float SMALL_LIGHT_ALPHA = 0.25;
const float SMALL_LIGHT_TRUST = 1e-4;

// The lobe kernel (R.w)^s / r^3 at x (relative to p), (R.w)^s as
// exp(s log1p(-(1 - R.w))), 1 - R.w = |R x x|^2 / (|x| (|x| + R.x)): pow's
// log is not accurate near 1 on llvmpipe. Twin: small_light_kernel in
// src/shading/area_phong.rs.
float small_light_kernel(vec3 x, vec3 r, float s) {
    float r2 = dot(x, x);
    float lr = sqrt(r2);
    vec3 rx = cross(r, x);
    float t = dot(rx, rx) / (lr * (lr + dot(r, x)));
    float lobe = s == 0.0 ? 1.0 : exp(s * log1p_(-t));
    return lobe / (r2 * lr);
}

// The triangle (apex, a, b) of the light's plane (unit normal nl: the sign
// of its orientation) by the collapsed product rule x = apex + u (a - apex
// + v (b - a)), dA = u D du dv, D the signed double area; count points a
// side from SMALL_LIGHT_NODES[first]. Twin: small_light_triangle in
// src/shading/area_phong.rs.
float small_light_triangle(vec3 apex, vec3 a, vec3 b, vec3 nl, vec3 r, float s, int first, int count) {
    float d = dot(cross(a - apex, b - apex), nl);
    if (d == 0.0) {
        return 0.0;
    }
    float sum = 0.0;
    for (int i = 0; i < count; i++) {
        vec2 ui = small_light_node(first + i);
        for (int j = 0; j < count; j++) {
            vec2 vj = small_light_node(first + j);
            vec3 x = apex + (a - apex + (b - a) * vj.x) * ui.x;
            sum += ui.y * vj.y * ui.x * small_light_kernel(x, r, s);
        }
    }
    return d * sum;
}

// A light over which the lobe integral is smooth: angular radius alpha below
// SMALL_LIGHT_ALPHA, wholly above the plane R.x = 0, and the lobe's log
// varying by v = s alpha (tan phi + alpha) <= 8 across it (phi the angle
// from R to the centre). Then the mean kernel by product Gauss-Legendre
// over the light's (u, v), 3 points a side below alpha 0.02 and v 0.25;
// else, where the recurrence's predicted f32 error (s + 8) eps / (alpha
// cos^s phi) passes SMALL_LIGHT_TRUST, 6 up to v 4 and 8 up to v 8 (-1
// otherwise: the recurrence is cheaper); where the horizon n.x = 0 cuts
// the light, over each triangle of a fan from its centre to the clipped
// polygon's edges. Within
// 1e-6 of the recurrence in f64, where the f32 recurrence cancels like
// cos^-s phi / alpha (docs/math.md section 4). rel = corner - p, h the
// height. Returns the kernel, or -1 outside the regime. Twins:
// phong_small_light, small_light_rule in src/shading/area_phong.rs.
float phong_small_light(vec3 rel, vec3 e1, vec3 e2, vec3 n, vec3 r, float s, float h) {
    vec3 c = rel + 0.5 * (e1 + e2);
    float lc = length(c);
    float alpha = 0.5 * max(length(e1 + e2), length(e1 - e2)) / lc;
    if (!(alpha < SMALL_LIGHT_ALPHA)) {
        return -1.0;
    }
    float lo_r = min(min(dot(r, rel), dot(r, rel + e1)), min(dot(r, rel + e1 + e2), dot(r, rel + e2)));
    if (!(lo_r > 0.0)) {
        return -1.0;
    }
    float cos_phi = dot(r, c) / lc;
    float tan_phi = sqrt(max(1.0 - cos_phi * cos_phi, 0.0)) / cos_phi;
    float v = s * alpha * (tan_phi + alpha);
    int first = 0;
    int count = 0;
    if (alpha < 0.02 && v <= 0.25) {
        first = 0;
        count = 3;
    } else if (!((s + 8.0) * 1.1920929e-7 > SMALL_LIGHT_TRUST * alpha * exp(s * log(cos_phi)))) {
        // The recurrence keeps f32 precision here, at less cost.
        return -1.0;
    } else if (v <= 4.0) {
        first = 3;
        count = 6;
    } else if (v <= 8.0) {
        first = 9;
        count = 8;
    } else {
        return -1.0;
    }
    float lo_n = min(min(dot(n, rel), dot(n, rel + e1)), min(dot(n, rel + e1 + e2), dot(n, rel + e2)));
    float sum = 0.0;
    if (lo_n > 0.0) {
        for (int i = 0; i < count; i++) {
            vec2 ui = small_light_node(first + i);
            for (int j = 0; j < count; j++) {
                vec2 vj = small_light_node(first + j);
                vec3 x = c + e1 * (ui.x - 0.5) + e2 * (vj.x - 0.5);
                sum += ui.y * vj.y * small_light_kernel(x, r, s);
            }
        }
        return h * sum;
    }
    vec3 nrm = cross(e1, e2);
    float area = length(nrm);
    vec3 nl = nrm / area;
    // The clipped polygon's edges, the closing one (exit to entry) fifth:
    // one call site of the triangle rule, as lavapipe pays for each copy.
    Clip3 st = clip3_start();
    for (int i = 0; i < 5; i++) {
        vec3 ka = st.exitp;
        vec3 kb = st.entryp;
        bool edge = st.crossed;
        if (i < 4) {
            vec3 a = light_corner(i, rel, e1, e2);
            vec3 b = light_corner((i + 1) & 3, rel, e1, e2);
            edge = clip_edge3(a, b, dot(n, a), dot(n, b), st, ka, kb);
        }
        if (edge) {
            sum += small_light_triangle(c, ka, kb, nl, r, s, first, count);
        }
    }
    return h * sum / area;
}

// Below this fraction of the most the light could give the point, S is
// taken as 0 (docs/math.md section 4.2).
const float PHONG_NEGLIGIBLE = 1e-6;

// Whether S/I is at most PHONG_NEGLIGIBLE of the most the light could give:
// every direction to the light lies within alpha = asin(rho/d) of its
// centre's, so with theta the angle from R to the centre, S <= Omega
// cos^s(theta - alpha), Omega = 4 pi sin^2(alpha/2) the cone's solid
// angle, and the most is min(Omega, 2 pi/(s + 1)). 1e-4 rad off theta for
// its f32 error. rel = corner - p. Twin: phong_negligible in
// src/shading/lobe_cutoff.rs.
bool phong_negligible(vec3 rel, vec3 e1, vec3 e2, vec3 r, int s) {
    vec3 c = rel + 0.5 * (e1 + e2);
    float d = length(c);
    float rho = 0.5 * max(length(e1 + e2), length(e1 - e2));
    if (!(rho < 0.999 * d)) {
        return false;
    }
    float alpha = asin(rho / d);
    float x = acos(clamp(dot(r, c) / d, -1.0, 1.0)) - alpha - 1e-4;
    if (!(x > 0.0)) {
        return false;
    }
    if (x >= 0.5 * PI) {
        return true;
    }
    float sin_half = sin(0.5 * alpha);
    float omega = 4.0 * PI * sin_half * sin_half;
    float peak = min(omega, 2.0 * PI / float(s + 1));
    return float(s) * log(cos(x)) + log(omega) <= log(PHONG_NEGLIGIBLE * peak);
}

// phong_exact takes phong_planar_df where lambert_exact takes lambert_planar,
// first for a light wider than this fraction of its centre's distance, and
// for a narrower one where phong_small_light does not apply.
const float PHONG_PLANAR_ALPHA = 0.02;

// Arvo's recurrence for tau_s on the light (corner rel relative to p)
// clipped to n.x >= 0 and R.x >= 0: its mean kernel. Twins: polygon_moment,
// exact_mean_kernel in src/shading/moments.rs.
float phong_recurrence(vec3 rel, vec3 e1, vec3 e2, vec3 n, vec3 r, int s) {
    Clip3 st1 = clip3_start();
    Clip3 st2 = clip3_start();
    Moment mo = moment_start(rel + 0.5 * (e1 + e2));
    for (int i = 0; i < 4; i++) {
        vec3 a = light_corner(i, rel, e1, e2);
        vec3 b = light_corner((i + 1) & 3, rel, e1, e2);
        vec3 ka;
        vec3 kb;
        if (clip_edge3(a, b, dot(n, a), dot(n, b), st1, ka, kb)) {
            moment_edge_clip2(mo, st2, ka, kb, r, r, s);
        }
    }
    if (st1.crossed) {
        moment_edge_clip2(mo, st2, st1.exitp, st1.entryp, r, r, s);
    }
    if (st2.crossed) {
        moment_edge(mo, st2.exitp, st2.entryp, r, s);
    }
    if (!mo.has_apex) {
        return 0.0;
    }
    return max(moment_value(mo, s), 0.0) / length(cross(e1, e2));
}

// Exact lobe integral of the light with corner v0 relative to p (a
// double-float: a texture block's corner from planar_block_corner), h the
// point's height over its plane: the light clipped to n.x >= 0 and
// R.x >= 0, then tau_s (integer s); a small light by phong_small_light; a
// point near the light's plane by phong_planar_df (docs/math.md section
// 4.1), and wherever plane_near says so (a texture block of a light whose
// plane p is near: there the recurrence's f32 corners lose h);
// quadrature_ok false leaves phong_small_light out (env_phong_blocks). Twin:
// phong_exact_df in src/shading/area_phong.rs.
float phong_exact_df(DfV3 v0, vec3 e1, vec3 e2, vec3 n, vec3 r, int s, float h, bool plane_near, bool quadrature_ok) {
    vec3 rel = v0.hi;
    float lc = length(rel + 0.5 * (e1 + e2));
    float reach = max(length(e1 + e2), length(e1 - e2));
    bool near = plane_near || (abs(h) < LAMBERT_PLANAR_H * max(lc, reach) && reach > LAMBERT_PLANAR_ALPHA * lc);
    // A small light by the quadrature where it applies (near the plane too);
    // phong_planar_df has one call site, as lavapipe pays for each.
    float small = -1.0;
    if (quadrature_ok && !(near && reach > PHONG_PLANAR_ALPHA * lc) && h > 0.0) {
        small = phong_small_light(rel, e1, e2, n, r, float(s), h);
    }
    float result = 0.0;
#if PLANAR_FORMS
    if (near && small < 0.0) {
        result = phong_planar_df(v0, e1, e2, n, r, s);
    } else
#endif
    if (small >= 0.0) {
        result = small;
    } else if (h > 0.0) {
        // A negligible lobe skips the recurrence: its loops stop where no
        // pixel of a SIMD group needs them (lavapipe runs a branch's
        // straight code for every pixel, but a loop only while a pixel
        // is in it).
        if (!phong_negligible(rel, e1, e2, r, s)) {
            result = phong_recurrence(rel, e1, e2, n, r, s);
        }
    }
    return result;
}

// The same for a light given by its corner (phong_exact_df from corner - p
// as a double-float).
float phong_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s) {
    return phong_exact_df(df_vec_sum(corner, -p), e1, e2, n, r, s, light_height(corner, e1, e2, p), false, true);
}

// The paper's model (section 3): the unit square clipped to z_R/d >= 0 and
// z_n >= 0 (values (u, v, z_R/d, z_n)); visits its fan triangles from one
// apex. paper_setup returns h/d^3 (0 when nothing is lit) and the two
// linear functions.
float paper_setup(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, bool mean_model, out vec3 c_r, out vec3 c_n) {
    vec3 c = centre_from(corner, e1, e2, p);
    float h = light_height(corner, e1, e2, p);
    c_r = vec3(0.0);
    c_n = vec3(0.0);
    if (!(h > 0.0)) {
        return 0.0;
    }
    float d2 = distance_sq(c, e1, e2, mean_model);
    float d = sqrt(d2);
    float r1 = dot(r, e1);
    float r2 = dot(r, e2);
    float n1 = dot(n, e1);
    float n2 = dot(n, e2);
    c_r = vec3(dot(r, c) - 0.5 * (r1 + r2), r1, r2) / d;
    c_n = vec3(dot(n, c) - 0.5 * (n1 + n2), n1, n2);
    return h / (d2 * d);
}

// The paper's own evaluation for one fan triangle: the trinomial
// expansion 2|T|/((s+1)(s+2)) sum_a C(s+2,a) la^a sum_(b+c=s-a) (lb-la)^b (lc-la)^c.
float trinomial_triangle(vec4 t0, vec4 t1, vec4 t2, int s) {
    float area2 = abs(uv_double_area(t0, t1, t2));
    float la = t0.z;
    float db = t1.z - la;
    float dc = t2.z - la;
    float sum = 0.0;
    float binom = 1.0;
    float la_pow = 1.0;
    for (int a = 0; a <= s; a++) {
        int j = s - a;
        float inner = 0.0;
        float db_pow = 1.0;
        for (int b = 0; b <= j; b++) {
            inner += db_pow * powi_(dc, j - b);
            db_pow *= db;
        }
        sum += binom * la_pow * inner;
        binom = binom * float(s + 2 - a) / float(a + 1);
        la_pow *= la;
    }
    float sf = float(s);
    return area2 * sum / ((sf + 1.0) * (sf + 2.0));
}

// "No value" for a logarithm (the integral is 0); GLSL constants cannot be
// infinite.
const float NO_LOG = -3.0e38;
// ln of the largest value a closed form returns (about 3.3e38, below f32's
// 3.4e38), and that value.
const float LN_SATURATE = 88.7;

// f[1, 1 - delta] of x^m: (1 - (1 - delta)^m)/delta without cancellation.
float first_dd_unit(float m, float delta) {
    if (delta == 0.0) {
        return m;
    }
    return -expm1_(m * log1p_(-delta)) / delta;
}

// f[1, beta, gamma] of x^m (1 >= beta >= gamma >= 0): Taylor series about
// the mean node where m sigma <= 1, else the difference quotient.
float second_dd_unit(float m, float beta, float d_ab, float sigma, float d_bc) {
    if (m * sigma <= 1.0) {
        float shift = (d_ab + sigma) / 3.0;
        float xm = 1.0 - shift;
        vec3 dv = vec3(shift, shift - d_ab, shift - sigma);
        float coef = m * (m - 1.0) * 0.5 * pow(xm, m - 2.0);
        float h3 = 1.0;
        float h2 = 1.0;
        float p3 = 1.0;
        float sum = coef;
        float dmax = max(abs(dv.x), max(abs(dv.y), abs(dv.z)));
        float dpow = 1.0;
        for (int k = 0; k < 80; k++) {
            p3 *= dv.z;
            h2 = dv.y * h2 + p3;
            h3 = dv.x * h3 + h2;
            float kf = float(k);
            coef = coef * (m - kf - 2.0) / ((kf + 3.0) * xm);
            sum += coef * h3;
            dpow *= dmax;
            float next_bound = abs(coef * dpow * dmax) * (kf + 4.0) * (kf + 5.0) * 0.5;
            if (next_bound <= 1.1920929e-7 * abs(sum) * 0.01 || coef == 0.0) {
                break;
            }
        }
        return sum;
    }
    float f1b = first_dd_unit(m, d_ab);
    float fbg = beta == 0.0 ? 0.0 : pow(beta, m - 1.0) * first_dd_unit(m, d_bc);
    return (f1b - fbg) / sigma;
}

// ln of integral_T l^s dA by Hermite-Genocchi (2|T| f[la,lb,lc]/((s+1)(s+2)),
// f = x^(s+2)), scaled by the largest value; -inf when it is 0.
float ln_triangle_power_integral(float area2, vec3 vals, float s) {
    vec3 v = max(vals, vec3(0.0));
    // Sort descending.
    float a = max(v.x, max(v.y, v.z));
    float c = min(v.x, min(v.y, v.z));
    float b = v.x + v.y + v.z - a - c;
    if (s == 0.0) {
        return area2 > 0.0 ? log(area2 * 0.5) : NO_LOG;
    }
    if (!(a > 0.0)) {
        return NO_LOG;
    }
    float m = s + 2.0;
    float d_ab = (a - b) / a;
    float sigma = (a - c) / a;
    float d_bc = b > 0.0 ? (b - c) / b : 1.0;
    float dd = second_dd_unit(m, b / a, d_ab, sigma, d_bc);
    float rest = area2 * dd / ((s + 1.0) * m);
    return rest > 0.0 ? s * log(a) + log(rest) : NO_LOG;
}

// Fan triangles of the square clipped by both planes, for the paper's
// model: visits (apex, a, b) for every edge a -> b. mode 0: trinomial with
// integer s, mode 1: stable logarithms with real s (returns the log-sum).
struct PaperAcc {
    vec4 apex;
    bool has_apex;
    float trinomial;   // sum over triangles (mode 0)
    float lmax;        // largest triangle log (mode 1)
    float lsum;        // sum exp(L_T - lmax) (mode 1)
};

void paper_triangle(inout PaperAcc acc, vec4 a, vec4 b, float s, bool stable_mode) {
    if (!acc.has_apex) {
        acc.apex = a;
        acc.has_apex = true;
    }
    if (stable_mode) {
        float l = ln_triangle_power_integral(abs(uv_double_area(acc.apex, a, b)), vec3(acc.apex.z, a.z, b.z), s);
        if (l > NO_LOG) {
            if (l > acc.lmax) {
                acc.lsum = acc.lsum * exp(acc.lmax - l) + 1.0;
                acc.lmax = l;
            } else {
                acc.lsum += exp(l - acc.lmax);
            }
        }
    } else {
        acc.trinomial += trinomial_triangle(acc.apex, a, b, int(s + 0.5));
    }
}

void paper_edge_clip2(inout PaperAcc acc, inout Clip4 st2, vec4 a, vec4 b, float s, bool stable_mode) {
    vec4 ka;
    vec4 kb;
    if (clip_edge4(a, b, 3, st2, ka, kb)) {
        paper_triangle(acc, ka, kb, s, stable_mode);
    }
}

PaperAcc paper_integral(vec3 c_r, vec3 c_n, float s, bool stable_mode) {
    PaperAcc acc;
    acc.apex = vec4(0.0);
    acc.has_apex = false;
    acc.trinomial = 0.0;
    acc.lmax = NO_LOG;
    acc.lsum = 0.0;
    Clip4 st1 = clip4_start();
    Clip4 st2 = clip4_start();
    for (int i = 0; i < 4; i++) {
        vec4 ka;
        vec4 kb;
        if (clip_edge4(unit_square_corner(i, c_r, c_n), unit_square_corner((i + 1) & 3, c_r, c_n), 2, st1, ka, kb)) {
            paper_edge_clip2(acc, st2, ka, kb, s, stable_mode);
        }
    }
    if (st1.crossed) {
        paper_edge_clip2(acc, st2, st1.exitp, st1.entryp, s, stable_mode);
    }
    if (st2.crossed) {
        paper_triangle(acc, st2.exitp, st2.entryp, s, stable_mode);
    }
    return acc;
}

// The paper's model by its own method, the trinomial expansion (integer s).
float phong_paper_trinomial(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s, bool mean_model) {
    vec3 c_r;
    vec3 c_n;
    float pre = paper_setup(corner, e1, e2, p, n, r, mean_model, c_r, c_n);
    if (!(pre > 0.0)) {
        return 0.0;
    }
    PaperAcc acc = paper_integral(c_r, c_n, float(s), false);
    return max(pre * acc.trinomial, 0.0);
}

// The paper's model evaluated stably for real s: per-triangle logarithms,
// combined as exp(L_max) sum exp(L_T - L_max) with the prefactor h/d^3.
float phong_paper_stable(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, float s, bool mean_model) {
    vec3 c_r;
    vec3 c_n;
    float pre = paper_setup(corner, e1, e2, p, n, r, mean_model, c_r, c_n);
    if (!(pre > 0.0)) {
        return 0.0;
    }
    PaperAcc acc = paper_integral(c_r, c_n, s, true);
    if (!(acc.lsum > 0.0)) {
        return 0.0;
    }
    // Saturated below f32's largest value: with the centre distance the
    // model's cosine exceeds 1 on part of the light and, at s = 1e4, its
    // value passes f32's (and even f64's) range (docs/math.md section 3).
    return exp(min(log(pre) + acc.lmax + log(acc.lsum), LN_SATURATE));
}
