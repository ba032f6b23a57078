#version 450
// Lighting pass: per pixel, every area light and the environment with the
// methods this variant was compiled for (AREA_METHOD, ENV_METHOD,
// ENV_PHONG_METHOD and their parameters are preprocessor defines set by
// the renderer, so a frame runs only the code its scene uses). Reads the
// G-buffer as sampled images; writes linear HDR radiance
//   Lo = emission + albedo/pi (E_area + ao I E_env)
//        + specular ((s+1)/(2 pi) S_area + ao I (s'+1)/(2 pi) S_env)
// (s' = s rounded and clamped to MAX_SHININESS, at which S_env is taken)
// (I: the environment's intensity; ao: the material's ambient occlusion,
// which dims environment light only; docs/math.md sections 13.3 and 14).
// lambert-* methods give E only (no specular term); phong-* give S and take
// E from the matching Lambert method (lambert-exact for phong-exact, the
// paper's model with the same distance for phong-paper-*). The
// environment's diffuse term is ENV_METHOD's E_env(n), its glossy term
// ENV_PHONG_METHOD's S_env(n, R, s). Bindings: shaders/layout.txt,
// set `lighting`; probe.frag is the same shading on chosen inputs.
#include "generated/layout.glsl"
#include "generated/methods.glsl"
#include "inc/frame.glsl"

layout(set = 0, binding = B_GBUF_DEPTH) uniform texture2D gbuf_depth;
layout(set = 0, binding = B_GBUF_NORMAL) uniform texture2D gbuf_normal;
layout(set = 0, binding = B_GBUF_ALBEDO) uniform texture2D gbuf_albedo;
layout(set = 0, binding = B_GBUF_SPECULAR) uniform texture2D gbuf_specular;
layout(set = 0, binding = B_GBUF_SAMPLER) uniform sampler gbuf_sampler;
layout(set = 0, binding = B_GBUF_EMISSION) uniform texture2D gbuf_emission;
layout(std430, set = 0, binding = B_BACKGROUND) readonly buffer BackgroundData {
    vec4 background_data[];
};
layout(set = 0, binding = B_SHADOW_MAP) uniform texture2DArray shadow_map;
// The scene's BVH (inc/bvh.glsl; read with ray-traced shadows only).
layout(std430, set = 0, binding = B_BVH) readonly buffer BvhData {
    vec4 bvh_data[];
};

#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/point_light.glsl"
#include "inc/background.glsl"
// Each shadow mode's include under its SHADOWS value, generated from the
// registry's shadow modes.
#include "generated/shadow_includes.glsl"
#include "inc/tonemap.glsl"
#include "inc/octahedral.glsl"
// One dispatch include per light kind, generated from the method registry
// (src/methods/table.rs): each defines one function that evaluates the
// frame's method; this file composes them and never branches on a method.
#include "generated/area_dispatch.glsl"
#include "generated/textured_dispatch.glsl"
#include "generated/env_dispatch.glsl"
#include "generated/env_phong_dispatch.glsl"
#include "inc/accumulate.glsl"

layout(location = 0) out vec4 out_color;
#if AOV
// What this pass read, decoded (EXR --aov, the tests' oracle): position
// (w = 1 covered, 0 background), normal, albedo and ambient occlusion,
// specular and shininess, emission; the geometric normal's two
// octahedral coordinates in the normal's w and the emission's w.
layout(location = 1) out vec4 out_position;
layout(location = 2) out vec4 out_normal;
layout(location = 3) out vec4 out_albedo;
layout(location = 4) out vec4 out_specular;
layout(location = 5) out vec4 out_emission;
#endif
#if SHADOWS == SHADOW_RT && DENOISE
// The stochastically shadowed terms' radiance with their ratios and
// without (docs/math.md section 12.4), after the AOVs: what
// shaders/denoise.frag filters.
#if AOV
#define RATIO_LOCATION 6
#else
#define RATIO_LOCATION 1
#endif
layout(location = RATIO_LOCATION) out vec4 out_shadowed;
layout(location = RATIO_LOCATION + 1) out vec4 out_unshadowed;
#endif

