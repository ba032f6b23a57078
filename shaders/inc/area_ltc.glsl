// phong-ltc (docs/math.md section 16): the lobe integral S by a linearly
// transformed cosine fitted to this project's lobe, S / I =
// N(s, theta) lambert(M^-1 P) / (pi A). Twins: src/shading/ltc.rs
// (phong_ltc, ltc_kernel, ltc_kernel_moved, Table::lookup, ltc_gpu_data). The table is in
// env_data from its slot's base, data_base(DATA_LTC): node (i, j) (s_i, theta_j; i-major)
// at 2 (i LTC_NT + j): (m00, m02, m11, m20), (m22, N, -, -), M^-1's rows
// (m00 0 m02) (0 m11 0) (m20 0 m22) in the frame z = n, x toward R.
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"

const int LTC_NS = 32;
const int LTC_NT = 32;
const float LTC_S_MAX = 10000.0;

// The table's node at s, cos(theta), bilinear in ln(1 + s) and theta
// (s clamped to 0 .. LTC_S_MAX, theta to 0 .. pi/2).
void ltc_lookup(float s, float cos_theta, out vec4 a, out vec4 b) {
    float u = log(1.0 + clamp(s, 0.0, LTC_S_MAX)) / log(1.0 + LTC_S_MAX) * float(LTC_NS - 1);
    float v = acos(clamp(cos_theta, 0.0, 1.0)) / (0.5 * PI) * float(LTC_NT - 1);
    int i0 = min(int(floor(u)), LTC_NS - 2);
    int j0 = min(int(floor(v)), LTC_NT - 2);
    float fu = u - float(i0);
    float fv = v - float(j0);
    int base = data_base(DATA_LTC);
    int k00 = base + 2 * (i0 * LTC_NT + j0);
    int k10 = k00 + 2 * LTC_NT;
    a = mix(mix(env_data[k00], env_data[k00 + 2], fv), mix(env_data[k10], env_data[k10 + 2], fv), fu);
    b = mix(mix(env_data[k00 + 1], env_data[k00 + 3], fv), mix(env_data[k10 + 1], env_data[k10 + 3], fv), fu);
}

// d in the shading frame (t1, t2, n), through M^-1.
vec3 ltc_apply(vec4 a, vec4 b, vec3 t1, vec3 t2, vec3 n, vec3 d) {
    float x = dot(t1, d);
    float y = dot(t2, d);
    float z = dot(n, d);
    return vec3(a.x * x + a.y * z, a.z * y, a.w * x + b.x * z);
}

// The shading frame: z = n, x toward R's tangent part (any tangent when R
// is along n, where the lobe is symmetric about n). Twin: ltc_transform
// in src/shading/ltc.rs.
void ltc_frame(vec3 n, vec3 r, out vec3 t1, out vec3 t2) {
    float cos_t = dot(n, r);
    t1 = r - n * cos_t;
    if (length(t1) < 1e-6) {
        vec3 ax = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
        t1 = ax - n * dot(n, ax);
    }
    t1 = normalize(t1);
    t2 = cross(n, t1);
}

// N lambert(M^-1 P) / (pi A) of a light already through M^-1 (corner c
// relative to the point, edges f1, f2), area0 its area A before it.
float ltc_kernel_moved(vec3 c, vec3 f1, vec3 f2, float area0, vec4 b) {
    float area = length(cross(f1, f2));
    if (!(area > 0.0)) {
        return 0.0;
    }
    float k = lambert_exact_in(c, f1, f2, vec3(0.0), vec3(0.0, 0.0, 1.0), true);
    return b.y * k * area / (PI * area0);
}

// N lambert(M^-1 P) / (pi A) for one node (a, b).
float ltc_kernel(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, vec4 a, vec4 b) {
    vec3 t1;
    vec3 t2;
    ltc_frame(n, r, t1, t2);
    vec3 f1 = ltc_apply(a, b, t1, t2, n, e1);
    vec3 f2 = ltc_apply(a, b, t1, t2, n, e2);
    vec3 c = ltc_apply(a, b, t1, t2, n, corner - p);
    return ltc_kernel_moved(c, f1, f2, length(cross(e1, e2)), b);
}

float phong_ltc(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, float s) {
    vec4 a;
    vec4 b;
    ltc_lookup(s, dot(n, r), a, b);
    return ltc_kernel(corner, e1, e2, p, n, r, a, b);
}
