// One light's contribution to a pixel, the same for every entry point
// (lighting.frag's light loops, probe.frag's one light): one function per
// light kind with one signature (Bevy's pbr_lighting shape). Each adds the
// light's E and S, times its intensity and (with SHADOWS) its visibility,
// to e_area and s_area; ng is the geometric normal (the facet's, oriented
// as n), from which shadow rays start. The entry point declares the
// bindings the shadow includes read (shadow_map, bvh_data).
#include "inc/frame.glsl"
#include "inc/point_light.glsl"
#if SHADOWS == SHADOW_PCSS
#include "inc/shadow.glsl"
#elif SHADOWS == SHADOW_RT
#include "inc/bvh.glsl"
#include "inc/visibility.glsl"
#endif
#include "generated/area_dispatch.glsl"
#include "generated/textured_dispatch.glsl"
#include "generated/env_dispatch.glsl"
#include "generated/env_phong_dispatch.glsl"

#if SHADOWS == SHADOW_RT && DENOISE
// The rectangles' E and S (times intensity) that the ratio estimator
// shadows, with their ratios and without: what the denoiser filters
// (shaders/denoise.frag; docs/math.md section 12.4). Punctual lights' one
// ray is exact and stays out.
// The shininess from which a specular term stays out of the pair: a lobe
// whose half maximum is within 2.1 degrees (cos^s = 1/2 at s = 1000).
const float DENOISE_SHARP_LOBE = 1000.0;
vec3 ratio_e_shadowed = vec3(0.0);
vec3 ratio_s_shadowed = vec3(0.0);
vec3 ratio_e_unshadowed = vec3(0.0);
vec3 ratio_s_unshadowed = vec3(0.0);
// Whether any ray of those terms was blocked: where none was, the pair is
// written equal, bit for bit, however the compiler fuses its products.
bool ratio_blocked = false;
#endif

// Rectangle light `li` of the frame's loops, its 4 vec4s at
// area_lights[o]: (corner, the budgets' forms for it), (edge1, its shadow
// slot and ray seed: its place among the shaded lights, which the loops
// may reorder), edge2, (radiance, textured data base + 1 or 0). An
// untextured light takes AREA_METHOD's scalar kernels; a textured one
// TEXTURED_METHOD's per-channel kernels (docs/math.md section 17), its
// data at the base. choice: the budgets' forms for it (a constant where
// the frame's loop decided them, so that the compiler folds the others
// away; -1: the record's).
void accumulate_area(int o, int li, int choice, vec3 p, vec3 n, vec3 ng, vec3 r, vec4 spec, ivec2 px,
                     inout vec3 e_area, inout vec3 s_area) {
    vec3 corner = area_lights[o].xyz;
    vec3 e1 = area_lights[o + 1].xyz;
    vec3 e2 = area_lights[o + 2].xyz;
    vec4 rad = area_lights[o + 3];
    int slot = int(area_lights[o + 1].w + 0.5);
    vec3 d = cross(e1, e2);
    vec3 intensity = rad.rgb * length(d);
#if HORIZON_EARLY_OUT
    // Every method's E and S vanish when p is behind the light or the
    // light is wholly below p's horizon: skip it before any clipping (a
    // branch, not an early return, which the driver lowers to extra flags).
    vec3 rel = corner - p;
    float top = max(max(dot(n, rel), dot(n, rel + e1)), max(dot(n, rel + e1 + e2), dot(n, rel + e2)));
    // The side test with f32's own error allowed for (eps |rel| |e1 x e2|
    // and more): a point just behind the light goes on to the methods, each
    // of which decides by light_height (its double-float path here, on
    // every pixel, cost lavapipe, which runs a branch no pixel takes).
    if (dot(d, -rel) > -1e-6 * length(d) * length(rel) && top > 0.0) {
#else
    {
#endif
        vec3 e_kernel = vec3(0.0);
        vec3 s_kernel = vec3(0.0);
#if TEXTURED_METHOD != TEXTURED_NONE
        if (rad.w > 0.5) {
            textured_kernels(corner, e1, e2, int(rad.w + 0.5) - 1, p, n, r, spec, e_kernel, s_kernel);
        } else
#endif
        {
            float e_k;
            float s_k;
            area_kernels(corner, e1, e2, p, n, r, spec, choice < 0 ? int(area_lights[o].w + 0.5) : choice, e_k, s_k);
            e_kernel = vec3(e_k);
            s_kernel = vec3(s_k);
        }
        bool lit = max(max(e_kernel.x, e_kernel.y), e_kernel.z) > 0.0
                   || max(max(s_kernel.x, s_kernel.y), s_kernel.z) > 0.0;
#if SHADOWS == SHADOW_PCSS
        if (lit) {
            float vis = light_visibility(slot, corner + 0.5 * (e1 + e2), e1, e2, p, n, shadow_angle(px));
            e_kernel *= vis;
            s_kernel *= vis;
        }
#elif SHADOWS == SHADOW_RT
        if (lit) {
            vec2 vis = area_visibility(corner, e1, e2, p, ng, n, r, spec.w, px, uint(slot));
#if DENOISE
            ratio_e_unshadowed += intensity * e_kernel;
            ratio_s_unshadowed += intensity * s_kernel;
#endif
            e_kernel *= vis.x;
            s_kernel *= vis.y;
#if DENOISE
            ratio_e_shadowed += intensity * e_kernel;
            ratio_s_shadowed += intensity * s_kernel;
            // Only the ratios the pair holds (a sharp lobe's stays out).
            ratio_blocked = ratio_blocked || vis.x != 1.0 || (spec.w < DENOISE_SHARP_LOBE && vis.y != 1.0);
#endif
        }
#endif
        e_area += intensity * e_kernel;
        s_area += intensity * s_kernel;
    }
}

// Punctual light `li` (after the rectangles in the buffer), its 4 vec4s
// at area_lights[o]: (position, kind), (direction, -), (cone scale, cone
// offset, -, -), intensity. Exact with every method.
void accumulate_punctual(int o, int li, vec3 p, vec3 n, vec3 ng, vec3 r, vec4 spec, ivec2 px,
                         inout vec3 e_area, inout vec3 s_area) {
    vec4 head = area_lights[o];
    vec3 intensity = area_lights[o + 3].rgb;
    float e_kernel;
    float s_kernel;
    punctual_kernels(int(head.w + 0.5), head.xyz, area_lights[o + 1].xyz, area_lights[o + 2].xy,
                     p, n, r, spec.w, e_kernel, s_kernel);
#if SHADOWS == SHADOW_PCSS
    if (int(head.w + 0.5) != PUNCTUAL_DIRECTIONAL && (e_kernel > 0.0 || s_kernel > 0.0)) {
        float vis = light_visibility(li, head.xyz, vec3(0.0), vec3(0.0), p, n, shadow_angle(px));
        e_kernel *= vis;
        s_kernel *= vis;
    }
#elif SHADOWS == SHADOW_RT
    // One ray: toward the position, or against a directional light's travel.
    if (e_kernel > 0.0 || s_kernel > 0.0) {
        bool directional = int(head.w + 0.5) == PUNCTUAL_DIRECTIONAL;
        vec3 w = directional ? -area_lights[o + 1].xyz : head.xyz - p;
        float dist = directional ? INFINITE_RAY : length(w);
        if (!segment_visible(p, ng, n, normalize(w), dist)) {
            e_kernel = 0.0;
            s_kernel = 0.0;
        }
    }
#endif
    e_area += intensity * e_kernel;
#if AREA_HAS_LOBE
    s_area += intensity * s_kernel;
#endif
}
