// Shared helpers of the lighting includes. Twins: src/geometry/clip.rs
// (clip_relative, clip_unit_square, uv_double_area) and src/geometry/real.rs.
//
// Clipping without polygons. The Rust twins clip a polygon and walk its
// edges; a shader that stores polygons in local arrays indexes them
// dynamically, which llvmpipe (lavapipe) turns into scratch memory (the
// first frame at 256^2 took 5-15x longer than with the code below). So
// the shaders clip edge by edge: every
// integral they need is a sum over the clipped polygon's edges (or over fan
// triangles from one apex), and a convex polygon cut by one plane is its
// surviving edge pieces plus the one edge along the plane, from where the
// boundary leaves the half-space to where it comes back. Vertices exactly
// on the plane are kept and crossings are inserted only where the signs
// strictly differ, as in Sutherland-Hodgman (Poly::clip): the same
// polygon, so the same integral.
#include "inc/frame.glsl"

const float PI = 3.14159265358979;

// Compensated sums (docs/math.md section 1). Twins: src/shading/area_lambert.rs
// (two_sum_err, centre_from).
// The rounding error (a + b) - s of s = a + b, exactly (Knuth's TwoSum);
// the caller computes s. s times the frame's opaque 1.0 keeps the compiler
// from folding (a + b) - a to b, which would make the error 0.
vec3 two_sum_err(vec3 a, vec3 b, vec3 s) {
    vec3 bb = s * opaque_one() - a;
    return (a - (s - bb)) + (b - bb);
}

// The light's centre relative to p, corner + (e1 + e2)/2 - p, accurate
// relative to its own length however near p is: the three sums of exact
// inputs carry their rounding errors into one last sum.
vec3 centre_from(vec3 corner, vec3 e1, vec3 e2, vec3 p) {
    vec3 a = corner - p;
    vec3 ea = two_sum_err(corner, -p, a);
    vec3 b = 0.5 * e1 + 0.5 * e2;
    vec3 eb = two_sum_err(0.5 * e1, 0.5 * e2, b);
    vec3 s = a + b;
    vec3 es = two_sum_err(a, b, s);
    return s + (ea + eb + es);
}

// Double-float arithmetic: a value as hi + lo, about twice f32's
// precision, by TwoSum and Dekker's product with Veltkamp's split; no fused
// multiply-add needed (llvmpipe fuses none; where a driver contracts, the
// opaque 1.0 below keeps every rounding the unfused code has). Used on the
// ill-conditioned path only (docs/math.md section 2.1). Twins:
// src/geometry/double_float.rs (df_two_sum, df_split, df_two_prod, df_add,
// df_mul_f, df_mul, df_vec_sum, df_vec_add, df_vec_mul_add, df_cross,
// df_cross_f, df_dot).
// The opaque 1.0 keeps the compiler from folding the error terms to 0.
vec2 df_two_sum(float a, float b) {
    float s = a + b;
    float bb = s * opaque_one() - a;
    return vec2(s, (a - (s - bb)) + (b - bb));
}

vec2 df_split(float a) {
    // c rounded before the opaque 1.0: a driver that contracts c - a into
    // an fma then computes exactly what the unfused code does.
    float c = (4097.0 * a) * opaque_one();
    float hi = c - (c - a);
    return vec2(hi, a - hi);
}

vec2 df_two_prod(float a, float b) {
    // p rounded before the opaque 1.0, so that no contraction forms a * b
    // exactly inside the error term; the halves' products are exact anyway.
    float p = (a * b) * opaque_one();
    vec2 sa = df_split(a);
    vec2 sb = df_split(b);
    return vec2(p, ((sa.x * sb.x - p) + sa.x * sb.y + sa.y * sb.x) + sa.y * sb.y);
}

vec2 df_add(vec2 a, vec2 b) {
    vec2 s = df_two_sum(a.x, b.x);
    return vec2(s.x, s.y + (a.y + b.y));
}

