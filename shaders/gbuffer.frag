#version 450
// G-buffer pass, fragment stage: what lighting reads and no more. The unit
// world normal and the facet's geometric normal (oriented as the vertex
// normals, from which shadow rays start), octahedral in R16G16B16A16_SNORM; albedo and ambient occlusion in
// R16G16B16A16_UNORM; specular colour and shininess in R16G16B16A16_SFLOAT
// (shininess exact to 2048, to 1 part in 2048 above); emitted radiance in
// R16G16B16A16_SFLOAT. Position is not stored: lighting reconstructs it
// from the depth buffer (reversed Z, 0 = background). The AOVs and the
// tests read what lighting decoded.
//
// Each draw's material is a record in the B_GBUF_MATERIALS buffer (layout
// in shaders/layout.txt) and five textures, each sampled with its glTF
// sampler at its KHR_texture_transform of UV set 0 (a white 1x1 texture
// where the material has none): base colour and emission are sRGB images
// (the sampler returns linear values), metallic-roughness, normal and
// occlusion maps linear ones. The per-pixel terms are docs/math.md
// section 13.
#include "generated/layout.glsl"

layout(set = 0, binding = B_GBUF_BASE_COLOR) uniform texture2D base_color_texture;
layout(set = 0, binding = B_GBUF_METALLIC_ROUGHNESS) uniform texture2D metallic_roughness_texture;
layout(set = 0, binding = B_GBUF_NORMAL_MAP) uniform texture2D normal_texture;
layout(set = 0, binding = B_GBUF_OCCLUSION) uniform texture2D occlusion_texture;
layout(set = 0, binding = B_GBUF_EMISSIVE) uniform texture2D emissive_texture;
layout(set = 0, binding = B_GBUF_BASE_COLOR_SAMPLER) uniform sampler base_color_sampler;
layout(set = 0, binding = B_GBUF_METALLIC_ROUGHNESS_SAMPLER) uniform sampler metallic_roughness_sampler;
layout(set = 0, binding = B_GBUF_NORMAL_MAP_SAMPLER) uniform sampler normal_sampler;
layout(set = 0, binding = B_GBUF_OCCLUSION_SAMPLER) uniform sampler occlusion_sampler;
layout(set = 0, binding = B_GBUF_EMISSIVE_SAMPLER) uniform sampler emissive_sampler;
layout(std430, set = 0, binding = B_GBUF_MATERIALS) readonly buffer Materials {
    vec4 materials[];
};

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 material;      // x: the first vec4 of this draw's material record (exact in f32)
} draw;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 world_tangent;

// SPECULAR 0: no material of the scene has a specular term, and the pass
// has no specular attachment. EMISSIVE 0: none emits, and the pass has no
// emission attachment. build.rs compiles the eight combinations with
// TEXTURED (below).
#ifndef SPECULAR
#define SPECULAR 1
#endif
#ifndef EMISSIVE
#define EMISSIVE 0
#endif
// TEXTURED 0: no material of the scene has a texture; every term is the
// material record's (the five lookups would each return white).
#ifndef TEXTURED
#define TEXTURED 1
#endif

layout(location = 0) out vec4 out_normal;
layout(location = 1) out vec4 out_albedo;
#if SPECULAR
layout(location = 2) out vec4 out_specular;
#endif
#if EMISSIVE
#if SPECULAR
layout(location = 3) out vec4 out_emission;
#else
layout(location = 2) out vec4 out_emission;
#endif
#endif

#include "inc/octahedral.glsl"

// KHR_texture_transform: the 2x3 matrix's rows applied to (u, v, 1).
vec2 uv_transform(vec4 row0, vec4 row1, vec2 t) {
    vec3 h = vec3(t, 1.0);
    return vec2(dot(row0.xyz, h), dot(row1.xyz, h));
}

// Its linear part, applied to a UV difference (a derivative).
vec2 uv_linear(vec4 row0, vec4 row1, vec2 d) {
    return vec2(dot(row0.xy, d), dot(row1.xy, d));
}

// glTF metallic-roughness to the Phong-like material (docs/math.md
// section 13.1): albedo in rgb of the first result, specular and
// shininess in the second.
void material_from_pbr(vec3 base, float metallic, float roughness, out vec3 albedo, out vec4 spec) {
    metallic = clamp(metallic, 0.0, 1.0);
    float r = clamp(roughness, 0.0, 1.0);
    float alpha = max(r * r, 1e-3);
    albedo = base * (1.0 - metallic);
    spec = vec4(0.04 * (1.0 - metallic) + base * metallic,
                round(clamp(2.0 / (alpha * alpha) - 2.0, 0.0, 10000.0)));
}

