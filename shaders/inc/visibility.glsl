// Ray-traced visibility by the ratio estimator (docs/math.md section 12.2;
// Heitz, Hill and McGuire, "Combining analytic direct illumination and
// stochastic shadows", I3D 2018): a light's closed-form E and S are kept
// and scaled by sum V f / sum f over N samples of the light, f the
// unshadowed integrand of each, V each sample's shadow ray through the
// BVH (bvh.glsl). A pixel whose rays all reach the light keeps its closed
// form bit for bit (the ratio is then 1 without a division); one whose
// weighted rays are all blocked gets exactly 0. Samples are a rank-1
// lattice (the R2 sequence) turned per pixel and light by a hashed
// Cranley-Patterson shift. The environment's light is shadowed the same
// way, its directions drawn by the map's importance (E_env) or from the
// lobe (S_env). Twins: src/reference/visibility.rs (r2_point, r3_point,
// sample_shift, segment_visible, area_visibility, env_visibility,
// env_lobe_visibility, channel_ratios, add_sample, lattice_coord,
// alias_draw).
#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/bvh.glsl"

// i times a generator in 32-bit fixed point (wrapping: exactly mod 1), as
// a float in [0, 1) to 2^-24: float(i) * g loses the fraction's low bits
// as i grows (2e-4 at i = 4096).
float lattice_coord(int i, uint g) {
    return float((uint(i) * g) >> 8) * (1.0 / 16777216.0);
}

// Point i of the R2 sequence (Roberts 2018: the plastic number's powers,
// 1/g and 1/g^2 as 32-bit fractions), shifted by `shift` on the torus.
vec2 r2_point(int i, vec2 shift) {
    return fract(shift + vec2(lattice_coord(i, 3242174889u), lattice_coord(i, 2447445414u)));
}

// The shift of pixel px for light (or environment) `key` in frame `seed`.
vec2 sample_shift(ivec2 px, uint key, uint seed) {
    uint h = pcg_hash(uint(px.y) * frame.counts.z + uint(px.x) ^ pcg_hash(key ^ seed * 0x9e3779b9u));
    uint h2 = pcg_hash(h);
    return vec2(float(h >> 8), float(h2 >> 8)) * (1.0 / 16777216.0);
}

// How far past offset_ray's a ray's origin is lifted off its surface, per
// unit of distance to the eye: a position reconstructed from depth can lie
// behind its surface by more than f32 rounding (llvmpipe, on pixels whose
// centres fall on an edge two triangles share: 8.4e-5 of the distance, a
// line of fully shadowed pixels; docs/math.md section 12.2), and a ray
// from behind a surface is blocked by that surface. Twin: DEPTH_SLACK in
// src/reference/visibility.rs.
const float DEPTH_SLACK = 2e-4;

// The length of a ray to infinity (an environment direction).
const float INFINITE_RAY = 1e30;

// Whether the segment from p (geometric normal ng, shading normal ns)
// along unit d for `dist` reaches its end: its origin is p offset off the
// surface on d's side of ng (offset_ray, then, off the surface's front,
// DEPTH_SLACK times the distance to the eye), aimed from there at the end
// of a finite segment,
// and it stops 1e-4 short of the light. A
// direction above the shading horizon but below the facet (d.ng < 0 <
// d.ns, near a smooth-shaded terminator) first crosses the receiver's own
// solid: its exit (the nearest hit, facing away from d) does not block,
// since the smooth surface the shading normal stands for lies above it;
// anything entered before it does.
bool segment_visible(vec3 p, vec3 ng, vec3 ns, vec3 d, float dist) {
    float side = dot(d, ng);
    vec3 lift = side >= 0.0 ? ng : -ng;
    // The slack only off the surface: a ray into the receiver's own solid
    // (below) would be pushed deeper, through a thin one.
    float slack = side >= 0.0 ? DEPTH_SLACK * length(p - frame.camera_position.xyz) : 0.0;
    vec3 o = offset_ray(p, lift) + lift * slack;
    float tmax = dist;
    if (dist < INFINITE_RAY) {
        // Aimed again from the lifted origin: the lift moved parallel, its
        // end would pass the light by as much (through a surface it is
        // flush with).
        vec3 w = p + dist * d - o;
        tmax = length(w);
        d = w / tmax;
        tmax *= 1.0 - 1e-4;
    }
    vec3 hn;
    if (side < 0.0 && dot(d, ns) > 0.0) {
        float t = bvh_trace(o, d, tmax, true, hn);
        if (t < 0.0) {
            return true;
        }
        if (dot(hn, d) <= 0.0) {
            return false;
        }
        o = offset_ray(o + t * d, hn);
        tmax -= t;
    }
    return bvh_trace(o, d, tmax, false, hn) < 0.0;
}

