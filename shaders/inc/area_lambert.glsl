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
    float h = light_height(corner, e1, e2, p);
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
// its relative precision however small the light (docs/math.md section 2),
// for the axis u (n itself, or lambert_planar's in-plane part of n).
float quad_tau1_centred_axis(vec3 h1, vec3 h2, vec3 c, float lc, vec3 n, vec3 u) {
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
            tau += edge_tau1_centred(centred_direction(c, lc, ka), centred_direction(c, lc, kb), wc, u);
        }
    }
    if (st.crossed) {
        tau += edge_tau1_centred(centred_direction(c, lc, st.exitp), centred_direction(c, lc, st.entryp), wc, u);
    }
    return tau;
}

float quad_tau1_centred(vec3 h1, vec3 h2, vec3 c, float lc, vec3 n) {
    return quad_tau1_centred_axis(h1, h2, c, lc, n, n);
}

// Lambert's formula in the light's own plane, for a point close to it: a
// light seen edge-on or nearly touching (docs/math.md section 2.1). Twins:
// src/shading/area_planar.rs (planar_frame_df, planar_light_df, planar_edge,
// planar_meet, planar_cross, planar_clip, planar_side, lambert_planar,
// lambert_planar_df, planar_block_corner, planar_near) and
// src/shading/area_lambert.rs (quad_tau1_centred_axis). A line in the
// plane is vec3(direction, delta): delta the foot's signed distance from it,
// positive on its left.
struct PlanarSum {
    float y;
    float z_plain;
    float g;
    float abs_plain;
    float abs_g;
    float omega_plain;
    float s;
    float abs_omega_plain;
    float abs_s;
};

PlanarSum planar_sum_start() {
    PlanarSum s;
    s.y = 0.0;
    s.z_plain = 0.0;
    s.g = 0.0;
    s.abs_plain = 0.0;
    s.abs_g = 0.0;
    s.omega_plain = 0.0;
    s.s = 0.0;
    s.abs_omega_plain = 0.0;
    s.abs_s = 0.0;
    return s;
}

// The edge on the line at signed distance delta from the foot, from ta to
// tb along it, at height h; nm = n.m for the line's left normal m. Returns
// the edge's angle as seen from p.
float planar_edge(inout PlanarSum acc, float delta, float ta, float tb, float h, float nm) {
    float l = tb - ta;
    if (!(l > 0.0)) {
        return 0.0;
    }
    float d2 = delta * delta + h * h;
    float dd = sqrt(d2);
    if (!(dd > 0.0)) {
        return 0.0;
    }
    float theta = atan_pos(l * dd, d2 + ta * tb);
    acc.y += theta * h * nm / dd;
    float zp = theta * delta / dd;
    acc.z_plain += zp;
    acc.abs_plain += abs(zp);
    float ad = abs(delta);
    float q = ad / dd;
    float omq = h * h / (dd * (dd + ad));
    float dl2 = delta * delta;
    float dphi = atan_pos(ad * l, dl2 + ta * tb);
    float num = omq * ad * l * (dl2 - q * ta * tb);
    float den = (dl2 + q * ta * ta) * (dl2 + q * tb * tb) + omq * omq * dl2 * ta * tb;
    float g = omq * dphi + q * atan2_(num, den);
    if (delta < 0.0) {
        g = -g;
    }
    acc.g += g;
    acc.abs_g += abs(g);
    // The solid angle's S = asin(h tb/(D rho_b)) - asin(h ta/(D rho_a)) as
    // one atan2 with a cancellation-free numerator.
    float la = sqrt(ta * ta + d2);
    float lb = sqrt(tb * tb + d2);
    float k = ta * tb >= 0.0 ? d2 * l * (ta + tb) / (tb * la + ta * lb) : tb * la - ta * lb;
    if (isnan(k) || isinf(k)) {
        k = 0.0;
    }
    float sk = atan2_(h * ad * k, dl2 * la * lb + h * h * ta * tb);
    if (delta < 0.0) {
        sk = -sk;
        dphi = -dphi;
    }
    acc.omega_plain += dphi - sk;
    acc.abs_omega_plain += abs(dphi - sk);
    acc.s += sk;
    acc.abs_s += abs(sk);
    return theta;
}

// Where two lines meet.
vec2 planar_meet(vec3 a, vec3 b) {
    float det = a.x * b.y - a.y * b.x;
    return vec2((a.x * b.z - b.x * a.z) / det, (a.y * b.z - b.y * a.z) / det);
}

