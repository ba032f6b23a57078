#version 450
// G-buffer pass, vertex stage: world-space vertices (objects are baked to
// world space on the CPU), one view-projection for the camera. The
// projection is Vulkan's (y down, depth 0..1); naga's coordinate flip is off.

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 material;      // x: the first vec4 of this draw's material record (exact in f32)
} draw;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_tangent;   // xyz, w = handedness; 0 without a normal map

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;
layout(location = 2) out vec2 uv;
layout(location = 3) out vec4 world_tangent;

void main() {
    world_position = in_position;
    world_normal = in_normal;
    uv = in_uv;
    world_tangent = in_tangent;
    gl_Position = draw.world_to_clip * vec4(in_position, 1.0);
}