// max(0, x)^s with 0^0 = 1 (the lobe at s = 0 is the hemisphere).
float lobe_power(float x, float s) {
    return s == 0.0 ? 1.0 : (x > 0.0 ? pow(x, s) : 0.0);
}

// The visibility ratios of rectangle light `key` (corner, edges e1, e2,
// emitting toward +e1 x e2) for E (vis.x, f = n.w cos_l / r^2) and for S
// (vis.y, f = max(0, R.w)^s cos_l / r^2 above the horizon; E's ratio where
// no sample falls in the lobe), from frame.shadow_params.x samples.
vec2 area_visibility(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 ng, vec3 ns, vec3 r, float s,
                     ivec2 px, uint key) {
    vec3 nl = normalize(cross(e1, e2));
    vec2 shift = sample_shift(px, key, frame.counts.y);
    int count = int(frame.shadow_params.x);
    vec2 lit = vec2(0.0);
    vec2 total = vec2(0.0);
    bool blocked = false;
    for (int i = 0; i < count; i++) {
        vec2 uv = r2_point(i, shift);
        vec3 w = corner + uv.x * e1 + uv.y * e2 - p;
        float dist = length(w);
        vec3 d = w / dist;
        float cl = -dot(nl, d);
        float cn = dot(ns, d);
        if (!(cl > 0.0 && cn > 0.0)) {
            continue;
        }
        float g = cl / (dist * dist);
        vec2 f = vec2(cn * g, lobe_power(dot(r, d), s) * g);
        total += f;
        if (segment_visible(p, ng, ns, d, dist)) {
            lit += f;
        } else {
            blocked = true;
        }
    }
    if (!blocked) {
        return vec2(1.0);
    }
    float ve = total.x > 0.0 ? lit.x / total.x : 1.0;
    return vec2(ve, total.y > 0.0 ? lit.y / total.y : ve);
}

// The sample-shift keys of the environment's rays (lights use their index).
const uint ENV_SHADOW_KEY = 0x51ed5u;
const uint ENV_LOBE_SHADOW_KEY = 0x10be5u;

// Point i of the R3 sequence (the 3D analogue of R2), shifted by `shift`.
vec3 r3_point(int i, vec3 shift) {
    return fract(shift + vec3(lattice_coord(i, 3518319155u), lattice_coord(i, 2882110345u),
                              lattice_coord(i, 2360945575u)));
}

// The alias table's keep-or-alias draw for sample i of the pixel whose
// index hashes to `pixel` (pcg_hash, taken once per pixel): a hashed
// uniform of its own. The lattice's x picks the bucket; its fraction
// within the bucket is not an independent uniform (a lattice's digits are
// correlated with its other coordinates, and f32 keeps few of them), and
// deciding by it drew texels with the wrong probabilities (a bias that
// grew with N).
float alias_draw(uint pixel, int i) {
    uint state = pixel ^ pcg_hash(uint(i) ^ frame.counts.y * 0x9e3779b9u);
    return uniform_float(state);
}

// Sample weight f into the sums: always into the total, into `lit` if
// its ray reached the light.
void add_sample(vec3 f, bool reached, inout vec3 lit, inout vec3 total, inout bool blocked) {
    total += f;
    if (reached) {
        lit += f;
    } else {
        blocked = true;
    }
}

// Per channel sum V f / sum f: 1 where no ray was blocked (no division)
// or no sample carried weight.
vec3 channel_ratios(vec3 lit, vec3 total, bool blocked) {
    if (!blocked) {
        return vec3(1.0);
    }
    return vec3(total.x > 0.0 ? lit.x / total.x : 1.0,
                total.y > 0.0 ? lit.y / total.y : 1.0,
                total.z > 0.0 ? lit.z / total.z : 1.0);
}

// The environment's shadow-sampling table (src/env/importance.rs): per
// texel (radiance, P_t), (alias threshold, alias), from env_data at
// its slot's base, data_base(DATA_ENV_SAMPLER); the cube's face size in
// frame.cube_sizes.y.
int env_sampler_base() {
    return data_base(DATA_ENV_SAMPLER);
}