// Where edge a -> b (on line edge) crosses the horizon's line.
vec2 planar_cross(vec2 a, vec2 b, vec3 edge, vec3 horizon, float fa, float fb) {
    vec2 q = planar_meet(edge, horizon);
    float lo = dot(a, edge.xy);
    float hi = dot(b, edge.xy);
    float t = dot(q, edge.xy);
    if (t >= lo && t <= hi) {
        return q;
    }
    if (abs(fa) <= abs(fb)) {
        return a + (b - a) * (fa / (fa - fb));
    }
    return b + (a - b) * (fb / (fb - fa));
}

struct Clip2 {
    vec2 exitp;
    vec2 entryp;
    bool exited;
    bool entered;
};

// The part of edge a -> b where the horizon function is >= 0, as its
// coordinates along the edge's line into t; false if nothing survives.
bool planar_clip(vec2 a, vec2 b, vec3 edge, vec3 horizon, float fa, float fb, inout Clip2 st, out vec2 t) {
    t = vec2(dot(a, edge.xy), dot(b, edge.xy));
    if (fa >= 0.0 && fb >= 0.0) {
        return true;
    }
    if (fa >= 0.0) {
        vec2 q = fa > 0.0 ? planar_cross(a, b, edge, horizon, fa, fb) : a;
        st.exitp = q;
        st.exited = true;
        t.y = dot(q, edge.xy);
        return true;
    }
    if (fb >= 0.0) {
        vec2 q = fb > 0.0 ? planar_cross(a, b, edge, horizon, fa, fb) : b;
        st.entryp = q;
        st.entered = true;
        t.x = dot(q, edge.xy);
        return true;
    }
    return false;
}

// Side a -> b of the light, clipped, into the sums (f: the horizon
// function at a and b; n12: the normal's in-plane coordinates).
void planar_side(inout PlanarSum acc, vec2 a, vec2 b, vec3 edge, vec3 horizon, vec2 f, vec2 n12, float h, inout Clip2 st) {
    vec2 t;
    if (planar_clip(a, b, edge, horizon, f.x, f.y, st, t)) {
        float theta = planar_edge(acc, edge.z, t.x, t.y, h, n12.y * edge.x - n12.x * edge.y);
    }
}

// The height of p over the light and each edge line's signed distance
// from the foot, by double-float triple products; |e1 x e2| and its
// direction.
float planar_frame_df(DfV3 v0, vec3 e1, vec3 e2, out vec4 delta, out float area, out vec3 nl) {
    DfV3 dxe = df_cross(e1, e2);
    area = length(dxe.hi);
    nl = dxe.hi * (1.0 / area);
    DfV3 v1 = df_vec_add(v0, e1);
    DfV3 v2 = df_vec_add(v1, e2);
    DfV3 v3 = df_vec_add(v0, e2);
    vec2 hd = df_dot(v0, dxe);
    float h = -(hd.x + hd.y) / area;
    DfV3 m1 = df_cross_f(dxe, e1);
    DfV3 m2 = df_cross_f(dxe, e2);
    float a1 = area * length(e1);
    float a2 = area * length(e2);
    vec2 k0 = df_dot(v0, m1);
    vec2 k1 = df_dot(v1, m2);
    vec2 k2 = df_dot(v2, m1);
    vec2 k3 = df_dot(v3, m2);
    delta = vec4(-(k0.x + k0.y) / a1, -(k1.x + k1.y) / a2, (k2.x + k2.y) / a1, (k3.x + k3.y) / a2);
    return h;
}

// The light in its own frame, lengths in units of its size: t1 along e1,
// t2 = nl x t1; the scaled height hs; the edge lines at their double-float
// distances and the corners where they meet.
struct PlanarLight {
    float hs;
    vec3 line0;
    vec3 line1;
    vec3 line2;
    vec3 line3;
    vec2 p0;
    vec2 p1;
    vec2 p2;
    vec2 p3;
    vec3 t1;
    vec3 t2;
    vec3 nl;
    DfV3 dxe;
    float area;
    float scale;
};

