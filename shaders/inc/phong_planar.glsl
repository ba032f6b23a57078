// The lobe integral S near a rectangle light's plane: Arvo's recurrence in
// the light's own plane (docs/math.md section 4.1), what phong_exact_df
// takes there. Twins: src/shading/phong_planar.rs.
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"

// Arvo's recurrence in the light's own plane, for a point close to it
// (docs/math.md section 4.1). Twins: src/shading/phong_planar.rs
// (moment_edge_terms, planar_point, phong_planar_edge, phong_planar_clip2,
// phong_planar_df).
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
