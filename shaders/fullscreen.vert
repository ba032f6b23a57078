#version 450
// One triangle that covers the viewport (vertices 0, 1, 2 at clip
// (-1,-1), (3,-1), (-1,3)); no vertex buffer.

void main() {
    vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
