#version 450
// The cube from an equirect by gathering (docs/math.md section 7.1):
// invocation i is cube texel i; the texel is the mean of the equirect's
// piecewise-constant function over n x n sub-cells of its face-plane
// square, each the mean over its (phi, theta) box, weighted by its
// centre's Jacobian |q|^-3. Mitsuba's frame: phi = atan2(d.x, -d.z) in
// [0, 2 pi), theta from +y. Twins: src/env/resample.rs (same names).
#include "generated/layout.glsl"
#include "inc/cubemap.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_EQUIRECT) readonly buffer Equirect {
    vec4 source[];
};
layout(std430, set = 0, binding = B_EQUIRECT_CUBE) buffer Cube {
    vec4 cube[];
};
layout(push_constant) uniform Push {
    int m;
    int n;
    int w;
    int h;
} pc;

const float PI = 3.14159265358979;

vec2 phi_theta(vec3 q) {
    float phi = atan(q.x, -q.z);
    return vec2(phi < 0.0 ? phi + 2.0 * PI : phi, atan(length(q.xz), q.y));
}

float cos_difference(float a, float b) {
    return 2.0 * sin(0.5 * (a + b)) * sin(0.5 * (b - a));
}

vec3 equirect_box_mean(vec2 ps, vec2 ths) {
    int w = pc.w;
    int h = pc.h;
    float dphi = 2.0 * PI / float(w);
    float dth = PI / float(h);
    int x0 = int(floor(ps.x / dphi));
    int x1 = max(int(ceil(ps.y / dphi)), 1);
    vec3 acc = vec3(0.0);
    float area = 0.0;
    for (int y = max(min(int(ths.x / dth), h - 1) - 1, 0); y < h && float(y) * dth <= ths.y; y++) {
        float lo = max(float(y) * dth, ths.x);
        float hi = min(float(y + 1) * dth, ths.y);
        if (hi <= lo) {
            continue;
        }
        float oz = cos_difference(lo, hi);
        for (int x = x0; x < x1; x++) {
            float op = min(float(x + 1) * dphi, ps.y) - max(float(x) * dphi, ps.x);
            if (op <= 0.0) {
                continue;
            }
            float a = op * oz;
            acc += a * source[y * w + x % w].rgb;
            area += a;
        }
    }
    if (area > 0.0) {
        return acc / area;
    }
    // A box of no area: the texel at its centre.
    int yr = min(int(0.5 * (ths.x + ths.y) / dth), h - 1);
    int xr = min(int(0.5 * (ps.x + ps.y) / dphi), 2 * w - 1) % w;
    return source[yr * w + xr].rgb;
}

void subcell_box(int face, float s0, float t0, float e, out vec2 ps, out vec2 ths) {
    float pc_phi = phi_theta(face_point(face, s0 + 0.5 * e, t0 + 0.5 * e)).x;
    ps = vec2(1e30, -1e30);
    ths = vec2(1e30, -1e30);
    for (int k = 0; k < 4; k++) {
        vec2 pt = phi_theta(face_point(face, s0 + ((k & 1) == 0 ? 0.0 : e), t0 + (k < 2 ? 0.0 : e)));
        float dp = pt.x - pc_phi;
        if (dp > PI) {
            dp -= 2.0 * PI;
        } else if (dp < -PI) {
            dp += 2.0 * PI;
        }
        ps = vec2(min(ps.x, pc_phi + dp), max(ps.y, pc_phi + dp));
        ths = vec2(min(ths.x, pt.y), max(ths.y, pt.y));
    }
    bool pole = (face == 2 || face == 3) && s0 <= 0.0 && s0 + e >= 0.0 && t0 <= 0.0 && t0 + e >= 0.0;
    if (pole) {
        ps = vec2(0.0, 2.0 * PI);
        ths = face == 2 ? vec2(0.0, ths.y) : vec2(ths.x, PI);
        return;
    }
    if (ps.x < 0.0) {
        ps += 2.0 * PI;
    }
}

vec3 cube_from_equirect_texel(int m, int i, int n) {
    int face = i / (m * m);
    int rest = i % (m * m);
    int row = rest / m;
    int col = rest % m;
    float s0 = -1.0 + 2.0 * float(col) / float(m);
    float t0 = -1.0 + 2.0 * float(row) / float(m);
    float step = 2.0 / float(m * n);
    vec3 acc = vec3(0.0);
    float total = 0.0;
    for (int b = 0; b < n; b++) {
        for (int a = 0; a < n; a++) {
            float s = s0 + float(a) * step;
            float t = t0 + float(b) * step;
            vec3 q = face_point(face, s + 0.5 * step, t + 0.5 * step);
            float r2 = dot(q, q);
            float wgt = 1.0 / (r2 * sqrt(r2));
            vec2 ps;
            vec2 ths;
            subcell_box(face, s, t, step, ps, ths);
            acc += wgt * equirect_box_mean(ps, ths);
            total += wgt;
        }
    }
    return acc / total;
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= 6 * pc.m * pc.m) {
        return;
    }
    cube[i] = vec4(cube_from_equirect_texel(pc.m, i, pc.n), 0.0);
}
