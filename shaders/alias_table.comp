#version 450
// The importance table, pass 4 of 4 (docs/math.md section 12.3.1):
// invocation i is texel i's bucket in closed form from the prefix sums,
// by binary searches, written in the layout env_visibility reads
// (EnvSampler::gpu_data's): vec4(radiance, P), vec4(threshold, alias, 0,
// 0), P = owned / (n ONE). Twins: first_e_above, first_d_reaching,
// alias_entry and sweep_gpu_data in src/env/alias.rs.
#include "generated/layout.glsl"
#include "inc/fixed64.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = B_ALIAS_TABLE_TEXELS) readonly buffer Texels {
    vec4 texels[];
};
layout(std430, set = 0, binding = B_ALIAS_TABLE_SHARES) readonly buffer Shares {
    uvec2 shares[];
};
layout(std430, set = 0, binding = B_ALIAS_TABLE_PREFIX) readonly buffer Prefix {
    uvec4 prefix[];
};
layout(std430, set = 0, binding = B_ALIAS_OUT) buffer Out {
    vec4 table[];
};
layout(push_constant) uniform Push {
    int n;
    int block;
} pc;

// The first texel whose E is over y, or n.
int first_e_above(uvec2 y) {
    int lo = 0;
    int hi = pc.n;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (fixed_less(y, prefix[mid].zw)) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    return lo;
}

// The first texel whose D is at or over y, or n.
int first_d_reaching(uvec2 y) {
    int lo = 0;
    int hi = pc.n;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (fixed_less(prefix[mid].xy, y)) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo;
}

struct AliasEntry {
    uvec2 threshold;
    uint alias;
    uvec2 owned;
};

// Texel i's bucket: it keeps i below threshold (in buckets) and gives alias
// above; owned is the share of the fraction line i owns over all buckets.
AliasEntry alias_entry(int i) {
    uvec2 q = shares[i];
    uvec4 p = prefix[i];
    uvec2 d_total = prefix[pc.n - 1].xy;
    AliasEntry whole = AliasEntry(FIXED_ONE, uint(i), FIXED_ONE);
    if (!fixed_less(FIXED_ONE, q)) {
        // A light texel keeps its share; the heavy texel spending its
        // excess where this one's deficit starts on the D line fills it.
        int j = first_e_above(fixed_sub(p.xy, fixed_sub(FIXED_ONE, q)));
        return j < pc.n ? AliasEntry(q, uint(j), q) : whole;
    }
    // A heavy texel has spent its excess at the end of the light texel
    // that crosses its E; what that one took beyond, the next heavy fills.
    uvec2 start = fixed_sub(p.zw, fixed_sub(q, FIXED_ONE));
    int next = first_e_above(p.zw);
    int k = first_d_reaching(p.zw);
    uvec2 end = k < pc.n ? prefix[k].xy : d_total;
    if (next < pc.n && k < pc.n) {
        return AliasEntry(fixed_sub(FIXED_ONE, fixed_sub(end, p.zw)), uint(next), q);
    }
    // The sweep's end: the bucket whole, and what it filled owned.
    uvec2 filled = fixed_less(start, end) ? fixed_sub(end, start) : uvec2(0u);
    return AliasEntry(whole.threshold, whole.alias, fixed_add(FIXED_ONE, filled));
}

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= pc.n) {
        return;
    }
    AliasEntry e = alias_entry(i);
    float n = float(pc.n);
    table[2 * i] = vec4(texels[i].rgb, fixed_buckets(e.owned) / n);
    table[2 * i + 1] = vec4(fixed_buckets(e.threshold), float(e.alias), 0.0, 0.0);
}
