#version 450
// G-buffer pass, vertex stage: world-space vertices (objects are baked to
// world space on the CPU), one view-projection for the camera. The
// projection is Vulkan's (y down, depth 0..1); naga's coordinate flip is off.

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 albedo;        // rgb
    vec4 specular;      // rgb, w = shininess
} draw;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;
layout(location = 2) out vec2 uv;

void main() {
    world_position = in_position;
    world_normal = in_normal;
    uv = in_uv;
    gl_Position = draw.world_to_clip * vec4(in_position, 1.0);
}