// The visibility ratios of the environment's light per channel, for E_env
// (f = L max(0, n.w) / pdf, w drawn by the map's importance: texel by the
// alias table, a point uniform in its face-plane square) from
// frame.shadow_params.w directions; each ray runs to infinity. The
// directions are drawn in the map's frame (env_to_map) and traced in the
// world's.
vec3 env_visibility(vec3 p, vec3 ng, vec3 n, ivec2 px) {
    vec3 n_map = env_to_map(n);
    int base = env_sampler_base();
    int m = int(frame.cube_sizes.y);
    int texels = 6 * m * m;
    float h = 2.0 / float(m);
    vec3 shift = vec3(sample_shift(px, ENV_SHADOW_KEY, frame.counts.y),
                      sample_shift(px, ENV_SHADOW_KEY + 1u, frame.counts.y).x);
    int count = int(frame.shadow_params.w);
    uint pixel = pcg_hash(uint(px.y) * frame.counts.z + uint(px.x));
    vec3 lit = vec3(0.0);
    vec3 total = vec3(0.0);
    bool blocked = false;
    for (int i = 0; i < count; i++) {
        vec3 u = r3_point(i, shift);
        float x = u.x * float(texels);
        int k = min(int(x), texels - 1);
        vec4 bucket = env_data[base + 2 * k + 1];
        int t = alias_draw(pixel, i) < bucket.x ? k : int(bucket.y);
        vec4 texel = env_data[base + 2 * t];
        int face = t / (m * m);
        int rc = t - face * m * m;
        int row = rc / m;
        int col = rc - row * m;
        vec3 q = face_point(face, -1.0 + (float(col) + u.y) * h, -1.0 + (float(row) + u.z) * h);
        float len = length(q);
        vec3 d = q / len;
        float c = dot(n_map, d);
        if (!(c > 0.0)) {
            continue;
        }
        vec3 f = texel.rgb * (c * h * h / (texel.w * len * len * len));
        add_sample(f, segment_visible(p, ng, n, env_to_world(d), INFINITE_RAY), lit, total, blocked);
    }
    return channel_ratios(lit, total, blocked);
}

// The same for S_env: directions drawn from the lobe max(0, R.w)^s about
// R (cos theta = u^(1/(s+1))), so f = L(w) [n.w > 0] (the lobe over its
// density is constant), L the texel w falls in (in the map's frame).
vec3 env_lobe_visibility(vec3 p, vec3 ng, vec3 n, vec3 r, float s, ivec2 px) {
    int base = env_sampler_base();
    int m = int(frame.cube_sizes.y);
    // The lobe's frame is built in the map's frame, so that turning the
    // map and the scene together turns the samples with them.
    vec3 n_map = env_to_map(n);
    vec3 r_map = env_to_map(r);
    vec3 a = abs(r_map.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 tx = normalize(cross(r_map, a));
    vec3 ty = cross(r_map, tx);
    vec2 shift = sample_shift(px, ENV_LOBE_SHADOW_KEY, frame.counts.y);
    int count = int(frame.shadow_params.w);
    vec3 lit = vec3(0.0);
    vec3 total = vec3(0.0);
    bool blocked = false;
    for (int i = 0; i < count; i++) {
        vec2 u = r2_point(i, shift);
        float z = pow(max(u.x, 1e-30), 1.0 / (s + 1.0));
        float sr = sqrt(max(1.0 - z * z, 0.0));
        float phi = 2.0 * PI * u.y;
        vec3 d = normalize(sr * cos(phi) * tx + sr * sin(phi) * ty + z * r_map);
        if (!(dot(n_map, d) > 0.0)) {
            continue;
        }
        float fs;
        float ft;
        int face = face_of(d, fs, ft);
        int col = clamp(int((fs + 1.0) * 0.5 * float(m)), 0, m - 1);
        int row = clamp(int((ft + 1.0) * 0.5 * float(m)), 0, m - 1);
        vec3 f = env_data[base + 2 * ((face * m + row) * m + col)].rgb;
        add_sample(f, segment_visible(p, ng, n, env_to_world(d), INFINITE_RAY), lit, total, blocked);
    }
    return channel_ratios(lit, total, blocked);
}
