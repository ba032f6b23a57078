// Shared helpers of the lighting includes. Twins: src/shading/clip.rs.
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

const float PI = 3.14159265358979;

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
