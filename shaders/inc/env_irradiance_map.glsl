// Prefiltered irradiance map (what engines ship): the exact irradiance at
// the texel centres of an IRR_SIZE cube, read bilinearly across face
// seams. Twin: src/env/cubemap.rs (sample_bilinear). env_data[0, 6 R^2).

vec3 irradiance_tap(int face, int ci, int ri) {
    int m = IRR_SIZE;
    int index;
    if (ci >= 0 && ci < m && ri >= 0 && ri < m) {
        index = (face * m + ri) * m + ci;
    } else {
        // The tap's extended face-plane direction, on the face it falls on.
        float h = 1.0 / float(m);
        vec3 q = face_point(face, -1.0 + 2.0 * float(ci) * h + h, -1.0 + 2.0 * float(ri) * h + h);
        float s2;
        float t2;
        int f2 = face_of(q, s2, t2);
        int c2 = clamp(int((s2 + 1.0) * 0.5 * float(m)), 0, m - 1);
        int r2 = clamp(int((t2 + 1.0) * 0.5 * float(m)), 0, m - 1);
        index = (f2 * m + r2) * m + c2;
    }
    return env_data[index].rgb;
}

vec3 sample_bilinear(vec3 d) {
    float s;
    float t;
    int face = face_of(d, s, t);
    float x = (s + 1.0) * 0.5 * float(IRR_SIZE) - 0.5;
    float y = (t + 1.0) * 0.5 * float(IRR_SIZE) - 0.5;
    float x0 = floor(x);
    float y0 = floor(y);
    float fx = x - x0;
    float fy = y - y0;
    int c0 = int(x0);
    int r0 = int(y0);
    vec3 a = irradiance_tap(face, c0, r0);
    vec3 b = irradiance_tap(face, c0 + 1, r0);
    vec3 c = irradiance_tap(face, c0, r0 + 1);
    vec3 e = irradiance_tap(face, c0 + 1, r0 + 1);
    return (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * c + fx * e);
}