vec2 df_mul_f(vec2 a, float b) {
    vec2 p = df_two_prod(a.x, b);
    return vec2(p.x, p.y + a.y * b);
}

vec2 df_mul(vec2 a, vec2 b) {
    vec2 p = df_two_prod(a.x, b.x);
    return vec2(p.x, p.y + (a.x * b.y + a.y * b.x));
}

struct DfV3 {
    vec3 hi;
    vec3 lo;
};

DfV3 df_vec_sum(vec3 a, vec3 b) {
    vec2 x = df_two_sum(a.x, b.x);
    vec2 y = df_two_sum(a.y, b.y);
    vec2 z = df_two_sum(a.z, b.z);
    DfV3 r;
    r.hi = vec3(x.x, y.x, z.x);
    r.lo = vec3(x.y, y.y, z.y);
    return r;
}

DfV3 df_vec_add(DfV3 a, vec3 b) {
    DfV3 s = df_vec_sum(a.hi, b);
    s.lo = s.lo + a.lo;
    return s;
}

DfV3 df_vec_mul_add(DfV3 v, vec3 e, float k) {
    vec2 x = df_add(vec2(v.hi.x, v.lo.x), df_two_prod(e.x, k));
    vec2 y = df_add(vec2(v.hi.y, v.lo.y), df_two_prod(e.y, k));
    vec2 z = df_add(vec2(v.hi.z, v.lo.z), df_two_prod(e.z, k));
    DfV3 r;
    r.hi = vec3(x.x, y.x, z.x);
    r.lo = vec3(x.y, y.y, z.y);
    return r;
}

DfV3 df_from3(vec2 x, vec2 y, vec2 z) {
    DfV3 r;
    r.hi = vec3(x.x, y.x, z.x);
    r.lo = vec3(x.y, y.y, z.y);
    return r;
}

DfV3 df_cross(vec3 a, vec3 b) {
    vec2 x = df_add(df_two_prod(a.y, b.z), -df_two_prod(a.z, b.y));
    vec2 y = df_add(df_two_prod(a.z, b.x), -df_two_prod(a.x, b.z));
    vec2 z = df_add(df_two_prod(a.x, b.y), -df_two_prod(a.y, b.x));
    return df_from3(x, y, z);
}

DfV3 df_cross_f(DfV3 a, vec3 b) {
    vec2 ax = vec2(a.hi.x, a.lo.x);
    vec2 ay = vec2(a.hi.y, a.lo.y);
    vec2 az = vec2(a.hi.z, a.lo.z);
    vec2 x = df_add(df_mul_f(ay, b.z), -df_mul_f(az, b.y));
    vec2 y = df_add(df_mul_f(az, b.x), -df_mul_f(ax, b.z));
    vec2 z = df_add(df_mul_f(ax, b.y), -df_mul_f(ay, b.x));
    return df_from3(x, y, z);
}

vec2 df_dot(DfV3 a, DfV3 b) {
    vec2 x = df_mul(vec2(a.hi.x, a.lo.x), vec2(b.hi.x, b.lo.x));
    vec2 y = df_mul(vec2(a.hi.y, a.lo.y), vec2(b.hi.y, b.lo.y));
    vec2 z = df_mul(vec2(a.hi.z, a.lo.z), vec2(b.hi.z, b.lo.z));
    return df_add(df_add(x, y), z);
}

// The height of p over the light's plane, nl.(p - corner): in f32 where
// that is sure of its digits, else by the double-float triple product, so
// that every method agrees with its twin on which side of the light a
// point just off its plane is (docs/math.md section 2.1). Twin:
// light_height in src/shading/area_planar.rs.
const float LIGHT_HEIGHT_SURE = 0.01;

// The near-plane forms (lambert_planar, phong_planar_df): a frame leaves
// them out (PLANAR_FORMS 0) when no object comes near any light's plane.
#ifndef PLANAR_FORMS
#define PLANAR_FORMS 1
#endif

