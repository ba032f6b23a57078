#version 450
// G-buffer pass, fragment stage: world position (w = 1 marks a covered
// pixel; the clear value 0 marks background), unit world normal, albedo,
// specular colour and shininess. All RGBA32F, so the lighting pass and the
// AOVs see exactly the values the oracle is recomputed from.

layout(push_constant) uniform Draw {
    mat4 world_to_clip;
    vec4 albedo;
    vec4 specular;
} draw;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;

layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_specular;

void main() {
    out_position = vec4(world_position, 1.0);
    out_normal = vec4(normalize(world_normal), 0.0);
    out_albedo = vec4(draw.albedo.rgb, 1.0);
    out_specular = draw.specular;
}
