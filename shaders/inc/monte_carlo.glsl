// Cosine-weighted Monte Carlo for environment irradiance, E ~= pi/N sum
// L(w_k), L the cubemap texel w_k falls in (CUBE_SIZE per face in
// env_data[0, 6 M^2)), so it is unbiased for env-reference. Twin:
// src/shading/env_reference.rs (mc_env_cosine). The random numbers differ
// from the twin's (PCG hash here, SplitMix64 there): tests compare in
// distribution.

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
