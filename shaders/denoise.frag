#version 450
// The ratio's denoiser (docs/math.md section 12.4): one level of an
// edge-avoiding a-trous filter (Dammertz, Hanika, Keller and Lensch 2010)
// of the pair the lighting pass writes with ray-traced shadows and
// `--denoise`: the radiance of the stochastically shadowed terms with their
// visibility ratios (`shadowed`) and without them (`unshadowed`, the closed
// forms). A level's taps are the B3 spline's 5 x 5, 2^level pixels apart,
// weighted by noise-free guides (the G-buffer's tangent plane and shading
// normal, the pixel's unshadowed closed form), never by the noisy values;
// both images take the same weights. Where every tap with weight is fully lit (shadowed ==
// unshadowed, bit for bit: the estimator keeps such a pixel's closed form)
// or fully shadowed (shadowed == 0), the filtered ratio is exactly 1 or 0.
// The last level (DENOISE_FINAL) writes the frame's image,
//   lit + unshadowed(p) F(shadowed) / F(unshadowed) - shadowed(p),
// lit being the lighting pass's image (the same terms, unfiltered, plus
// everything exact: emission, punctual lights). Bindings: shaders/layout.txt,
// set `denoise`. Twins: src/render/denoise/mod.rs (atrous_tap, guide_weight,
// radiance_weight, denoise_luminance, pixel_footprint, straddles_edge,
// filtered_ratio, ratio_combine, denoise_reference).
#include "generated/layout.glsl"
#include "inc/octahedral.glsl"

#ifndef DENOISE_FINAL
#define DENOISE_FINAL 0
#endif

layout(set = 0, binding = B_DENOISE_SHADOWED) uniform texture2D in_shadowed;
layout(set = 0, binding = B_DENOISE_UNSHADOWED) uniform texture2D in_unshadowed;
layout(set = 0, binding = B_DENOISE_BASE_SHADOWED) uniform texture2D base_shadowed;
layout(set = 0, binding = B_DENOISE_BASE_UNSHADOWED) uniform texture2D base_unshadowed;
layout(set = 0, binding = B_DENOISE_LIT) uniform texture2D lit;
layout(set = 0, binding = B_DENOISE_DEPTH) uniform texture2D gbuf_depth;
layout(set = 0, binding = B_DENOISE_NORMAL) uniform texture2D gbuf_normal;
layout(set = 0, binding = B_DENOISE_SAMPLER) uniform sampler nearest;

layout(push_constant) uniform Push {
    // The frame's clip_to_camera (inc/frame.glsl): positions relative to
    // the camera, which is all the guides compare.
    mat4 clip_to_camera;
    // x: the taps' spacing in pixels (2^level); y: 1 when the image
    // averages jittered samples (silhouette pixels then mix surfaces).
    ivec4 step;
} pc;

layout(location = 0) out vec4 out_first;
#if !DENOISE_FINAL
layout(location = 1) out vec4 out_second;
#endif

// A tangent-plane distance of this many pixel footprints per pixel of
// offset weighs a tap by 1/e.
const float DENOISE_PLANE_SIGMA = 1.0;
// The shading normals' agreement: max(0, n_p . n_q)^32 (1/2 at 12 degrees).
const float DENOISE_NORMAL_POWER = 32.0;

// The unshadowed radiances' agreement: (smaller / larger)^2 of their
// luminances, so that a neighbour n times brighter unshadowed (a highlight
// beside its surround, a textured albedo) weighs on the ratio as 1/n of
// the pixel itself, not n times: its ratio is another lobe's.
float radiance_weight(float lu_p, float lu_q) {
    float hi = max(lu_p, lu_q);
    float r = min(lu_p, lu_q) / hi;
    return hi > 0.0 ? r * r : 1.0;
}

float denoise_luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// The B3 spline's tap k in -2..2: 1/16, 1/4, 3/8, 1/4, 1/16.
float atrous_tap(int k) {
    return k == 0 ? 0.375 : (abs(k) == 1 ? 0.25 : 0.0625);
}

// The guides' weight of tap q for the centre p (camera-relative positions,
// p's geometric normal ng_p, shading normals ns), `dist` pixels apart, one
// pixel's footprint at p being `footprint` wide: q near p's tangent plane
// and facing as p does.
float guide_weight(vec3 pp, vec3 ng_p, vec3 ns_p, float footprint, vec3 pq, vec3 ns_q, float dist) {
    float plane = abs(dot(ng_p, pq - pp)) / (DENOISE_PLANE_SIGMA * footprint * dist);
    float facing = max(dot(ns_p, ns_q), 0.0);
    return exp(-plane) * pow(facing, DENOISE_NORMAL_POWER);
}

// The camera-relative point at `pixel` (pixel units, centres at + 0.5) and
// reversed-Z depth, in an image `size` pixels.
vec3 denoise_position(vec2 pixel, vec2 size, float depth) {
    vec4 hp = pc.clip_to_camera * vec4(pixel / size * 2.0 - 1.0, depth, 1.0);
    return hp.xyz / hp.w;
}

// The world-space width of one pixel at depth `depth` through pixel centre
// `pixel`: the distance to the point one pixel to its right at that depth.
float pixel_footprint(vec2 pixel, vec2 size, float depth) {
    return length(denoise_position(pixel + vec2(1.0, 0.0), size, depth) - denoise_position(pixel, size, depth));
}