float light_height(vec3 corner, vec3 e1, vec3 e2, vec3 p) {
    vec3 rel = p - corner;
    vec3 d = cross(e1, e2);
    float h = dot(d, rel) / length(d);
    if (abs(h) > LIGHT_HEIGHT_SURE * length(rel)) {
        return h;
    }
    DfV3 dxe = df_cross(e1, e2);
    vec2 hd = df_dot(df_vec_sum(corner, -p), dxe);
    return -(hd.x + hd.y) / length(dxe.hi);
}

// Where the boundary leaves (exitp) and re-enters (entryp) the half-space.
struct Clip3 {
    vec3 exitp;
    vec3 entryp;
    bool crossed;
};

Clip3 clip3_start() {
    Clip3 c;
    c.exitp = vec3(0.0);
    c.entryp = vec3(0.0);
    c.crossed = false;
    return c;
}

// The part of edge a -> b where f >= 0 (fa, fb: f at a, b), into ka -> kb;
// false if nothing survives. Records the exit and entry points.
bool clip_edge3(vec3 a, vec3 b, float fa, float fb, inout Clip3 st, out vec3 ka, out vec3 kb) {
    ka = a;
    kb = b;
    if (fa >= 0.0 && fb >= 0.0) {
        return true;
    }
    if (fa >= 0.0) {
        vec3 p = fa > 0.0 ? a + (b - a) * (fa / (fa - fb)) : a;
        st.exitp = p;
        st.crossed = true;
        kb = p;
        return true;
    }
    if (fb >= 0.0) {
        vec3 p = fb > 0.0 ? a + (b - a) * (fa / (fa - fb)) : b;
        st.entryp = p;
        ka = p;
        return true;
    }
    return false;
}

// The same in a light's (u, v) square with values (u, v, z0, z1), clipping
// on component k; new vertices get exactly 0 there.
struct Clip4 {
    vec4 exitp;
    vec4 entryp;
    bool crossed;
};

Clip4 clip4_start() {
    Clip4 c;
    c.exitp = vec4(0.0);
    c.entryp = vec4(0.0);
    c.crossed = false;
    return c;
}

bool clip_edge4(vec4 a, vec4 b, int k, inout Clip4 st, out vec4 ka, out vec4 kb) {
    float fa = a[k];
    float fb = b[k];
    ka = a;
    kb = b;
    if (fa >= 0.0 && fb >= 0.0) {
        return true;
    }
    if (fa >= 0.0) {
        vec4 p = a;
        if (fa > 0.0) {
            p = a + (b - a) * (fa / (fa - fb));
            p[k] = 0.0;
        }
        st.exitp = p;
        st.crossed = true;
        kb = p;
        return true;
    }
    if (fb >= 0.0) {
        vec4 p = b;
        if (fb > 0.0) {
            p = a + (b - a) * (fa / (fa - fb));
            p[k] = 0.0;
        }
        st.entryp = p;
        ka = p;
        return true;
    }
    return false;
}

// clip_unit_square's corners: (u, v, z0, z1) with z_k = c_k.x + c_k.y u +
// c_k.z v summed exactly at the corners.
vec4 unit_square_corner(int i, vec3 c0, vec3 c1) {
    if (i == 0) {
        return vec4(0.0, 0.0, c0.x, c1.x);
    }
    if (i == 1) {
        return vec4(1.0, 0.0, c0.x + c0.y, c1.x + c1.y);
    }
    if (i == 2) {
        return vec4(1.0, 1.0, c0.x + c0.y + c0.z, c1.x + c1.y + c1.z);
    }
    return vec4(0.0, 1.0, c0.x + c0.z, c1.x + c1.z);
}

// The largest radiance, irradiance or lobe integral the lighting pass
// writes (just below f32's 3.4e38): values past f32's range saturate here
// rather than become inf.
const float SATURATE = 3.0e38;

