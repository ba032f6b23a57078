#version 450
// Lighting pass: per pixel, every area light and the environment with the
// methods this variant was compiled for (AREA_METHOD, ENV_METHOD and their
// parameters DCT_K, SH_ORDER, IRR_SIZE, MC_N, CUBE_SIZE are preprocessor
// defines set by the renderer, so a frame runs only the code its scene
// uses). Reads the G-buffer as sampled images; writes linear HDR radiance
//   Lo = emission + albedo/pi (E_area + ao intensity E_env) + specular (s+1)/(2 pi) S_area
// (ao: the material's ambient occlusion, which dims environment light only;
// docs/math.md section 13.3).
// lambert-* methods give E only (no specular term); phong-* give S and take
// E from the matching Lambert method (lambert-exact for phong-exact, the
// paper's model with the same distance for phong-paper-*). Environment
// light is diffuse only (the paper's scope).
#include "generated/layout.glsl"
#include "generated/methods.glsl"

// A storage buffer, not a uniform block: lavapipe recompiles a shader
// whose loop bounds or branches read uniform-block values with those values
// inlined (its "inline uniforms"), at every draw, for shaders below its size
// limit, and keeps every copy: the smaller lighting variants (point,
// lambert-*) grew by ~4.7 MB a frame and spent part of each frame in the
// compiler. Storage buffer loads are never inlined.
layout(std430, set = 0, binding = B_FRAME) readonly buffer Frame {
    vec4 camera_position; // xyz
    uvec4 counts;         // x: area lights, y: Monte Carlo seed, z: image width, w: point lights
    vec4 env_params;      // x: environment intensity; y, z: exposure scale and TONEMAP_* id (FUSED_TONEMAP)
    mat4 clip_to_camera;  // the inverse of the camera's world_to_clip, then minus the camera position
    vec4 background;      // rgb: colour (black, colour) or scale (environment); w: BACKGROUND_* mode
    uvec4 background_size; // x: face size of the background cube
} frame;

layout(set = 0, binding = B_GBUF_DEPTH) uniform texture2D gbuf_depth;
layout(set = 0, binding = B_GBUF_NORMAL) uniform texture2D gbuf_normal;
layout(set = 0, binding = B_GBUF_ALBEDO) uniform texture2D gbuf_albedo;
layout(set = 0, binding = B_GBUF_SPECULAR) uniform texture2D gbuf_specular;
layout(set = 0, binding = B_GBUF_SAMPLER) uniform sampler gbuf_sampler;
layout(set = 0, binding = B_GBUF_EMISSION) uniform texture2D gbuf_emission;

// Only the runtime-sized array in each block: naga 30 rejects reading any
// other member of such a block (counts live in Frame).
layout(std430, set = 0, binding = B_AREA_LIGHTS) readonly buffer AreaLights {
    vec4 area_lights[];
};
layout(std430, set = 0, binding = B_ENV_DATA) readonly buffer EnvData {
    vec4 env_data[];
};
layout(std430, set = 0, binding = B_BACKGROUND) readonly buffer BackgroundData {
    vec4 background_data[];
};
layout(set = 0, binding = B_SHADOW_MAP) uniform texture2DArray shadow_map;

#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/point_light.glsl"
#include "inc/background.glsl"
#include "inc/shadow.glsl"
#include "inc/tonemap.glsl"
#include "inc/octahedral.glsl"
// One dispatch include per light kind, generated from the method registry
// (src/methods/table.rs): each defines one function that evaluates the
// frame's method; this file composes them and never branches on a method.
#include "generated/area_dispatch.glsl"
#include "generated/env_dispatch.glsl"

layout(location = 0) out vec4 out_color;
#if AOV
// What this pass read, decoded (EXR --aov, the tests' oracle): position
// (w = 1 covered, 0 background), normal, albedo and ambient occlusion,
// specular and shininess, emission.
layout(location = 1) out vec4 out_position;
layout(location = 2) out vec4 out_normal;
layout(location = 3) out vec4 out_albedo;
layout(location = 4) out vec4 out_specular;
layout(location = 5) out vec4 out_emission;
#endif
#ifndef EMISSIVE
#define EMISSIVE 0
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
#if PROBE
    // closedlight eval --gpu (src/render/probe.rs): no G-buffer; each
    // pixel reads its own inputs from the B_AREA_LIGHTS buffer,
    // PROBE_VEC4S vec4s a pixel: (p, kind), (n, shininess), (r, 1 for S),
    // then a rectangle's corner, edge1, edge2 and radiance, which the light
    // loop below reads as the frame's would read its one light. It writes
    // E or S of the rectangle, or the environment's irradiance, before any
    // material factor, intensity or display transform.
    int record = (px.y * int(frame.counts.z) + px.x) * PROBE_VEC4S;
    vec4 head = area_lights[record];
    vec4 nw = area_lights[record + 1];
    vec4 rw = area_lights[record + 2];
    int kind = int(head.w + 0.5);
    vec3 p = head.xyz;
    vec3 n = nw.xyz;
    vec3 r = rw.xyz;
    vec4 spec = vec4(0.0, 0.0, 0.0, nw.w);
    uint area_count = kind == PROBE_RECT ? 1u : 0u;
