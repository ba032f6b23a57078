// Cube faces, Vulkan/OpenGL order and orientation. Twin: src/env/cubemap.rs
// (FACE_AXES, face_point, face_of). Face texel (col, row) of an M-sized face
// is index (face M + row) M + col of a vec4 array.

void face_axes(int face, out vec3 f, out vec3 u, out vec3 v) {
    if (face == 0) { f = vec3(1, 0, 0);  u = vec3(0, 0, -1); v = vec3(0, -1, 0); }
    else if (face == 1) { f = vec3(-1, 0, 0); u = vec3(0, 0, 1);  v = vec3(0, -1, 0); }
    else if (face == 2) { f = vec3(0, 1, 0);  u = vec3(1, 0, 0);  v = vec3(0, 0, 1); }
    else if (face == 3) { f = vec3(0, -1, 0); u = vec3(1, 0, 0);  v = vec3(0, 0, -1); }
    else if (face == 4) { f = vec3(0, 0, 1);  u = vec3(1, 0, 0);  v = vec3(0, -1, 0); }
    else { f = vec3(0, 0, -1); u = vec3(-1, 0, 0); v = vec3(0, -1, 0); }
}

vec3 face_point(int face, float s, float t) {
    vec3 f;
    vec3 u;
    vec3 v;
    face_axes(face, f, u, v);
    return f + s * u + t * v;
}

// The face d falls on (ties to the lower index) and its face-plane (s, t).
int face_of(vec3 d, out float s, out float t) {
    vec3 a = abs(d);
    int face;
    if (a.x >= a.y && a.x >= a.z) {
        face = d.x >= 0.0 ? 0 : 1;
    } else if (a.y >= a.z) {
        face = d.y >= 0.0 ? 2 : 3;
    } else {
        face = d.z >= 0.0 ? 4 : 5;
    }
    vec3 f;
    vec3 u;
    vec3 v;
    face_axes(face, f, u, v);
    float ma = dot(d, f);
    s = dot(d, u) / ma;
    t = dot(d, v) / ma;
    return face;
}