// The pass's output: linear HDR radiance with alpha (0 marks background),
// or, with FUSED_TONEMAP, display values as the tonemap pass writes them.
void emit(vec3 radiance, float alpha) {
    // Finite always: a model whose value passes f32's range (the paper's
    // Phong model at s = 1e4) saturates instead of writing inf.
    radiance = min(radiance, vec3(SATURATE));
#if FUSED_TONEMAP
    out_color = vec4(display_transform(radiance, frame.env_params.y, int(frame.env_params.z + 0.5)), 1.0);
#else
    out_color = vec4(radiance, alpha);
#endif
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    float depth = texelFetch(sampler2D(gbuf_depth, gbuf_sampler), px, 0).r;
#if AOV
    out_position = vec4(0.0);
    out_normal = vec4(0.0);
    out_albedo = vec4(0.0);
    out_specular = vec4(0.0);
    out_emission = vec4(0.0);
#endif
#if SHADOWS == SHADOW_RT && DENOISE
    out_shadowed = vec4(0.0);
    out_unshadowed = vec4(0.0);
#endif
    if (depth == 0.0) {
        // Background (reversed Z: cleared to 0); alpha 0 marks it for the EXR AOVs.
        emit(background_radiance(px), 0.0);
        return;
    }
    // The position from depth: the pixel centre's point on the depth the
    // rasteriser interpolated, unprojected (docs/math.md section 9).
    vec4 hp = frame.clip_to_camera * vec4(pixel_ndc(px), depth, 1.0);
    vec3 p = frame.camera_position.xyz + hp.xyz / hp.w;
    vec4 normals = texelFetch(sampler2D(gbuf_normal, gbuf_sampler), px, 0);
    vec3 n = oct_decode(normals.xy);
    vec3 ng = oct_decode(normals.zw);
    vec4 albedo_ao = texelFetch(sampler2D(gbuf_albedo, gbuf_sampler), px, 0);
    vec3 albedo = albedo_ao.rgb;
    float ao = albedo_ao.a;
#if EMISSIVE
    vec3 emission = texelFetch(sampler2D(gbuf_emission, gbuf_sampler), px, 0).rgb;
#else
    vec3 emission = vec3(0.0);
#endif
#if SPECULAR
    vec4 spec = texelFetch(sampler2D(gbuf_specular, gbuf_sampler), px, 0);
#else
    vec4 spec = vec4(0.0);
#endif
#if AOV
    out_position = vec4(p, 1.0);
    out_normal = vec4(n, normals.z);
    out_albedo = vec4(albedo, ao);
    out_specular = spec;
    out_emission = vec4(emission, normals.w);
#endif
    vec3 to_eye = view_to_eye(p);
    vec3 r = reflect(-to_eye, n);
    vec3 e_area = vec3(0.0);
    vec3 s_area = vec3(0.0);
#if AREA_METHOD != AREA_NONE || TEXTURED_METHOD != TEXTURED_NONE
    // The counts read once: a storage-buffer load in a loop condition is
    // repeated every iteration (8% of the lighting pass with 16 lights on
    // lavapipe, `report gpu-timings`).
    uint area_count = frame.counts.x;
#if AREA_METHOD == AREA_LAMBERT_AUTO || AREA_METHOD == AREA_PHONG_AUTO
    // An area budget's lights in three loops, as the frame chose their
    // forms (docs/math.md section 15.1): exact at every pixel, E by the
    // paper's model at every pixel (each loop's form a constant, so that
    // no pixel runs code for another: lavapipe runs both sides of every
    // branch, even one the whole draw agrees on), then each as its record
    // says.
    // A loop the frame leaves empty is not compiled (AREA_LOOPS, a bit a
    // loop; the preprocessor has no % or &): lavapipe runs an empty loop's
    // body once, every lane masked off.
    uint exact_end = frame.area_forms.x;
    uint paper_end = exact_end + frame.area_forms.y;
#if AREA_LOOPS == 1 || AREA_LOOPS == 3 || AREA_LOOPS == 5 || AREA_LOOPS == 7
    for (uint li = 0u; li < exact_end; li++) {
        accumulate_area(int(li) * AREA_LIGHT_VEC4S, int(li), AUTO_EXACT, p, n, ng, r, spec, px, e_area, s_area);
    }
#endif
#if AREA_LOOPS == 2 || AREA_LOOPS == 3 || AREA_LOOPS == 6 || AREA_LOOPS == 7
    for (uint li = exact_end; li < paper_end; li++) {
        accumulate_area(int(li) * AREA_LIGHT_VEC4S, int(li), AUTO_PAPER, p, n, ng, r, spec, px, e_area, s_area);
    }
#endif
#if AREA_LOOPS >= 4
    for (uint li = paper_end; li < area_count; li++) {
        accumulate_area(int(li) * AREA_LIGHT_VEC4S, int(li), -1, p, n, ng, r, spec, px, e_area, s_area);
    }
#endif
#else
    for (uint li = 0u; li < area_count; li++) {
        accumulate_area(int(li) * AREA_LIGHT_VEC4S, int(li), 0, p, n, ng, r, spec, px, e_area, s_area);
    }
#endif
#endif
#if POINT_LIGHTS
    uint punctual_count = frame.counts.w;
    for (uint li = 0u; li < punctual_count; li++) {
        int k = int(frame.counts.x + li);
        accumulate_punctual(k * AREA_LIGHT_VEC4S, k, p, n, ng, r, spec, px, e_area, s_area);
    }
#endif
    // A truncated expansion (DCT, SH) can ring below zero where the map is
    // dark; irradiance cannot (docs/math.md section 6).
    vec3 e_env = max(env_irradiance(env_to_map(n), px), vec3(0.0));
#if SHADOWS == SHADOW_RT && DENOISE
    // The environment's terms join the pair only where rays shadow them.
    bool env_rays = frame.shadow_params.w > 0u;
    vec3 e_env_free = env_rays ? e_env : vec3(0.0);
#endif
#if SHADOWS == SHADOW_RT && ENV_METHOD != ENV_NONE
    if (frame.shadow_params.w > 0u) {
        vec3 env_vis = env_visibility(p, ng, n, px);
#if DENOISE
        ratio_blocked = ratio_blocked || any(notEqual(env_vis, vec3(1.0)));
#endif
        e_env *= env_vis;
    }
#endif
    vec3 lo = emission + albedo / PI * (e_area + ao * frame.env_params.x * e_env);
#if SHADOWS == SHADOW_RT && DENOISE
    vec3 e_env_shadowed = env_rays ? e_env : vec3(0.0);
    vec3 ratio_s = albedo / PI * (ratio_e_shadowed + ao * frame.env_params.x * e_env_shadowed);
    vec3 ratio_u = albedo / PI * (ratio_e_unshadowed + ao * frame.env_params.x * e_env_free);
#endif
#if SPECULAR
    lo += spec.rgb * (spec.w + 1.0) / (2.0 * PI) * s_area;
#if SHADOWS == SHADOW_RT && DENOISE
    // A lobe sharper than DENOISE_SHARP_LOBE keeps its own ratio: its rays
    // agree, and a neighbour's would blur the reflected occluder's edge.
    bool filter_lobe = spec.w < DENOISE_SHARP_LOBE;
    if (filter_lobe) {
        ratio_s += spec.rgb * (spec.w + 1.0) / (2.0 * PI) * ratio_s_shadowed;
        ratio_u += spec.rgb * (spec.w + 1.0) / (2.0 * PI) * ratio_s_unshadowed;
    }
#endif
#if ENV_PHONG_METHOD != ENV_PHONG_NONE
    // S_env is taken at the shininess rounded and clamped to MAX_SHININESS,
    // and normalised with the same: the mirror limit stays the map along R.
    float s_env_exponent = clamp(floor(spec.w + 0.5), 0.0, float(MAX_SHININESS));
    vec3 s_env = env_lobe(env_to_map(n), env_to_map(r), spec.w, px);
#if SHADOWS == SHADOW_RT && DENOISE
    vec3 s_env_free = s_env;
#endif
#if SHADOWS == SHADOW_RT
    if (frame.shadow_params.w > 0u && any(greaterThan(s_env, vec3(0.0)))) {
        vec3 lobe_vis = env_lobe_visibility(p, ng, n, r, s_env_exponent, px);
#if DENOISE
        ratio_blocked = ratio_blocked || (filter_lobe && any(notEqual(lobe_vis, vec3(1.0))));
#endif
        s_env *= lobe_vis;
    }
#endif
    vec3 s_env_scale = spec.rgb * (s_env_exponent + 1.0) / (2.0 * PI) * ao * frame.env_params.x;
    lo += s_env_scale * s_env;
#if SHADOWS == SHADOW_RT && DENOISE
    if (env_rays && filter_lobe) {
        ratio_s += s_env_scale * s_env;
        ratio_u += s_env_scale * s_env_free;
    }
#endif
#endif
#endif
#if SHADOWS == SHADOW_RT && DENOISE
    if (!ratio_blocked) {
        ratio_s = ratio_u;
    }
    out_shadowed = vec4(min(ratio_s, vec3(SATURATE)), 1.0);
    out_unshadowed = vec4(min(ratio_u, vec3(SATURATE)), 1.0);
#endif
    emit(lo, 1.0);
}
