// Cosine-weighted Monte Carlo for environment irradiance, E ~= pi/N sum
// L(w_k), L the cubemap texel w_k falls in (CUBE_SIZE per face in
// env_data[0, 6 M^2)), so it is unbiased for env-reference. Twin:
// src/shading/env_reference.rs (mc_env_cosine). The random numbers differ
// from the twin's (PCG hash here, SplitMix64 there): tests compare in
// distribution (pcg_hash and uniform_float are in common.glsl).
#include "inc/common.glsl"
#include "inc/cubemap.glsl"

vec3 sample_nearest(vec3 d) {
    float s;
    float t;
    int face = face_of(d, s, t);
    int m = CUBE_SIZE;
    int col = min(int((s + 1.0) * 0.5 * float(m)), m - 1);
    int row = min(int((t + 1.0) * 0.5 * float(m)), m - 1);
    return env_data[(face * m + row) * m + col].rgb;
}

vec3 mc_env_cosine(vec3 n, uint seed) {
    vec3 a = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 t = normalize(cross(n, a));
    vec3 b = cross(n, t);
    uint state = seed;
    vec3 sum = vec3(0.0);
    for (int k = 0; k < MC_N; k++) {
        float r = sqrt(uniform_float(state));
        float phi = 2.0 * PI * uniform_float(state);
        float x = r * cos(phi);
        float y = r * sin(phi);
        float z = sqrt(max(1.0 - x * x - y * y, 0.0));
        sum += sample_nearest(x * t + y * b + z * n);
    }
    return PI * sum / float(MC_N);
}
