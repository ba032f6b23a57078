// Irradiance from a rectangle light on a Lambertian surface. Twins:
// src/shading/area_lambert.rs (lambert_paper, lambert_exact,
// square_linear_integral, distance_sq, lambert_paper_at, centre_offset, centred_direction,
// edge_tau1_centred, quad_tau1_centred) and src/shading/moments.rs
// (polygon_moment, the first moment). Each returns the mean kernel g: E = radiance * area * g.
#include "inc/common.glsl"

// Integral over the unit square of max(0, z0 + z1 u + z2 v): the square
// clipped to z >= 0, fan triangles from one apex, area times vertex mean
// (one clip in place of the paper's Table I).
float square_linear_integral(float z0, float z1, float z2) {
    vec3 c0 = vec3(z0, z1, z2);
    vec3 c1 = vec3(1.0, 0.0, 0.0);
    Clip4 st = clip4_start();
    float sum = 0.0;
    vec4 apex = vec4(0.0);
    bool has_apex = false;
    for (int i = 0; i < 4; i++) {
        vec4 ka;
        vec4 kb;
        if (clip_edge4(unit_square_corner(i, c0, c1), unit_square_corner((i + 1) & 3, c0, c1), 2, st, ka, kb)) {
            if (!has_apex) {
                apex = ka;
                has_apex = true;
            }
            sum += uv_double_area(apex, ka, kb) * (apex.z + ka.z + kb.z);
        }
    }
    if (st.crossed) {
        sum += uv_double_area(apex, st.exitp, st.entryp) * (apex.z + st.exitp.z + st.entryp.z);
    }
    return sum / 6.0;
}

// The paper's squared distance from the centre's offset c: |c|^2
// (mean_model false) or the exact mean of |q - p|^2 over the parallelogram.
float distance_sq(vec3 c, vec3 e1, vec3 e2, bool mean_model) {
    float d2 = dot(c, c);
    if (mean_model) {
        d2 += (dot(e1, e1) + dot(e2, e2)) / 12.0;
    }
    return d2;
}

// The same from the centre's offset c and the height h > 0 (what
// lambert_auto has already computed).
float lambert_paper_at(vec3 c, float h, vec3 e1, vec3 e2, vec3 n, bool mean_model) {
    float d2 = distance_sq(c, e1, e2, mean_model);
    float z1 = dot(n, e1);
    float z2 = dot(n, e2);
    float i = square_linear_integral(dot(n, c) - 0.5 * (z1 + z2), z1, z2);
    return h / (d2 * d2) * max(i, 0.0);
}

// Alnasser and Foroosh, section 3: E ~= I h/d^4 integral max(0, z) du dv,
// the distance |q - p| replaced by the constant d. h, d and z at the
// corner come from the centre's offset (accurate near the light).
float lambert_paper(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, bool mean_model) {
    vec3 c = centre_from(corner, e1, e2, p);
    float h = -dot(normalize(cross(e1, e2)), c);
    if (!(h > 0.0)) {
        return 0.0;
    }
    return lambert_paper_at(c, h, e1, e2, n, mean_model);
}


// Corner i of the light relative to p (counter-clockwise about its normal).
vec3 light_corner(int i, vec3 r, vec3 e1, vec3 e2) {
    if (i == 0) {
        return r;
    }
    if (i == 1) {
        return r + e1;
    }
    if (i == 2) {
        return r + e1 + e2;
    }
    return r + e2;
}

// One edge's term of Lambert's polygon formula, -1/2 theta u.nu, nu the
// unit normal of the edge's great circle from the edge vector (precision
// for short edges), as in polygon_moment.
float edge_tau1(vec3 a, vec3 b, vec3 u) {
    vec3 cr = cross(a, b - a);
    float s = length(cr);
    if (s == 0.0) {
        return 0.0;
    }
    return -0.5 * atan_pos(s, dot(a, b)) * dot(u, cr) / s;
}

// tau_1 = integral max(0, u.w) dw over the quad q0..q3 (relative to the
// eye) clipped to m.x >= 0, by the plain edge sum (the cube faces of
// env_dct.glsl: large polygons, which do not cancel).
float quad_tau1_clipped(vec3 q0, vec3 q1, vec3 q2, vec3 q3, vec3 m, vec3 u) {
    Clip3 st = clip3_start();
    float sum = 0.0;
    vec3 ka;
    vec3 kb;
    float f0 = dot(m, q0);
    float f1 = dot(m, q1);
    float f2 = dot(m, q2);
    float f3 = dot(m, q3);
    if (clip_edge3(q0, q1, f0, f1, st, ka, kb)) {
        sum += edge_tau1(ka, kb, u);
    }
    if (clip_edge3(q1, q2, f1, f2, st, ka, kb)) {
        sum += edge_tau1(ka, kb, u);
    }
    if (clip_edge3(q2, q3, f2, f3, st, ka, kb)) {
        sum += edge_tau1(ka, kb, u);
    }
    if (clip_edge3(q3, q0, f3, f0, st, ka, kb)) {
        sum += edge_tau1(ka, kb, u);
    }
    if (st.crossed) {
        sum += edge_tau1(st.exitp, st.entryp, u);
    }
    return sum;
}

