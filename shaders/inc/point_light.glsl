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
