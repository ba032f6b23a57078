// Display transforms: linear HDR radiance (Rec. 709 primaries) to display
// values in [0, 1], then the sRGB transfer function. Rust twins of the same
// names: src/render/tonemap.rs. Operators are selected by TONEMAP_* ids
// (shaders/layout.txt).

// Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral/README.md, the
// specification): colours below the compression start pass through less a
// small offset f (the F90 = 0.04 black-level fold), highlights compress
// toward 1 and desaturate toward the compressed peak.
vec3 tonemap_pbr_neutral(vec3 c) {
    const float f90 = 0.04;
    const float ks = 0.8 - f90;
    const float kd = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float f = x <= 2.0 * f90 ? x - x * x / (4.0 * f90) : f90;
    c -= f;
    float p = max(c.r, max(c.g, c.b));
    if (p <= ks) {
        return c;
    }
    float pn = 1.0 - (1.0 - ks) * (1.0 - ks) / (p + 1.0 - 2.0 * ks);
    float g = 1.0 / (kd * (p - pn) + 1.0);
    return c * (pn / p) * g + vec3(pn) * (1.0 - g);
}

// ACES filmic curve, Narkowicz's fit of the ACES RRT + sRGB ODT luminance
// response ("ACES Filmic Tone Mapping Curve", 2016), per channel.
vec3 tonemap_aces_fit(vec3 c) {
    return clamp(c * (2.51 * c + 0.03) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
}

// Reinhard et al. 2002, equation 3, per channel: c / (1 + c).
vec3 tonemap_reinhard(vec3 c) {
    return c / (1.0 + c);
}

// sRGB transfer function (IEC 61966-2-1) of a value in [0, 1].
float srgb_encode(float c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

// exposure: the linear scale 2^EV; op: a TONEMAP_* id.
vec3 display_transform(vec3 c, float exposure, int op) {
    c = max(c * exposure, vec3(0.0));
    if (op == TONEMAP_PBR_NEUTRAL) {
        c = tonemap_pbr_neutral(c);
    } else if (op == TONEMAP_ACES_FIT) {
        c = tonemap_aces_fit(c);
    } else if (op == TONEMAP_REINHARD) {
        c = tonemap_reinhard(c);
    }
    c = clamp(c, 0.0, 1.0);
    return vec3(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b));
}