#else
    float depth = texelFetch(sampler2D(gbuf_depth, gbuf_sampler), px, 0).r;
#if AOV
    out_position = vec4(0.0);
    out_normal = vec4(0.0);
    out_albedo = vec4(0.0);
    out_specular = vec4(0.0);
    out_emission = vec4(0.0);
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
    vec3 n = oct_decode(texelFetch(sampler2D(gbuf_normal, gbuf_sampler), px, 0).xy);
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
    out_normal = vec4(n, 0.0);
    out_albedo = vec4(albedo, ao);
    out_specular = spec;
    out_emission = vec4(emission, 1.0);
#endif
    vec3 to_eye = normalize(frame.camera_position.xyz - p);
    vec3 r = reflect(-to_eye, n);
    uint area_count = frame.counts.x;
#endif
    vec3 e_area = vec3(0.0);
    vec3 s_area = vec3(0.0);
#if AREA_METHOD != AREA_NONE
    for (uint li = 0u; li < area_count; li++) {
#if PROBE
        int o = record + 3;
#else
        int o = int(li) * AREA_LIGHT_VEC4S;
#endif
        vec3 corner = area_lights[o].xyz;
        vec3 e1 = area_lights[o + 1].xyz;
        vec3 e2 = area_lights[o + 2].xyz;
        vec3 intensity = area_lights[o + 3].rgb * length(cross(e1, e2));
#if HORIZON_EARLY_OUT
        // Every method's E and S vanish when p is behind the light or the
        // light is wholly below p's horizon: skip it before any clipping.
        vec3 rel = corner - p;
        float top = max(max(dot(n, rel), dot(n, rel + e1)), max(dot(n, rel + e1 + e2), dot(n, rel + e2)));
        if (!(dot(cross(e1, e2), -rel) > 0.0) || !(top > 0.0)) {
            continue;
        }
#endif
        float e_kernel;
        float s_kernel;
        area_kernels(corner, e1, e2, p, n, r, spec, e_kernel, s_kernel);
#if SHADOWS
        if (e_kernel > 0.0 || s_kernel > 0.0) {
            float vis = light_visibility(int(li), corner + 0.5 * (e1 + e2), sqrt(length(cross(e1, e2))), p, n, shadow_angle(px));
            e_kernel *= vis;
            s_kernel *= vis;
        }
#endif
        e_area += intensity * e_kernel;
        s_area += intensity * s_kernel;
    }
#endif
#if POINT_LIGHTS
    // Punctual lights (after the rectangles in the buffer) are exact with
    // every method.
    for (uint li = 0u; li < frame.counts.w; li++) {
        int o = int(frame.counts.x + li) * AREA_LIGHT_VEC4S;
        vec4 head = area_lights[o];
        vec3 intensity = area_lights[o + 3].rgb;
        float e_kernel;
        float s_kernel;
        punctual_kernels(int(head.w + 0.5), head.xyz, area_lights[o + 1].xyz, area_lights[o + 2].xy,
                         p, n, r, spec.w, e_kernel, s_kernel);
#if SHADOWS
        if (int(head.w + 0.5) != PUNCTUAL_DIRECTIONAL && (e_kernel > 0.0 || s_kernel > 0.0)) {
            float vis = light_visibility(int(frame.counts.x + li), head.xyz, 0.0, p, n, shadow_angle(px));
            e_kernel *= vis;
            s_kernel *= vis;
        }
#endif
        e_area += intensity * e_kernel;
#if AREA_HAS_LOBE
        s_area += intensity * s_kernel;
#endif
    }
#endif
    // A truncated expansion (DCT, SH) can ring below zero where the map is
    // dark; irradiance cannot (docs/math.md section 6).
    vec3 e_env = max(env_irradiance(n, px), vec3(0.0));
#if PROBE
    vec3 value = kind == PROBE_ENV ? e_env : (rw.w > 0.5 ? s_area : e_area);
    out_color = vec4(min(value, vec3(SATURATE)), 1.0);
#else
    vec3 lo = emission + albedo / PI * (e_area + ao * frame.env_params.x * e_env);
#if SPECULAR
    lo += spec.rgb * (spec.w + 1.0) / (2.0 * PI) * s_area;
#endif
    emit(lo, 1.0);
#endif
}
