// Unsigned 64-bit integers as uvec2(low word, high word), for the
// importance table's fixed-point shares (docs/math.md section 12.3.1): 32
// fractional bits, FIXED_ONE a bucket. Exact, so sums in any order agree.
// The twin is Rust's u64 in src/env/alias.rs (to_fixed and fixed_buckets
// by name).

const uvec2 FIXED_ONE = uvec2(0u, 1u);

uvec2 fixed_add(uvec2 a, uvec2 b) {
    uint lo = a.x + b.x;
    return uvec2(lo, a.y + b.y + (lo < a.x ? 1u : 0u));
}

uvec2 fixed_sub(uvec2 a, uvec2 b) {
    return uvec2(a.x - b.x, a.y - b.y - (a.x < b.x ? 1u : 0u));
}

bool fixed_less(uvec2 a, uvec2 b) {
    return a.y < b.y || (a.y == b.y && a.x < b.x);
}

// s (at least 0, under 2^32) in fixed point, the fraction toward zero.
uvec2 to_fixed(float s) {
    s = s > 0.0 ? s : 0.0;
    float whole = floor(s);
    return uvec2(uint((s - whole) * 4294967296.0), uint(whole));
}

// v in buckets, in f32: the whole part plus the fraction times 2^-32.
float fixed_buckets(uvec2 v) {
    return float(v.y) + float(v.x) * 2.3283064365386963e-10;
}

// The bucket a light texel's deficit adds to D (FIXED_ONE - q), or a heavy
// texel's excess to E (q - FIXED_ONE): uvec4(D part, E part).
uvec4 sweep_parts(uvec2 q) {
    if (fixed_less(FIXED_ONE, q)) {
        return uvec4(0u, 0u, fixed_sub(q, FIXED_ONE));
    }
    return uvec4(fixed_sub(FIXED_ONE, q), 0u, 0u);
}

uvec4 fixed_add2(uvec4 a, uvec4 b) {
    return uvec4(fixed_add(a.xy, b.xy), fixed_add(a.zw, b.zw));
}
