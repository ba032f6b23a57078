// Isotropic point lights (glTF KHR_lights_punctual): E = I max(0, n.w)/r^2,
// S = I max(0, R.w)^s / r^2 on n.w >= 0. Twin: src/shading/point_light.rs.

float point_light_e(vec3 position, vec3 p, vec3 n) {
    vec3 d = position - p;
    float r2 = dot(d, d);
    if (!(r2 > 0.0)) {
        return 0.0;
    }
    return max(dot(n, d) / sqrt(r2), 0.0) / r2;
}

float point_light_s(vec3 position, vec3 p, vec3 n, vec3 r, float s) {
    vec3 d = position - p;
    float r2 = dot(d, d);
    if (!(r2 > 0.0) || dot(n, d) < 0.0) {
        return 0.0;
    }
    float c = dot(r, d) / sqrt(r2);
    if (c < 0.0) {
        return 0.0;
    }
    float lobe = s == 0.0 ? 1.0 : pow(c, s);
    return lobe / r2;
}

// Timing baseline (render --area-method point): a rectangle shaded as a
// point light at its centre, E / I = max(0, nl.(p-c)) max(0, n.(c-p)) / r^4
// with I = L A applied by the caller. Twin: point_baseline_e in
// src/shading/point_light.rs.
float point_baseline_e(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    vec3 to_l = corner + 0.5 * (e1 + e2) - p;
    float r2 = dot(to_l, to_l);
    float cos_l = max(dot(normalize(cross(e1, e2)), -to_l), 0.0);
    return cos_l * max(dot(n, to_l), 0.0) / (r2 * r2);
}
