// Soft shadows from distance cubes (docs/math.md section 12): each shadowed
// light has six faces of SHADOW_SIZE^2 distances from its centre, in
// layers 6 i .. 6 i + 5 of shadow_map, in the cube's face order and
// orientation (inc/cubemap.glsl), cleared to SHADOW_FAR. Visibility is
// percentage-closer soft shadows (Fernando 2005): a blocker search, the
// penumbra width from the light's size and the mean blocker distance, and
// a percentage-closer filter of that width. A sample occludes only if the
// surface it saw is nearer to the light than the receiver and lies above
// the receiver's tangent plane: a convex receiver never shadows itself (the
// closed form already clips the light to its horizon), a plane never
// shadows itself, and an unoccluded point gets exactly 1, its closed-form
// value untouched; the blocker search counts only blockers inside the
// receiver's frustum of the light, so a fully lit point gets 1 too. Twins (same names): src/render/shadow.rs.
#include "inc/cubemap.glsl"

const float SHADOW_FAR = 1e30;
// Tolerance, relative to the receiver's distance from the light: 5e-3
// covers f32 rounding and tessellated surfaces' chords below their smooth
// normals.
const float SHADOW_EPS = 5e-3;

// The distance stored for direction d (from the light's centre) and the
// direction through its texel's centre.
float shadow_tap(int base, vec3 d, out vec3 centre_dir) {
    float s;
    float t;
    int face = face_of(d, s, t);
    int size = SHADOW_SIZE;
    int col = clamp(int((s + 1.0) * 0.5 * float(size)), 0, size - 1);
    int row = clamp(int((t + 1.0) * 0.5 * float(size)), 0, size - 1);
    float h = 1.0 / float(size);
    centre_dir = normalize(face_point(face, -1.0 + (2.0 * float(col) + 1.0) * h, -1.0 + (2.0 * float(row) + 1.0) * h));
    return texelFetch(sampler2DArray(shadow_map, gbuf_sampler), ivec3(col, row, base + face), 0).r;
}

// Whether the surface seen at distance `stored` along unit u from the light
// occludes the receiver at q = p - c (distance dr) with normal n: nearer
// than the receiver and above its tangent plane.
bool occludes(float stored, vec3 u, vec3 q, float dr, vec3 n) {
    return stored < dr * (1.0 - SHADOW_EPS) && dot(n, stored * u - q) > SHADOW_EPS * dr;
}

// Whether the blocker at distance `stored` along unit u from the light's
// centre can hide part of the light (edges e1, e2 about its centre; a
// point when both are 0) from the receiver at q = p - c (distance dr): the
// line from the receiver through it meets the light's plane inside the
// light, grown by the blocker's texel (`texel` wide seen from the centre)
// carried to that plane. A blocker outside the receiver's frustum of the
// light shadows other receivers, not this one: only these count in the
// blocker search, so a receiver that sees all of the light keeps V = 1.
bool blocks_light(float stored, vec3 u, vec3 q, float dr, vec3 e1, vec3 e2, float texel) {
    vec3 dir = stored * u - q;
    vec3 g = cross(e1, e2);
    float area = length(g);
    vec3 nl = area > 0.0 ? g / area : -q / dr;
    float denom = dot(nl, dir);
    if (denom == 0.0) {
        return false;
    }
    float t = -dot(nl, q) / denom;
    if (!(t > 0.0)) {
        return false;
    }
    vec3 x = q + t * dir;
    float pad = texel * stored * t;
    if (!(area > 0.0)) {
        return length(x) <= pad;
    }
    float g11 = dot(e1, e1);
    float g12 = dot(e1, e2);
    float g22 = dot(e2, e2);
    float det = g11 * g22 - g12 * g12;
    float r1 = dot(x, e1);
    float r2 = dot(x, e2);
    float a = (g22 * r1 - g12 * r2) / det;
    float b = (g11 * r2 - g12 * r1) / det;
    return abs(a) <= 0.5 + pad / sqrt(g11) && abs(b) <= 0.5 + pad / sqrt(g22);
}

// Visibility in [0, 1] of the light whose centre is c (edges e1, e2: 0
// for a point) from p with normal n; layers from 6 index. The sampling
// grids are turned per pixel by `angle` (interleaved gradient noise),
// which trades the filter's 49 levels of banding for fine noise.
float light_visibility(int index, vec3 c, vec3 e1, vec3 e2, vec3 p, vec3 n, float angle) {
    if (index >= MAX_SHADOW_CASTERS) {
        return 1.0;
    }
    float w = sqrt(length(cross(e1, e2)));
    vec3 q = p - c;
    float dr = length(q);
    if (!(dr > 0.0)) {
        return 1.0;
    }
    vec3 axis = q / dr;
    // Two orthonormal tangents of the ray (the sampling grid's axes).
    vec3 helper = abs(axis.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 tx0 = normalize(cross(helper, axis));
    vec3 ty0 = cross(axis, tx0);
    vec3 tx = cos(angle) * tx0 + sin(angle) * ty0;
    vec3 ty = cross(axis, tx);
    int base = 6 * index;
    float texel = 2.0 / float(SHADOW_SIZE);
    // 1. Blocker search over the light's angular size as seen from p.
    // Blockers at least a third of the way from p to the light cast
    // penumbrae no wider than w / dr; the filter below is capped to the
    // same width, so visibility is continuous where the search stops
    // finding blockers.
    float search = max(w / dr, 1.5 * texel);
    float blockers = 0.0;
    float blocker_sum = 0.0;
    for (int i = -2; i <= 2; i++) {
        for (int j = -2; j <= 2; j++) {
            vec3 d = axis + (float(i) * tx + float(j) * ty) * (0.5 * search);
            vec3 u;
            float stored = shadow_tap(base, d, u);
            if (occludes(stored, u, q, dr, n) && blocks_light(stored, u, q, dr, e1, e2, texel)) {
                blockers += 1.0;
                blocker_sum += stored;
            }
        }
    }
    if (blockers == 0.0) {
        return 1.0;
    }
    // 2. Penumbra: the light's width seen through the mean blocker.
    float db = blocker_sum / blockers;
    float penumbra = clamp(0.5 * w * (dr - db) / (dr * max(db, 1e-6)), 1.5 * texel, search);
    // 3. Percentage-closer filter over it.
    float lit = 0.0;
    for (int i = -3; i <= 3; i++) {
        for (int j = -3; j <= 3; j++) {
            vec3 d = axis + (float(i) * tx + float(j) * ty) * (penumbra / 3.0);
            vec3 u;
            float stored = shadow_tap(base, d, u);
            lit += occludes(stored, u, q, dr, n) ? 0.0 : 1.0;
        }
    }
    return lit / 49.0;
}

// Jimenez's interleaved gradient noise ("Next generation post processing
// in Call of Duty: Advanced Warfare", 2014), as an angle in [0, 2 pi).
float shadow_angle(ivec2 px) {
    return 6.2831853 * fract(52.9829189 * fract(0.06711056 * float(px.x) + 0.00583715 * float(px.y)));
}