// front: whether p is in front of the light (the rest is valid only then).
// The corner v0 relative to p as a double-float (a texture block's keeps
// the light's plane exactly).
PlanarLight planar_light_df(DfV3 v0, vec3 e1, vec3 e2, out bool front) {
    PlanarLight pl;
    vec4 delta;
    float area;
    vec3 nl;
    float h = planar_frame_df(v0, e1, e2, delta, area, nl);
    front = h > 0.0;
    float l1 = length(e1);
    float l2 = length(e2);
    pl.t1 = e1 * (1.0 / l1);
    pl.t2 = cross(nl, pl.t1);
    pl.nl = nl;
    vec2 d1 = vec2(dot(e2, pl.t1) / l2, dot(e2, pl.t2) / l2);
    pl.scale = 1.0 / (l1 + l2);
    pl.hs = h * pl.scale;
    vec4 ds = delta * pl.scale;
    pl.line0 = vec3(1.0, 0.0, ds.x);
    pl.line1 = vec3(d1, ds.y);
    pl.line2 = vec3(-1.0, 0.0, ds.z);
    pl.line3 = vec3(-d1, ds.w);
    pl.p0 = planar_meet(pl.line3, pl.line0);
    pl.p1 = planar_meet(pl.line0, pl.line1);
    pl.p2 = planar_meet(pl.line1, pl.line2);
    pl.p3 = planar_meet(pl.line2, pl.line3);
    pl.dxe = df_cross(e1, e2);
    pl.area = area;
    return pl;
}

// v in the light's frame, the normal component by the double-float dot.
vec3 planar_local(PlanarLight pl, vec3 v) {
    vec2 z = df_dot(df_vec_sum(v, vec3(0.0)), pl.dxe);
    return vec3(dot(v, pl.t1), dot(v, pl.t2), (z.x + z.y) / pl.area);
}

bool planar_foot_inside(PlanarLight pl) {
    return pl.line0.z >= 0.0 && pl.line1.z >= 0.0 && pl.line2.z >= 0.0 && pl.line3.z >= 0.0;
}

// The plane u.x >= 0 (u in the light's frame) as a line in the light's
// plane at scaled height hs.
vec3 planar_horizon(vec3 u, float hs) {
    float uxy = sqrt(u.x * u.x + u.y * u.y);
    return vec3(u.y / uxy, -u.x / uxy, -u.z * hs / uxy);
}

// Z = sum theta delta / D: the plain sum where its terms share a sign,
// else whichever of it and -sum G cancels less; the solid angle the same.
float planar_z(PlanarSum acc, bool inside) {
    return (inside || acc.abs_plain <= acc.abs_g) ? acc.z_plain : -acc.g;
}

float planar_omega(PlanarSum acc, bool inside) {
    return (inside || acc.abs_omega_plain <= acc.abs_s) ? acc.omega_plain : -acc.s;
}

Clip2 clip2_start() {
    Clip2 st;
    st.exitp = vec2(0.0);
    st.entryp = vec2(0.0);
    st.exited = false;
    st.entered = false;
    return st;
}

// Below this angular size the in-plane part is taken in centred form.
const float PLANAR_CENTRED_ALPHA = 0.5;

// Exact irradiance mean kernel from the light's own plane: the height and
// edge distances exact, the normal's component Z of the edge sum as
// -sum G outside the polygon (it cancels to O(h^2) there as a plain sum),
// each crossing where two lines meet.
float lambert_planar_df(DfV3 v0, vec3 e1, vec3 e2, vec3 n) {
    bool front;
    PlanarLight pl = planar_light_df(v0, e1, e2, front);
    if (!front) {
        return 0.0;
    }
    vec3 nn = planar_local(pl, n);
    float hs = pl.hs;
    vec3 horizon = planar_horizon(nn, hs);
    vec4 f = vec4(nn.x * pl.p0.x + nn.y * pl.p0.y, nn.x * pl.p1.x + nn.y * pl.p1.y,
                  nn.x * pl.p2.x + nn.y * pl.p2.y, nn.x * pl.p3.x + nn.y * pl.p3.y) - nn.z * hs;
    vec2 n12 = nn.xy;
    PlanarSum acc = planar_sum_start();
    Clip2 st = clip2_start();
    planar_side(acc, pl.p0, pl.p1, pl.line0, horizon, f.xy, n12, hs, st);
    planar_side(acc, pl.p1, pl.p2, pl.line1, horizon, f.yz, n12, hs, st);
    planar_side(acc, pl.p2, pl.p3, pl.line2, horizon, f.zw, n12, hs, st);
    planar_side(acc, pl.p3, pl.p0, pl.line3, horizon, f.wx, n12, hs, st);
    if (st.exited && st.entered) {
        float nxy = sqrt(nn.x * nn.x + nn.y * nn.y);
        float theta = planar_edge(acc, horizon.z, dot(st.exitp, horizon.xy), dot(st.entryp, horizon.xy), hs, nxy);
    }
    float z = planar_z(acc, planar_foot_inside(pl) && nn.z <= 0.0);
    vec2 c2 = (pl.p0 + pl.p2) * 0.5;
    vec3 cl = vec3(c2, -hs);
    float lc = length(cl);
    float reach = max(length(e1 + e2), length(e1 - e2)) * pl.scale;
    float y = acc.y;
    if (reach < PLANAR_CENTRED_ALPHA * lc) {
        vec3 h1 = vec3(dot(e1, pl.t1), dot(e1, pl.t2), 0.0) * (0.5 * pl.scale);
        vec3 h2 = vec3(dot(e2, pl.t1), dot(e2, pl.t2), 0.0) * (0.5 * pl.scale);
        y = 2.0 * quad_tau1_centred_axis(h1, h2, cl, lc, nn, vec3(nn.xy, 0.0));
    }
    return max(0.5 * (y - nn.z * z), 0.0) / pl.area;
}

