// The per-frame data every lighting entry point reads (lighting.frag and
// probe.frag): the frame block, the lights (or the probe's inputs) and the
// environment method's data. Bindings: shaders/layout.txt, sets
// `lighting` and `probe`.
// A storage buffer, not a uniform block: lavapipe recompiles a shader
// whose loop bounds or branches read uniform-block values with those values
// inlined (its "inline uniforms"), at every draw, for shaders below its size
// limit, and keeps every copy: the smaller lighting variants (point,
// lambert-*) grew by ~4.7 MB a frame and spent part of each frame in the
// compiler. Storage buffer loads are never inlined.
#include "generated/layout.glsl"
layout(std430, set = 0, binding = B_FRAME) readonly buffer Frame {
    vec4 camera_position; // xyz
    uvec4 counts;         // x: area lights, y: Monte Carlo seed, z: image width, w: point lights
    vec4 env_params;      // x: environment intensity; y, z: exposure scale and TONEMAP_* id (FUSED_TONEMAP); w: 1.0 (opaque_one)
    mat4 clip_to_camera;  // the inverse of the camera's world_to_clip, then minus the camera position
    vec4 background;      // rgb: colour (black, colour) or scale (environment); w: BACKGROUND_* mode
    uvec4 cube_sizes;     // x: face size of the background cube; y: the environment cube's (its sampling table's texel lookup)
    vec4 view_axis;       // xyz: unit direction toward the eye of an orthographic camera; w: 1 orthographic, 0 perspective
    uvec4 data_base;      // the first vec4 in env_data of each frame-data slot the frame laid out (index: DATA_* in generated/methods.glsl, from DATA_SLOTS in src/methods/table.rs)
    uvec4 shadow_params;  // ray-traced shadows: x: samples per light, y: the first triangle's vec4 in bvh_data, z: triangles, w: environment samples
    vec4 env_rotation;    // x, y: cosine and sine of the map's turn about +y (docs/math.md section 5.6); z, w: 0
    uvec4 area_forms;     // x: rectangles an area budget shades exactly at every pixel (first in the buffer); y: those after them by the paper's model; the rest as their records say (docs/math.md section 15.1)
} frame;

// World direction w in the environment map's own frame (turned back by
// the map's turn about +y; right-handed, +z toward +x). Twin: env_to_map
// in src/env/rotation.rs.
vec3 env_to_map(vec3 w) {
    float c = frame.env_rotation.x;
    float s = frame.env_rotation.y;
    return vec3(c * w.x - s * w.z, w.y, s * w.x + c * w.z);
}

// A map-frame direction in the world. Twin: env_to_world in
// src/env/rotation.rs.
vec3 env_to_world(vec3 w) {
    float c = frame.env_rotation.x;
    float s = frame.env_rotation.y;
    return vec3(c * w.x + s * w.z, w.y, -s * w.x + c * w.z);
}

// The unit direction from p toward the eye (V): toward the camera's
// position, or for an orthographic camera along its axis at every point
// (parallel view rays). Twin: Camera::to_eye in src/scene/camera.rs.
vec3 view_to_eye(vec3 p) {
    return frame.view_axis.w > 0.5 ? frame.view_axis.xyz : normalize(frame.camera_position.xyz - p);
}

// The first vec4 in env_data of frame-data slot `slot` (a DATA_* define):
// the frame lays out the slots its methods declare (src/methods/table.rs).
int data_base(int slot) {
    return int(frame.data_base[slot]);
}

// 1.0, read from the frame: a factor no compiler can fold. TwoSum's
// (a + b) - a is rewritten to b by Mesa's NIR (and by other drivers) for
// float operations not marked exact, which naga cannot mark; through this
// factor the pattern is not there to match.
float opaque_one() {
    return frame.env_params.w;
}

// Only the runtime-sized array in each block: naga 30 rejects reading any
// other member of such a block (counts live in Frame).
layout(std430, set = 0, binding = B_AREA_LIGHTS) readonly buffer AreaLights {
    vec4 area_lights[];
};
layout(std430, set = 0, binding = B_ENV_DATA) readonly buffer EnvData {
    vec4 env_data[];
};
