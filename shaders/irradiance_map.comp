#version 450
// The irradiance cube, by direct sum (docs/math.md section 5.7):
// invocation i is texel i of an r-sized cube, its irradiance at the texel
// centre's direction d, sum_t L_t max(0, d.m_t) over the source texels,
// m_t a texel's exact vector moment (the integral of w over it). That is
// exact for a texel wholly above d's horizon and below the clipped
// integral for the few the horizon cuts. A dispatch adds the source
// texels t0..t1 to what the dispatches before wrote: lavapipe ends an
// invocation's loops after 65535 iterations. Twins:
// src/env/irradiance_direct.rs (same names).
#include "generated/layout.glsl"
#include "inc/cubemap.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_IRRADIANCE_TEXELS) readonly buffer Texels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_IRRADIANCE_OUT) buffer Out {
    vec4 irradiance[];
};
layout(push_constant) uniform Push {
    int r;
    int t0;
    int t1;
    int pad;
} pc;

vec3 irradiance_texel(vec3 d, int t0, int t1) {
    vec3 e = vec3(0.0);
    for (int t = t0; t < t1; t++) {
        e += texels[2 * t + 1].rgb * max(0.0, dot(d, texels[2 * t].xyz));
    }
    return e;
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    int r = pc.r;
    if (i >= 6 * r * r) {
        return;
    }
    int face = i / (r * r);
    int rest = i % (r * r);
    float h = 1.0 / float(r);
    vec3 d = normalize(face_point(face, -1.0 + 2.0 * float(rest % r) * h + h, -1.0 + 2.0 * float(rest / r) * h + h));
    vec3 before = pc.t0 == 0 ? vec3(0.0) : irradiance[i].rgb;
    irradiance[i] = vec4(before + irradiance_texel(d, pc.t0, pc.t1), 0.0);
}
