// The background of pixels no surface covers: black, a colour, or the
// environment's own cubemap seen along the camera ray (bilinear across face
// seams, scaled by the environment's intensity), so the picture shows the
// light that lights it, in the same orientation. Twin: background_radiance
// in src/render/background.rs.
#include "inc/cubemap.glsl"

// Pixel px's centre in normalised device coordinates (Vulkan: y down).
vec2 pixel_ndc(ivec2 px) {
    return (vec2(px) + 0.5) / vec2(textureSize(sampler2D(gbuf_depth, gbuf_sampler), 0)) * 2.0 - 1.0;
}

// The world-space direction of the camera ray through pixel px: the
// difference of its points on the near (depth 1, reversed Z) and far
// (depth 0) planes, perspective and orthographic alike.
vec3 camera_ray(ivec2 px) {
    vec2 ndc = pixel_ndc(px);
    vec4 near = frame.clip_to_camera * vec4(ndc, 1.0, 1.0);
    vec4 far = frame.clip_to_camera * vec4(ndc, 0.0, 1.0);
    return normalize(far.xyz / far.w - near.xyz / near.w);
}

vec3 background_radiance(ivec2 px) {
    int mode = int(frame.background.w + 0.5);
    if (mode != BACKGROUND_ENVIRONMENT) {
        return frame.background.rgb;
    }
    vec2 w;
    ivec4 i = cube_bilinear_taps(env_to_map(camera_ray(px)), int(frame.cube_sizes.x), w);
    vec3 l = bilinear_mix(background_data[i.x].rgb, background_data[i.y].rgb,
                          background_data[i.z].rgb, background_data[i.w].rgb, w);
    return frame.background.rgb * l;
}