float lambert_planar(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    return lambert_planar_df(df_vec_sum(corner, -p), e1, e2, n);
}

// The corner of block (a, b) of a k x k grid over the light, relative to p,
// as a double-float with exact products: every block in the light's plane.
DfV3 planar_block_corner(DfV3 v0, vec3 e1, vec3 e2, int a, int b, int k) {
    return df_vec_mul_add(df_vec_mul_add(v0, e1, float(a) / float(k)), e2, float(b) / float(k));
}

// lambert_exact takes lambert_planar where |h| is below this fraction of
// the light centre's distance and the light is wider than
// LAMBERT_PLANAR_ALPHA of it (docs/math.md section 2.1).
const float LAMBERT_PLANAR_H = 0.05;
const float LAMBERT_PLANAR_ALPHA = 0.01;

// Whether p is near enough the light's plane for the planar forms.
bool planar_near(vec3 corner, vec3 e1, vec3 e2, vec3 p, float alpha) {
    float h = light_height(corner, e1, e2, p);
    float lc = length(corner + 0.5 * (e1 + e2) - p);
    float reach = max(length(e1 + e2), length(e1 - e2));
    return abs(h) < LAMBERT_PLANAR_H * max(lc, reach) && reach > alpha * lc;
}

// Above this angular diameter (about 2 alpha) the plain edge sum keeps f32
// precision (docs/math.md section 2).
const float LAMBERT_PLAIN_ALPHA = 0.2;

// Exact irradiance (Lambert 1760; Arvo 1995): the light clipped to the
// horizon n.x >= 0, then Lambert's formula edge by edge: the plain sum for
// a light wider than LAMBERT_PLAIN_ALPHA as seen from p, the centred form
// for a narrower one, where the plain sum cancels like eps/alpha
// (docs/math.md section 2); lambert_planar for a point near the light's
// plane, where both lose eps |c| / h (section 2.1; planar false leaves it
// out). The f64 twin falls back to quadrature where its running error
// bound says tau_1 cancelled.
float lambert_exact_in(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, bool planar) {
    float h = light_height(corner, e1, e2, p);
    vec3 r = corner - p;
    vec3 c = r + 0.5 * (e1 + e2);
    float lc = length(c);
    float reach = max(length(e1 + e2), length(e1 - e2));
    // Near the light's plane f32's h is not even sure of its sign.
    if (planar && abs(h) < LAMBERT_PLANAR_H * max(lc, reach) && reach > LAMBERT_PLANAR_ALPHA * lc) {
        return lambert_planar(corner, e1, e2, p, n);
    }
    if (!(h > 0.0)) {
        return 0.0;
    }
    float tau;
    if (LAMBERT_PLAIN_ALPHA * lc < reach) {
        tau = quad_tau1_clipped(r, r + e1, r + e1 + e2, r + e2, n, n);
    } else {
        tau = quad_tau1_centred(0.5 * e1, 0.5 * e2, c, lc, n);
    }
    return max(tau, 0.0) / length(cross(e1, e2));
}

// lambert_exact with the near-plane form where the frame has it
// (PLANAR_FORMS: no object near a light's plane leaves it out);
// ltc_kernel_moved keeps it, as its stretched light may be seen nearly
// edge-on from where the light itself is not. Twin: lambert_exact in
// src/shading/area_lambert.rs.
float lambert_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    return lambert_exact_in(corner, e1, e2, p, n, PLANAR_FORMS != 0);
}
