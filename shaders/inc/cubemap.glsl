// Cube faces, Vulkan/OpenGL order and orientation. Twin: src/geometry/cube.rs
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

// The index of texel (ci, ri) of face `face` of an m-sized cube, where ci or
// ri may be one texel outside the face: such a tap is the texel of the
// face its extended face-plane direction falls on (seam-crossing bilinear
// lookups). Twin: cube_tap_index in src/geometry/cube.rs.
int cube_tap_index(int face, int ci, int ri, int m) {
    if (ci >= 0 && ci < m && ri >= 0 && ri < m) {
        return (face * m + ri) * m + ci;
    }
    float h = 1.0 / float(m);
    vec3 q = face_point(face, -1.0 + 2.0 * float(ci) * h + h, -1.0 + 2.0 * float(ri) * h + h);
    float s2;
    float t2;
    int f2 = face_of(q, s2, t2);
    int c2 = clamp(int((s2 + 1.0) * 0.5 * float(m)), 0, m - 1);
    int r2 = clamp(int((t2 + 1.0) * 0.5 * float(m)), 0, m - 1);
    return (f2 * m + r2) * m + c2;
}

// Bilinear lookup setup for direction d on an m-sized cube: the four taps'
// indices (c0 r0, c0+1 r0, c0 r0+1, c0+1 r0+1) and the weights (fx, fy).
// Twin: cube_bilinear_taps in src/geometry/cube.rs.
ivec4 cube_bilinear_taps(vec3 d, int m, out vec2 w) {
    float s;
    float t;
    int face = face_of(d, s, t);
    float x = (s + 1.0) * 0.5 * float(m) - 0.5;
    float y = (t + 1.0) * 0.5 * float(m) - 0.5;
    float x0 = floor(x);
    float y0 = floor(y);
    w = vec2(x - x0, y - y0);
    int c0 = int(x0);
    int r0 = int(y0);
    return ivec4(
        cube_tap_index(face, c0, r0, m),
        cube_tap_index(face, c0 + 1, r0, m),
        cube_tap_index(face, c0, r0 + 1, m),
        cube_tap_index(face, c0 + 1, r0 + 1, m));
}

// Twin: bilinear_mix in src/geometry/cube.rs.
vec3 bilinear_mix(vec3 a, vec3 b, vec3 c, vec3 e, vec2 w) {
    return (1.0 - w.y) * ((1.0 - w.x) * a + w.x * b) + w.y * ((1.0 - w.x) * c + w.x * e);
}