// A tangent-plane weight (the plane term of guide_weight alone: a
// silhouette is a step in depth, a curved surface is not) below which a
// neighbour one pixel away is another surface.
const float DENOISE_EDGE = 0.5;

// Whether pixel px's footprint may straddle a silhouette: a neighbour one
// pixel away is background or off its tangent plane. Its
// accumulated samples then mix surfaces whose ratios differ, and no single
// neighbourhood's ratio is right for it: it keeps its own.
bool straddles_edge(ivec2 px, ivec2 isize, vec3 pp, vec3 ng_p, vec3 ns_p, float footprint) {
    vec2 size = vec2(isize);
    for (int j = -1; j <= 1; j++) {
        for (int i = -1; i <= 1; i++) {
            ivec2 q = px + ivec2(i, j);
            if ((i == 0 && j == 0) || any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, isize))) {
                continue;
            }
            float dq = texelFetch(sampler2D(gbuf_depth, nearest), q, 0).r;
            if (dq == 0.0) {
                return true;
            }
            vec3 pq = denoise_position(vec2(q) + 0.5, size, dq);
            if (guide_weight(pp, ng_p, ns_p, footprint, pq, ns_p, length(vec2(i, j))) < DENOISE_EDGE) {
                return true;
            }
        }
    }
    return false;
}

// The frame's image from its unfiltered image `lit`, the pixel's own pair
// (s0, u0) and the filtered pair (fs, fu): the unshadowed closed form times
// the filtered ratio, in place of the pixel's own ratio. Where the filtered
// pair agrees the ratio is 1 and the pixel keeps lit as it is.
float filtered_ratio(float fs, float fu) {
    return fs == fu ? 1.0 : (fu > 0.0 ? fs / fu : 0.0);
}

vec3 ratio_combine(vec3 lit_rgb, vec3 s0, vec3 u0, vec3 fs, vec3 fu) {
    vec3 q = vec3(filtered_ratio(fs.x, fu.x), filtered_ratio(fs.y, fu.y), filtered_ratio(fs.z, fu.z));
    return lit_rgb + (u0 * q - s0);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    ivec2 isize = textureSize(sampler2D(gbuf_depth, nearest), 0);
    vec2 size = vec2(isize);
    float depth = texelFetch(sampler2D(gbuf_depth, nearest), px, 0).r;
#if DENOISE_FINAL
    vec4 lit_px = texelFetch(sampler2D(lit, nearest), px, 0);
    if (depth == 0.0) {
        out_first = lit_px;
        return;
    }
#else
    if (depth == 0.0) {
        out_first = vec4(0.0);
        out_second = vec4(0.0);
        return;
    }
#endif
    vec2 centre = vec2(px) + 0.5;
    vec3 pp = denoise_position(centre, size, depth);
    vec4 normals = texelFetch(sampler2D(gbuf_normal, nearest), px, 0);
    vec3 ns_p = oct_decode(normals.xy);
    vec3 ng_p = oct_decode(normals.zw);
    float footprint = pixel_footprint(centre, size, depth);
#if DENOISE_FINAL
    if (pc.step.y != 0 && straddles_edge(px, isize, pp, ng_p, ns_p, footprint)) {
        out_first = lit_px;
        return;
    }
#endif
    float lu_p = denoise_luminance(texelFetch(sampler2D(base_unshadowed, nearest), px, 0).rgb);
    int step = pc.step.x;
    vec3 sum_s = vec3(0.0);
    vec3 sum_u = vec3(0.0);
    float weights = 0.0;
    for (int j = -2; j <= 2; j++) {
        for (int i = -2; i <= 2; i++) {
            ivec2 q = px + ivec2(i, j) * step;
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, isize))) {
                continue;
            }
            float dq = texelFetch(sampler2D(gbuf_depth, nearest), q, 0).r;
            if (dq == 0.0) {
                continue;
            }
            float w = atrous_tap(i) * atrous_tap(j);
            if (i != 0 || j != 0) {
                vec3 pq = denoise_position(vec2(q) + 0.5, size, dq);
                vec3 ns_q = oct_decode(texelFetch(sampler2D(gbuf_normal, nearest), q, 0).xy);
                float lu_q = denoise_luminance(texelFetch(sampler2D(base_unshadowed, nearest), q, 0).rgb);
                w *= guide_weight(pp, ng_p, ns_p, footprint, pq, ns_q, length(vec2(i, j)) * float(step))
                     * radiance_weight(lu_p, lu_q);
            }
            sum_s += w * texelFetch(sampler2D(in_shadowed, nearest), q, 0).rgb;
            sum_u += w * texelFetch(sampler2D(in_unshadowed, nearest), q, 0).rgb;
            weights += w;
        }
    }
    vec3 fs = sum_s / weights;
    vec3 fu = sum_u / weights;
#if DENOISE_FINAL
    vec3 s0 = texelFetch(sampler2D(base_shadowed, nearest), px, 0).rgb;
    vec3 u0 = texelFetch(sampler2D(base_unshadowed, nearest), px, 0).rgb;
    out_first = vec4(ratio_combine(lit_px.rgb, s0, u0, fs, fu), lit_px.a);
#else
    out_first = vec4(fs, 1.0);
    out_second = vec4(fu, 1.0);
#endif
}
