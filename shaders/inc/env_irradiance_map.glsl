// Prefiltered irradiance map (what engines ship): the exact irradiance at
// the texel centres of an IRR_SIZE cube, read bilinearly across face
// seams (docs/math.md section 6). Twin: sample_bilinear in
// src/geometry/cube.rs. env_data[0, 6 R^2).
#include "inc/cubemap.glsl"

vec3 sample_bilinear(vec3 d) {
    vec2 w;
    ivec4 i = cube_bilinear_taps(d, IRR_SIZE, w);
    return bilinear_mix(env_data[i.x].rgb, env_data[i.y].rgb, env_data[i.z].rgb, env_data[i.w].rgb, w);
}