// The MikkTSpace pixel-shader convention (docs/math.md section 13.2): the
// interpolated vertex normal and tangent unnormalised, the bitangent
// handedness (n x t), the map's xy scaled.
vec3 perturb_normal(vec3 n, vec3 t, float handedness, vec3 texel, float scale) {
    vec3 m = (2.0 * texel - 1.0) * vec3(scale, scale, 1.0);
    vec3 b = handedness * cross(n, t);
    vec3 v = m.x * t + m.y * b + m.z * n;
    float len = length(v);
    return len > 0.0 ? v / len : normalize(n);
}

void main() {
    // The facet's plane from the derivatives of the interpolated position
    // (exact within a triangle: a quad's helper lanes extrapolate the same
    // plane), taken first, outside any branch.
    vec3 facet = cross(dFdx(world_position), dFdy(world_position));
    int o = int(draw.material.x + 0.5);
    vec4 head = materials[o];
    vec4 spec_in = materials[o + 1];
    vec4 params = materials[o + 2];
    vec4 emission = materials[o + 3];
#if TEXTURED
    // Texture footprints from the derivatives of the interpolated UV, taken
    // first, outside any branch, and carried through each slot's transform
    // by its linear part (textureGrad). Implicit derivatives of the
    // transformed UV (which depends on values read from the material
    // buffer) came out ~200 times too large on llvmpipe in the 2x2 quads
    // along a triangle edge inside a face, where some lanes are helpers:
    // those pixels sampled the coarsest mip level (a dotted line along
    // every quad's diagonal).
    vec2 dx = dFdx(uv);
    vec2 dy = dFdy(uv);
    vec4 r0 = materials[o + 4];
    vec4 r1 = materials[o + 5];
    vec3 base = head.rgb * textureGrad(sampler2D(base_color_texture, base_color_sampler),
                                       uv_transform(r0, r1, uv), uv_linear(r0, r1, dx), uv_linear(r0, r1, dy)).rgb;
    vec3 albedo = base;
    vec4 spec = spec_in;
    if (head.w > 0.5) {
        r0 = materials[o + 6];
        r1 = materials[o + 7];
        vec3 mr = textureGrad(sampler2D(metallic_roughness_texture, metallic_roughness_sampler),
                              uv_transform(r0, r1, uv), uv_linear(r0, r1, dx), uv_linear(r0, r1, dy)).rgb;
        material_from_pbr(base, params.x * mr.b, params.y * mr.g, albedo, spec);
    }
    vec3 n = world_normal;
    if (emission.w > 0.5) {
        r0 = materials[o + 8];
        r1 = materials[o + 9];
        vec3 texel = textureGrad(sampler2D(normal_texture, normal_sampler),
                                 uv_transform(r0, r1, uv), uv_linear(r0, r1, dx), uv_linear(r0, r1, dy)).rgb;
        n = perturb_normal(world_normal, world_tangent.xyz, world_tangent.w, texel, params.z);
    }
    r0 = materials[o + 10];
    r1 = materials[o + 11];
    float occlusion = textureGrad(sampler2D(occlusion_texture, occlusion_sampler),
                                  uv_transform(r0, r1, uv), uv_linear(r0, r1, dx), uv_linear(r0, r1, dy)).r;
    float ao = 1.0 + params.w * (occlusion - 1.0);
#else
    vec3 albedo = head.rgb;
    vec4 spec = spec_in;
    vec3 n = world_normal;
    float ao = 1.0;
#endif
    float facet_len = length(facet);
    vec3 ng = facet_len > 0.0 ? facet / facet_len : normalize(world_normal);
    ng = dot(ng, world_normal) < 0.0 ? -ng : ng;
    out_normal = vec4(oct_encode(normalize(n)), oct_encode(ng));
    out_albedo = vec4(albedo, ao);
#if SPECULAR
    out_specular = spec;
#endif
#if EMISSIVE && TEXTURED
    r0 = materials[o + 12];
    r1 = materials[o + 13];
    out_emission = vec4(emission.rgb * textureGrad(sampler2D(emissive_texture, emissive_sampler),
                                                   uv_transform(r0, r1, uv), uv_linear(r0, r1, dx), uv_linear(r0, r1, dy)).rgb, 1.0);
#elif EMISSIVE
    out_emission = vec4(emission.rgb, 1.0);
#endif
}
