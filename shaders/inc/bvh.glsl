// Ray queries against the scene's BVH (docs/math.md section 12.2), built on
// the CPU by src/bvh/mod.rs and uploaded once per scene: nodes of two vec4s,
// (lo, index) and (hi, count) (count 0: children index and index + 1),
// then from frame.shadow_params.y triangles of three vec4s, (v0, outward),
// v1 - v0, v2 - v0. Every triangle blocks from both sides. Twins:
// src/bvh/mod.rs (Bvh::occluded, Bvh::closest, intersect); offset_ray in
// src/reference/visibility.rs. Reads bvh_data (the B_BVH buffer), which
// the entry point declares (lighting.frag).
#include "inc/frame.glsl"

// A ray origin just off the surface at p on the side of n (Wachter and
// Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray
// Tracing Gems, 2019, chapter 6): 256 units in the last place of each
// coordinate along n, or 1/65536 of n where a coordinate is within 1/32
// of zero (where ulps vanish).
vec3 offset_ray(vec3 p, vec3 n) {
    ivec3 k = ivec3(256.0 * n);
    vec3 q = vec3(intBitsToFloat(floatBitsToInt(p.x) + (p.x < 0.0 ? -k.x : k.x)),
                  intBitsToFloat(floatBitsToInt(p.y) + (p.y < 0.0 ? -k.y : k.y)),
                  intBitsToFloat(floatBitsToInt(p.z) + (p.z < 0.0 ? -k.z : k.z)));
    const float near_zero = 1.0 / 32.0;
    const float tiny = 1.0 / 65536.0;
    return vec3(abs(p.x) < near_zero ? p.x + tiny * n.x : q.x,
                abs(p.y) < near_zero ? p.y + tiny * n.y : q.y,
                abs(p.z) < near_zero ? p.z + tiny * n.z : q.z);
}

// Whether o + t d meets the box for some t in [0, tmax] (inv = 1/d, no
// component infinite: see bvh_trace).
bool bvh_slab(vec3 lo, vec3 hi, vec3 o, vec3 inv, float tmax) {
    vec3 t0 = (lo - o) * inv;
    vec3 t1 = (hi - o) * inv;
    vec3 near = min(t0, t1);
    vec3 far = max(t0, t1);
    float enter = max(max(max(near.x, near.y), near.z), 0.0);
    float leave = min(min(min(far.x, far.y), far.z), tmax);
    return enter <= leave;
}

// Moller-Trumbore, both faces: the hit distance in (0, tmax), or -1.
float bvh_intersect(int at, vec3 o, vec3 d, float tmax) {
    vec3 v0 = bvh_data[at].xyz;
    vec3 e1 = bvh_data[at + 1].xyz;
    vec3 e2 = bvh_data[at + 2].xyz;
    vec3 pv = cross(d, e2);
    float det = dot(e1, pv);
    if (det == 0.0) {
        return -1.0;
    }
    float inv = 1.0 / det;
    vec3 s = o - v0;
    float u = dot(s, pv) * inv;
    vec3 q = cross(s, e1);
    float v = dot(d, q) * inv;
    float t = dot(e2, q) * inv;
    return (u >= 0.0 && u <= 1.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < tmax) ? t : -1.0;
}

// The nearest hit on o + t d for t in (0, tmax) if `nearest`, else any
// hit: its distance (-1 for none) and, for the nearest, the hit
// triangle's outward normal (unit) in `hit_normal`.
float bvh_trace(vec3 o, vec3 d, float tmax, bool nearest, out vec3 hit_normal) {
    hit_normal = vec3(0.0);
    if (frame.shadow_params.z == 0u) {
        return -1.0;
    }
    // No zero component: 0 * inf would be NaN where o lies on a slab's plane.
    vec3 ds = vec3(d.x == 0.0 ? 1e-30 : d.x, d.y == 0.0 ? 1e-30 : d.y, d.z == 0.0 ? 1e-30 : d.z);
    vec3 inv = 1.0 / ds;
    int tri_base = int(frame.shadow_params.y);
    int stack[BVH_STACK + 1];
    int sp = 1;
    stack[0] = 0;
    float best = -1.0;
    while (sp > 0) {
        sp -= 1;
        int at = BVH_NODE_VEC4S * stack[sp];
        vec4 a = bvh_data[at];
        vec4 b = bvh_data[at + 1];
        if (!bvh_slab(a.xyz, b.xyz, o, inv, tmax)) {
            continue;
        }
        int index = int(a.w);
        int count = int(b.w);
        if (count == 0) {
            stack[sp] = index;
            stack[sp + 1] = index + 1;
            sp += 2;
            continue;
        }
        for (int k = index; k < index + count; k++) {
            int tri = tri_base + BVH_TRIANGLE_VEC4S * k;
            float t = bvh_intersect(tri, o, d, tmax);
            if (t > 0.0) {
                if (!nearest) {
                    return t;
                }
                tmax = t;
                best = t;
                hit_normal = normalize(bvh_data[tri].w * cross(bvh_data[tri + 1].xyz, bvh_data[tri + 2].xyz));
            }
        }
    }
    return best;
}
