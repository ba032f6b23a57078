// The Phong-like lobe integral S = integral L max(0, R.w)^s dw over n.w >= 0
// from a rectangle light. Twins: src/shading/area_phong.rs
// (phong_paper_trinomial, phong_paper_stable, phong_exact, phong_small_light) and
// src/shading/moments.rs (solid_angle, polygon_moment). Each returns the
// mean kernel g: S = radiance * area * g.
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"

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

// A light small enough that its lobe integral is smooth over it: angular
// radius alpha below 0.02, wholly above both planes n.x = 0 and R.x = 0, and
// the lobe's log varying by at most 0.5 across it (s alpha (tan phi +
// alpha), phi the angle from R to the centre). Then the mean kernel by 3x3
// Gauss-Legendre over the light's (u, v): within 5e-6 of the recurrence in
// f64 there (measured 2.1e-6 at the regime's edge), where the recurrence
// cancels like eps/alpha (docs/math.md section 4).
// Writes the kernel to g and returns true, or returns false.
bool phong_small_light(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, float s, float h, out float g) {
    g = 0.0;
    vec3 c = corner + 0.5 * (e1 + e2) - p;
    float lc = length(c);
    float alpha = 0.5 * max(length(e1 + e2), length(e1 - e2)) / lc;
    if (!(alpha < 0.02)) {
        return false;
    }
    vec3 rel = corner - p;
    float lo_n = min(min(dot(n, rel), dot(n, rel + e1)), min(dot(n, rel + e1 + e2), dot(n, rel + e2)));
    float lo_r = min(min(dot(r, rel), dot(r, rel + e1)), min(dot(r, rel + e1 + e2), dot(r, rel + e2)));
    if (!(lo_n > 0.0) || !(lo_r > 0.0)) {
        return false;
    }
    float cos_phi = dot(r, c) / lc;
    float tan_phi = sqrt(max(1.0 - cos_phi * cos_phi, 0.0)) / cos_phi;
    if (!(s * alpha * (tan_phi + alpha) <= 0.5)) {
        return false;
    }
    vec3 node = vec3(0.11270166537925831, 0.5, 0.8872983346207417);
    vec3 weight = vec3(5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0);
    float sum = 0.0;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            vec3 x = c + e1 * (node[i] - 0.5) + e2 * (node[j] - 0.5);
            float r2 = dot(x, x);
            float lr = sqrt(r2);
            float cl = dot(r, x) / lr;
            float lobe = s == 0.0 ? 1.0 : pow(cl, s);
            sum += weight[i] * weight[j] * lobe / (r2 * lr);
        }
    }
    g = h * sum;
    return true;
}

// Arvo's recurrence in the light's own plane, for a point close to it
// (docs/math.md section 4.1). Twins: src/shading/phong_planar.rs
// (moment_edge_terms, planar_point, phong_planar_edge, phong_planar_clip2,
// phong_planar, phong_planar_df).
struct PlanarMoment {
    float edges;
    bool any;
};

// One edge's recurrence contribution from the unit vector wa to its start,
// its great circle's normal nu and angle theta: the end is wa turned by
// theta about nu, and the recurrence runs on the differences between the
// ends, which an edge seen end-on loses when the ends are subtracted.
float moment_edge_terms(vec3 wa, vec3 nu, float theta, vec3 u, int m) {
    if (m <= 1) {
        return 0.0;
    }
    float u_nu = dot(u, nu);
    float ga = dot(u, wa);
    float dga = dot(u, cross(nu, wa));
    float sn = sin(theta);
    float hv = sin(theta * 0.5);
    float vers = 2.0 * hv * hv;
    float dg = sn * dga - vers * ga;
    float ddg = -(sn * ga) - vers * dga;
    float gb = ga + dg;
    float c2 = ga * ga + dga * dga;
    bool odd = (m % 2) == 1;
    float e;
    float pa;
    float dp;
    if (odd) {
        e = -(ga * ddg + dg * dga + dg * ddg) * 0.5 + c2 * theta * 0.5;
        pa = ga * ga * ga;
        dp = dg * (gb * gb + gb * ga + ga * ga);
    } else {
        e = -ddg;
        pa = ga * ga;
        dp = dg * (gb + ga);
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
        e = -(pa * ddg + dp * dga + dp * ddg) / j + (j - 1.0) / j * c2 * e;
        dp = dp * gb * gb + pa * dg * (gb + ga);
        pa = pa * ga * ga;
    }
    return contrib;
}

// The point at coordinate t along a line.
vec2 planar_point(vec3 line, float t) {
    return vec2(t * line.x + line.z * line.y, t * line.y - line.z * line.x);
}

void phong_planar_edge(inout PlanarSum acc, inout PlanarMoment mo, vec3 line, float ta, float tb, float hs, vec3 u, int m) {
    if (!(tb - ta > 0.0)) {
        return;
    }
    mo.any = true;
    float theta = planar_edge(acc, line.z, ta, tb, hs, u.y * line.x - u.x * line.y);
    vec3 a = vec3(planar_point(line, ta), -hs);
    float la = length(a);
    float dd = sqrt(line.z * line.z + hs * hs);
    if (!(dd > 0.0) || !(la > 0.0)) {
        return;
    }
    vec3 nu = vec3(hs * line.y, -hs * line.x, line.z) * (1.0 / dd);
    mo.edges += moment_edge_terms(a * (1.0 / la), nu, theta, u, m);
}

