#version 450
// Shadow pass, fragment stage (vertex stage: gbuffer.vert): the distance
// from the light's centre (draw.centre.xyz here) to the surface, into one
// face of the light's distance cube (docs/math.md section 12).

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 centre;   // xyz: the light's centre
} draw;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 world_tangent; // unused; declared to match gbuffer.vert

layout(location = 0) out vec4 out_distance;

void main() {
    out_distance = vec4(length(world_position - draw.centre.xyz), 0.0, 0.0, 0.0);
}