// w(c + d) - w(c), w the unit vector, from the offset d without the
// cancellation of subtracting two unit vectors (docs/math.md section 2):
// d/|q| - w(c) (2 c.d + |d|^2)/(|q| (|c| + |q|)), q = c + d, lc = |c|.
vec3 centred_direction(vec3 c, float lc, vec3 d) {
    vec3 q = c + d;
    float lq = length(q);
    return d / lq - (c / lc) * ((2.0 * dot(c, d) + dot(d, d)) / (lq * (lc + lq)));
}

// Edge a -> b's Lambert term, -1/2 n.(theta/sin theta) (w_a x w_b), from
// u_a = w_a - wc and u_b = w_b - wc: w_a x w_b = wc x (u_b - u_a) + u_a x u_b,
// and the first part sums to zero around any closed polygon, so it is left
// out; theta/sin theta - 1 by its series for small theta. Every term keeps
// its relative precision however small the polygon (docs/math.md section 2).
float edge_tau1_centred(vec3 ua, vec3 ub, vec3 wc, vec3 n) {
    vec3 w = cross(ua, ub);
    vec3 du = ub - ua;
    vec3 x = cross(wc, du) + w;
    float s = length(x);
    float th = atan_pos(s, 1.0 - 0.5 * dot(du, du));
    float t2 = th * th;
    float g = th < 0.03 ? t2 * (1.0 / 6.0 + t2 * (7.0 / 360.0)) : th / s - 1.0;
    return -0.5 * dot(n, w + g * x);
}

// Corner i of a light as its offset from the centre (h1, h2: half edges),
// counter-clockwise about its normal as light_corner.
vec3 centre_offset(int i, vec3 h1, vec3 h2) {
    if (i == 0) {
        return -h1 - h2;
    }
    if (i == 1) {
        return h1 - h2;
    }
    if (i == 2) {
        return h1 + h2;
    }
    return h2 - h1;
}

// tau_1 of the light (half edges h1, h2, centre c relative to the eye,
// lc = |c|) clipped to n.(c + d) >= 0, in centred form: every term keeps
// its relative precision however small the light (docs/math.md section 2).
float quad_tau1_centred(vec3 h1, vec3 h2, vec3 c, float lc, vec3 n) {
    vec3 wc = c / lc;
    float nc = dot(n, c);
    Clip3 st = clip3_start();
    float tau = 0.0;
    for (int i = 0; i < 4; i++) {
        vec3 da = centre_offset(i, h1, h2);
        vec3 db = centre_offset((i + 1) & 3, h1, h2);
        vec3 ka;
        vec3 kb;
        if (clip_edge3(da, db, nc + dot(n, da), nc + dot(n, db), st, ka, kb)) {
            tau += edge_tau1_centred(centred_direction(c, lc, ka), centred_direction(c, lc, kb), wc, n);
        }
    }
    if (st.crossed) {
        tau += edge_tau1_centred(centred_direction(c, lc, st.exitp), centred_direction(c, lc, st.entryp), wc, n);
    }
    return tau;
}

// Above this angular diameter (about 2 alpha) the plain edge sum keeps f32
// precision (docs/math.md section 2).
const float LAMBERT_PLAIN_ALPHA = 0.2;

// Exact irradiance (Lambert 1760; Arvo 1995): the light clipped to the
// horizon n.x >= 0, then Lambert's formula edge by edge: the plain sum for
// a light wider than LAMBERT_PLAIN_ALPHA as seen from p, the centred form
// for a narrower one, where the plain sum cancels like eps/alpha
// (docs/math.md section 2). The f64 twin falls back to quadrature where
// its running error bound says tau_1 cancelled.
float lambert_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    vec3 nl = normalize(cross(e1, e2));
    float h = dot(nl, p - corner);
    if (!(h > 0.0)) {
        return 0.0;
    }
    vec3 r = corner - p;
    vec3 c = r + 0.5 * (e1 + e2);
    float lc = length(c);
    float tau;
    if (LAMBERT_PLAIN_ALPHA * lc < max(length(e1 + e2), length(e1 - e2))) {
        tau = quad_tau1_clipped(r, r + e1, r + e1 + e2, r + e2, n, n);
    } else {
        tau = quad_tau1_centred(0.5 * e1, 0.5 * e2, c, lc, n);
    }
    return max(tau, 0.0) / length(cross(e1, e2));
}
