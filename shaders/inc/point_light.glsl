// Punctual lights (glTF KHR_lights_punctual; docs/math.md section 8).
// Point: E = I max(0, n.w)/r^2, S = I max(0, R.w)^s / r^2 on n.w >= 0; a
// spot multiplies both by glTF's cone falloff; a directional light gives
// E = I max(0, n.l), S = I max(0, R.l)^s. Twin: src/shading/point_light.rs.
#include "inc/common.glsl"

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

// glTF's smooth cone falloff, clamp(cos(angle) scale + offset, 0, 1)^2,
// with cone = (scale, offset) from spot_cone on the CPU.
float spot_attenuation(vec3 position, vec3 direction, vec2 cone, vec3 p) {
    vec3 d = p - position;
    float len = length(d);
    if (!(len > 0.0)) {
        return 0.0;
    }
    float t = clamp(dot(direction, d / len) * cone.x + cone.y, 0.0, 1.0);
    return t * t;
}

// (E / I, S / I) of one punctual light: kind PUNCTUAL_POINT, _SPOT or
// _DIRECTIONAL; direction: a spot's axis or the directional light's travel.
void punctual_kernels(int kind, vec3 position, vec3 direction, vec2 cone, vec3 p, vec3 n, vec3 r, float s, out float e, out float sk) {
    if (kind == PUNCTUAL_DIRECTIONAL) {
        vec3 l = -direction;
        float nl = dot(n, l);
        if (!(nl >= 0.0)) {
            e = 0.0;
            sk = 0.0;
            return;
        }
        float c = max(dot(r, l), 0.0);
        e = nl;
        sk = s == 0.0 ? 1.0 : pow(c, s);
        return;
    }
    float a = kind == PUNCTUAL_SPOT ? spot_attenuation(position, direction, cone, p) : 1.0;
    e = a * point_light_e(position, p, n);
    sk = a * point_light_s(position, p, n, r, s);
}

// Timing baseline (render --area-method point): a rectangle shaded as a
// point light at its centre, E / I = max(0, nl.(p-c)) max(0, n.(c-p)) / r^4
// with I = L A applied by the caller; the centre's offset compensated as
// in lambert_paper (1/r^4 amplifies its rounding near the light). Twin:
// point_baseline_e in src/shading/point_light.rs.
float point_baseline_e(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n) {
    vec3 to_l = centre_from(corner, e1, e2, p);
    float r2 = dot(to_l, to_l);
    float cos_l = max(light_height(corner, e1, e2, p), 0.0);
    return cos_l * max(dot(n, to_l), 0.0) / (r2 * r2);
}