// Twice the signed area of the (u, v) triangle a, b, c.
float uv_double_area(vec4 a, vec4 b, vec4 c) {
    return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
}

// atan2(y, x) for y >= 0, in [0, pi], to about 1 ulp: the driver's atan
// (llvmpipe's) is off by up to ~1e-6 relative, which the edge sums of the
// closed forms amplify where they cancel (docs/math.md section 2). Range
// reduction to |u| <= tan(pi/12), then the Taylor series to u^11
// (truncation below 3e-9). Twin: atan_pos in src/geometry/real.rs.
float atan_pos(float y, float x) {
    float ax = abs(x);
    if (!(y > 0.0)) {
        return x < 0.0 ? 3.14159265 : 0.0;
    }
    bool swap = y > ax;
    float t = swap ? ax / y : y / ax;
    bool reduced = t > 0.26794919;
    float u = reduced ? (t * 1.7320508 - 1.0) / (t + 1.7320508) : t;
    float u2 = u * u;
    float r = u * (1.0 + u2 * (-1.0 / 3.0 + u2 * (0.2 + u2 * (-1.0 / 7.0 + u2 * (1.0 / 9.0 - u2 / 11.0)))));
    if (reduced) {
        r += 0.52359878;
    }
    if (swap) {
        r = 1.57079633 - r;
    }
    if (x < 0.0) {
        r = 3.14159265 - r;
    }
    return r;
}

// atan2(y, x) in [-pi, pi] by atan_pos. Twin: atan2_ in src/geometry/real.rs.
float atan2_(float y, float x) {
    float r = atan_pos(abs(y), x);
    return y < 0.0 ? -r : r;
}

// log1p and expm1 (GLSL has neither; the Rust twins use std's ln_1p and
// exp_m1). Not Kahan's log(u) x/(u - 1): that needs a log accurate relative
// to u - 1 near u = 1, and llvmpipe's is not (10% off at x = 1e-6). Small
// arguments by series instead: log1p(x) = 2 atanh(x/(2 + x)) to z^13 for
// |x| < 0.5 (|z| < 0.2, truncation below 1e-10), expm1 by Taylor to x^11
// for |x| < 0.5 (below 2e-11).
float log1p_(float x) {
    if (abs(x) < 0.5) {
        float z = x / (2.0 + x);
        float z2 = z * z;
        return 2.0 * z * (1.0 + z2 * (1.0 / 3.0 + z2 * (0.2 + z2 * (1.0 / 7.0 + z2 * (1.0 / 9.0 + z2 * (1.0 / 11.0 + z2 / 13.0))))));
    }
    return log(1.0 + x);
}

float expm1_(float x) {
    if (abs(x) < 0.5) {
        float t = 1.0 + x / 11.0;
        t = 1.0 + x * t / 10.0;
        t = 1.0 + x * t / 9.0;
        t = 1.0 + x * t / 8.0;
        t = 1.0 + x * t / 7.0;
        t = 1.0 + x * t / 6.0;
        t = 1.0 + x * t / 5.0;
        t = 1.0 + x * t / 4.0;
        t = 1.0 + x * t / 3.0;
        t = 1.0 + x * t / 2.0;
        return x * t;
    }
    return exp(x) - 1.0;
}

// x^k for integer k >= 0 by squaring (pow() is undefined for x < 0), as
// Rust's powi.
float powi_(float x, int k) {
    float r = 1.0;
    float b = x;
    int e = k;
    while (e > 0) {
        if ((e & 1) == 1) {
            r *= b;
        }
        b *= b;
        e >>= 1;
    }
    return r;
}

// PCG-RXS-M-XS 32-bit hash (Jarzynski and Olano 2020, "Hash Functions for
// GPU Rendering", JCGT 9(3)).
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

float uniform_float(inout uint state) {
    state = pcg_hash(state);
    return float(state >> 8) * (1.0 / 16777216.0);
}