// The edge on line from ta to tb (already clipped by the first plane),
// clipped by the second (line hor2, axis u), into the sums.
void phong_planar_clip2(inout PlanarSum acc, inout PlanarMoment mo, vec3 line, float ta, float tb, float hs, vec3 hor2, vec3 u, inout Clip2 st2, int m) {
    vec2 a = planar_point(line, ta);
    vec2 b = planar_point(line, tb);
    vec2 t;
    if (planar_clip(a, b, line, hor2, u.x * a.x + u.y * a.y - u.z * hs, u.x * b.x + u.y * b.y - u.z * hs, st2, t)) {
        phong_planar_edge(acc, mo, line, t.x, t.y, hs, u, m);
    }
}

void phong_planar_side(inout PlanarSum acc, inout PlanarMoment mo, vec2 a, vec2 b, vec3 line, vec3 hor1, vec3 nn, float hs, inout Clip2 st1, vec3 hor2, vec3 rr, inout Clip2 st2, int m) {
    vec2 t;
    if (planar_clip(a, b, line, hor1, nn.x * a.x + nn.y * a.y - nn.z * hs, nn.x * b.x + nn.y * b.y - nn.z * hs, st1, t)) {
        phong_planar_clip2(acc, mo, line, t.x, t.y, hs, hor2, rr, st2, m);
    }
}

// Exact lobe integral mean kernel from the light's own plane: the light
// clipped twice in its plane, every edge's data for the recurrence in
// closed form, the start values as planar sums.
float phong_planar_df(DfV3 v0, vec3 e1, vec3 e2, vec3 n, vec3 r, int s) {
    bool front;
    PlanarLight pl = planar_light_df(v0, e1, e2, front);
    if (!front) {
        return 0.0;
    }
    float hs = pl.hs;
    vec3 nn = planar_local(pl, n);
    vec3 rr = planar_local(pl, r);
    vec3 hor1 = planar_horizon(nn, hs);
    vec3 hor2 = planar_horizon(rr, hs);
    PlanarSum acc = planar_sum_start();
    PlanarMoment mo;
    mo.edges = 0.0;
    mo.any = false;
    Clip2 st1 = clip2_start();
    Clip2 st2 = clip2_start();
    phong_planar_side(acc, mo, pl.p0, pl.p1, pl.line0, hor1, nn, hs, st1, hor2, rr, st2, s);
    phong_planar_side(acc, mo, pl.p1, pl.p2, pl.line1, hor1, nn, hs, st1, hor2, rr, st2, s);
    phong_planar_side(acc, mo, pl.p2, pl.p3, pl.line2, hor1, nn, hs, st1, hor2, rr, st2, s);
    phong_planar_side(acc, mo, pl.p3, pl.p0, pl.line3, hor1, nn, hs, st1, hor2, rr, st2, s);
    if (st1.exited && st1.entered) {
        phong_planar_clip2(acc, mo, hor1, dot(st1.exitp, hor1.xy), dot(st1.entryp, hor1.xy), hs, hor2, rr, st2, s);
    }
    if (st2.exited && st2.entered) {
        phong_planar_edge(acc, mo, hor2, dot(st2.exitp, hor2.xy), dot(st2.entryp, hor2.xy), hs, rr, s);
    }
    if (!mo.any) {
        return 0.0;
    }
    bool inside = planar_foot_inside(pl) && nn.z <= 0.0 && rr.z <= 0.0;
    float tau1 = 0.5 * (acc.y - rr.z * planar_z(acc, inside));
    float omega = abs(planar_omega(acc, inside));
    float value;
    if (s == 0) {
        value = omega;
    } else if (s == 1) {
        value = tau1;
    } else {
        float start = (s % 2 == 1) ? 2.0 * tau1 : omega;
        value = start / float(s + 1) + mo.edges;
    }
    return max(value, 0.0) / pl.area;
}

float phong_planar(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s) {
    return phong_planar_df(df_vec_sum(corner, -p), e1, e2, n, r, s);
}

// phong_exact takes phong_planar where lambert_exact takes lambert_planar,
// first for a light wider than this fraction of its centre's distance, and
// for a narrower one where phong_small_light does not apply.
const float PHONG_PLANAR_ALPHA = 0.02;

// Exact lobe integral: the light clipped to n.x >= 0 and R.x >= 0, then
// tau_s (integer s); a small light by phong_small_light; a point near the
// light's plane by phong_planar (docs/math.md section 4.1).
float phong_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s) {
    float h = light_height(corner, e1, e2, p);
    float lc = length(corner + 0.5 * (e1 + e2) - p);
    float reach = max(length(e1 + e2), length(e1 - e2));
    bool near = abs(h) < LAMBERT_PLANAR_H * max(lc, reach) && reach > LAMBERT_PLANAR_ALPHA * lc;
    // A small light by the quadrature where it applies (near the plane too);
    // phong_planar has one call site, as lavapipe pays for each.
    float small = 0.0;
    bool quadrature = !(near && reach > PHONG_PLANAR_ALPHA * lc) && h > 0.0
                      && phong_small_light(corner, e1, e2, p, n, r, float(s), h, small);
    if (near && !quadrature) {
        return phong_planar(corner, e1, e2, p, n, r, s);
    }
    if (!(h > 0.0)) {
        return 0.0;
    }
    if (quadrature) {
        return small;
    }
    vec3 rel = corner - p;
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
