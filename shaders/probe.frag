#version 450
// The lighting shader on inputs of the caller's choosing (`closedlight
// eval --gpu`, `report gpu-stiff`; src/render/probe.rs): no G-buffer, no
// shadows, no background. Each pixel reads its own inputs from the
// B_AREA_LIGHTS buffer, PROBE_VEC4S vec4s a pixel: (p, kind), (n,
// shininess), (r, 1 for S), then a rectangle's corner, edge1, edge2 and
// radiance (w: a textured probe's data base plus one), which
// accumulate_area reads as lighting.frag's loop reads a frame's light. It writes E or S of the rectangle, the environment's
// irradiance, or the glossy environment's S_env(n, r, shininess), before
// any material factor, intensity or display transform.
// The same includes and dispatch as lighting.frag, compiled in the same
// method variants. Bindings: shaders/layout.txt, set `probe`.
#include "generated/layout.glsl"
#include "generated/methods.glsl"
// Unshadowed whatever the variant says: the probe measures the shading.
#undef SHADOWS
#define SHADOWS 0
#include "inc/frame.glsl"

#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/point_light.glsl"
#include "generated/area_dispatch.glsl"
#include "generated/textured_dispatch.glsl"
#include "generated/env_dispatch.glsl"
#include "generated/env_phong_dispatch.glsl"
#include "inc/accumulate.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    int record = (px.y * int(frame.counts.z) + px.x) * PROBE_VEC4S;
    vec4 head = area_lights[record];
    vec4 nw = area_lights[record + 1];
    vec4 rw = area_lights[record + 2];
    int kind = int(head.w + 0.5);
    vec3 p = head.xyz;
    vec3 n = nw.xyz;
    vec3 r = rw.xyz;
    vec4 spec = vec4(0.0, 0.0, 0.0, nw.w);
    vec3 e_area = vec3(0.0);
    vec3 s_area = vec3(0.0);
#if AREA_METHOD != AREA_NONE || TEXTURED_METHOD != TEXTURED_NONE
    if (kind == PROBE_RECT) {
        accumulate_area(record + 3, 0, -1, p, n, n, r, spec, px, e_area, s_area);
    }
#endif
    // A truncated expansion (DCT, SH) can ring below zero where the map is
    // dark; irradiance cannot (docs/math.md section 6).
    vec3 e_env = max(env_irradiance(n, px), vec3(0.0));
    vec3 value = kind == PROBE_ENV ? e_env : (rw.w > 0.5 ? s_area : e_area);
    if (kind == PROBE_LOBE) {
        value = env_lobe(n, r, nw.w, px);
    }
    out_color = vec4(min(value, vec3(SATURATE)), 1.0);
}
