// Octahedral unit-vector encoding (Cigolle et al. 2014, "A Survey of
// Efficient Representations for Independent Unit Vectors"): the G-buffer
// normal as two signed 16-bit values. Twin: src/geometry/octahedral.rs
// (oct_encode, oct_decode).

vec2 oct_sign(vec2 v) {
    return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
}

// n unit -> [-1, 1]^2: project onto the octahedron |x| + |y| + |z| = 1,
// fold the lower half over the diagonals.
vec2 oct_encode(vec3 n) {
    vec2 p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
    return n.z >= 0.0 ? p : (1.0 - abs(p.yx)) * oct_sign(p);
}

vec3 oct_decode(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) {
        n.xy = (1.0 - abs(n.yx)) * oct_sign(n.xy);
    }
    return normalize(n);
}
