#version 450
// Lighting pass: per pixel, every area light and the environment with the
// methods this variant was compiled for (AREA_METHOD, ENV_METHOD and their
// parameters DCT_K, SH_ORDER, IRR_SIZE, MC_N, CUBE_SIZE are preprocessor
// defines set by the renderer, so a frame runs only the code its scene
// uses). Reads the G-buffer as sampled images; writes linear HDR radiance
//   Lo = albedo/pi (E_area + intensity E_env) + specular (s+1)/(2 pi) S_area.
// lambert-* methods give E only (no specular term); phong-* give S and take
// E from the matching Lambert method (lambert-exact for phong-exact, the
// paper's model with the same distance for phong-paper-*). Environment
// light is diffuse only (the paper's scope).
#include "generated/layout.glsl"

layout(set = 0, binding = B_FRAME) uniform Frame {
    vec4 camera_position; // xyz
    uvec4 counts;         // x: area lights, y: Monte Carlo seed, z: image width, w: point lights
    vec4 env_params;      // x: environment intensity
} frame;

layout(set = 0, binding = B_GBUF_POSITION) uniform texture2D gbuf_position;
layout(set = 0, binding = B_GBUF_NORMAL) uniform texture2D gbuf_normal;
layout(set = 0, binding = B_GBUF_ALBEDO) uniform texture2D gbuf_albedo;
layout(set = 0, binding = B_GBUF_SPECULAR) uniform texture2D gbuf_specular;
layout(set = 0, binding = B_GBUF_SAMPLER) uniform sampler gbuf_sampler;

// Only the runtime-sized array in each block: naga 30 rejects reading any
// other member of such a block (counts live in Frame).
layout(std430, set = 0, binding = B_AREA_LIGHTS) readonly buffer AreaLights {
    vec4 area_lights[];
};
layout(std430, set = 0, binding = B_ENV_DATA) readonly buffer EnvData {
    vec4 env_data[];
};

#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/area_lambert.glsl"
#include "inc/area_phong.glsl"
#include "inc/env_dct.glsl"
#include "inc/env_sh.glsl"
#include "inc/env_irradiance_map.glsl"
#include "inc/monte_carlo.glsl"
#include "inc/point_light.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 pos = texelFetch(sampler2D(gbuf_position, gbuf_sampler), px, 0);
    if (pos.w == 0.0) {
        out_color = vec4(0.0);
        return;
    }
    vec3 p = pos.xyz;
    vec3 n = texelFetch(sampler2D(gbuf_normal, gbuf_sampler), px, 0).xyz;
    vec3 albedo = texelFetch(sampler2D(gbuf_albedo, gbuf_sampler), px, 0).rgb;
    vec4 spec = texelFetch(sampler2D(gbuf_specular, gbuf_sampler), px, 0);
    vec3 to_eye = normalize(frame.camera_position.xyz - p);
    vec3 r = reflect(-to_eye, n);
    vec3 e_area = vec3(0.0);
    vec3 s_area = vec3(0.0);
#if AREA_METHOD != AREA_NONE
    for (uint li = 0u; li < frame.counts.x; li++) {
        int o = int(li) * AREA_LIGHT_VEC4S;
        vec3 corner = area_lights[o].xyz;
        vec3 e1 = area_lights[o + 1].xyz;
        vec3 e2 = area_lights[o + 2].xyz;
        vec3 intensity = area_lights[o + 3].rgb * length(cross(e1, e2));
#if AREA_METHOD == AREA_POINT
        // Timing baseline: a point light at the centre with I = L A.
        vec3 to_l = corner + 0.5 * (e1 + e2) - p;
        float r2 = dot(to_l, to_l);
        float cos_l = max(dot(normalize(cross(e1, e2)), -to_l), 0.0);
        e_area += intensity * (cos_l * max(dot(n, to_l), 0.0) / (r2 * r2));
#elif AREA_METHOD == AREA_LAMBERT_EXACT || AREA_METHOD == AREA_PHONG_EXACT
        e_area += intensity * lambert_exact(corner, e1, e2, p, n);
#elif AREA_METHOD == AREA_LAMBERT_PAPER_CENTRE || AREA_METHOD == AREA_PHONG_PAPER_STABLE_CENTRE || AREA_METHOD == AREA_PHONG_PAPER_TRINOMIAL_CENTRE
        e_area += intensity * lambert_paper(corner, e1, e2, p, n, false);
#else
        e_area += intensity * lambert_paper(corner, e1, e2, p, n, true);
#endif
#if AREA_METHOD == AREA_PHONG_EXACT
        s_area += intensity * phong_exact(corner, e1, e2, p, n, r, int(spec.w + 0.5));
#elif AREA_METHOD == AREA_PHONG_PAPER_STABLE_CENTRE
        s_area += intensity * phong_paper_stable(corner, e1, e2, p, n, r, spec.w, false);
#elif AREA_METHOD == AREA_PHONG_PAPER_STABLE_MEAN
        s_area += intensity * phong_paper_stable(corner, e1, e2, p, n, r, spec.w, true);
#elif AREA_METHOD == AREA_PHONG_PAPER_TRINOMIAL_CENTRE
        s_area += intensity * phong_paper_trinomial(corner, e1, e2, p, n, r, int(spec.w + 0.5), false);
#elif AREA_METHOD == AREA_PHONG_PAPER_TRINOMIAL_MEAN
        s_area += intensity * phong_paper_trinomial(corner, e1, e2, p, n, r, int(spec.w + 0.5), true);
#endif
    }
#endif
#if POINT_LIGHTS
    // Point lights (after the rectangles in the buffer: position, -, -,
    // intensity) are exact with every method.
    for (uint li = 0u; li < frame.counts.w; li++) {
        int o = int(frame.counts.x + li) * AREA_LIGHT_VEC4S;
        vec3 position = area_lights[o].xyz;
        vec3 intensity = area_lights[o + 3].rgb;
        e_area += intensity * point_light_e(position, p, n);
#if AREA_METHOD == AREA_PHONG_EXACT || AREA_METHOD == AREA_PHONG_PAPER_STABLE_CENTRE || AREA_METHOD == AREA_PHONG_PAPER_STABLE_MEAN || AREA_METHOD == AREA_PHONG_PAPER_TRINOMIAL_CENTRE || AREA_METHOD == AREA_PHONG_PAPER_TRINOMIAL_MEAN
        s_area += intensity * point_light_s(position, p, n, r, spec.w);
#endif
    }
#endif
    vec3 e_env = vec3(0.0);
#if ENV_METHOD == ENV_DCT
    e_env = env_dct(n);
#elif ENV_METHOD == ENV_DCT_PAPER_CENTRE
    e_env = env_dct_paper(n, 1.0);
#elif ENV_METHOD == ENV_DCT_PAPER_MEAN
    e_env = env_dct_paper(n, 5.0 / 3.0);
#elif ENV_METHOD == ENV_SH
    e_env = sh_irradiance(n);
#elif ENV_METHOD == ENV_IRRADIANCE_MAP
    e_env = sample_bilinear(n);
#elif ENV_METHOD == ENV_MC
    e_env = mc_env_cosine(n, pcg_hash(uint(px.y) * frame.counts.z + uint(px.x)) ^ frame.counts.y);
#endif
    vec3 lo = albedo / PI * (e_area + frame.env_params.x * e_env) + spec.rgb * (spec.w + 1.0) / (2.0 * PI) * s_area;
    out_color = vec4(lo, 1.0);
}
