// Shared types and helpers of the lighting includes. Twins: src/shading/clip.rs.

const float PI = 3.14159265358979;
#define MAX_POLY 8

// A convex polygon in 3D (vertices relative to the shading point).
struct Poly3 {
    vec3 v[MAX_POLY];
    int n;
};

// A convex polygon in a light's (u, v) square with two linear functions
// attached: (u, v, value0, value1).
struct PolyUv {
    vec4 v[MAX_POLY];
    int n;
};

// clip_relative's plane step: keeps the part of p where m.x >= 0
// (Sutherland-Hodgman; a vertex exactly on the plane is kept, a crossing is
// inserted only where the signs strictly differ; fewer than 3 vertices
// leave an empty polygon), as Poly::clip in src/shading/clip.rs.
Poly3 clip_plane(Poly3 p, vec3 m) {
    Poly3 o;
    o.n = 0;
    for (int i = 0; i < p.n; i++) {
        int j = (i + 1 == p.n) ? 0 : i + 1;
        vec3 a = p.v[i];
        vec3 b = p.v[j];
        float fa = dot(m, a);
        float fb = dot(m, b);
        if (fa >= 0.0 && o.n < MAX_POLY) {
            o.v[o.n] = a;
            o.n += 1;
        }
        if (((fa > 0.0 && fb < 0.0) || (fa < 0.0 && fb > 0.0)) && o.n < MAX_POLY) {
            float t = fa / (fa - fb);
            o.v[o.n] = a + (b - a) * t;
            o.n += 1;
        }
    }
    if (o.n < 3) {
        o.n = 0;
    }
    return o;
}

// Keeps the part of the (u, v) polygon where component k (2 or 3) >= 0; new
// vertices get exactly 0 there.
PolyUv clip_uv(PolyUv p, int k) {
    PolyUv o;
    o.n = 0;
    for (int i = 0; i < p.n; i++) {
        int j = (i + 1 == p.n) ? 0 : i + 1;
        vec4 a = p.v[i];
        vec4 b = p.v[j];
        float fa = a[k];
        float fb = b[k];
        if (fa >= 0.0 && o.n < MAX_POLY) {
            o.v[o.n] = a;
            o.n += 1;
        }
        if (((fa > 0.0 && fb < 0.0) || (fa < 0.0 && fb > 0.0)) && o.n < MAX_POLY) {
            float t = fa / (fa - fb);
            vec4 q = a + (b - a) * t;
            q[k] = 0.0;
            o.v[o.n] = q;
            o.n += 1;
        }
    }
    if (o.n < 3) {
        o.n = 0;
    }
    return o;
}

// clip_unit_square: the unit square with z_k = c_k.x + c_k.y u + c_k.z v,
// corner values summed exactly, clipped to z_0 >= 0 and z_1 >= 0.
PolyUv clip_unit_square(vec3 c0, vec3 c1) {
    PolyUv p;
    p.n = 4;
    p.v[0] = vec4(0.0, 0.0, c0.x, c1.x);
    p.v[1] = vec4(1.0, 0.0, c0.x + c0.y, c1.x + c1.y);
    p.v[2] = vec4(1.0, 1.0, c0.x + c0.y + c0.z, c1.x + c1.y + c1.z);
    p.v[3] = vec4(0.0, 1.0, c0.x + c0.z, c1.x + c1.z);
    p = clip_uv(p, 2);
    p = clip_uv(p, 3);
    return p;
}

// Twice the signed area of the (u, v) triangle a, b, c.
float uv_double_area(vec4 a, vec4 b, vec4 c) {
    return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
}

// Kahan's log1p and expm1 (GLSL has neither): exact at 0, no cancellation
// for small arguments.
float log1p_(float x) {
    float u = 1.0 + x;
    if (u == 1.0) {
        return x;
    }
    return log(u) * x / (u - 1.0);
}

float expm1_(float x) {
    float u = exp(x);
    if (u == 1.0) {
        return x;
    }
    float um1 = u - 1.0;
    if (um1 == -1.0) {
        return -1.0;
    }
    return um1 * x / log(u);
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
