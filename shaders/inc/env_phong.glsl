// Glossy environment light: S_env(n, R, s) = integral L(w) max(0, R.w)^s
// [n.w >= 0] dw, the Phong lobe under the map, at integer s (docs/math.md
// section 14). Each method reads its data from env_data at its slot's
// base, data_base(DATA_LOBE). Twins:
// src/shading/env_phong.rs (env_phong_prefiltered, env_phong_blocks,
// env_phong_sh, env_phong_mc).
#include "inc/common.glsl"
#include "inc/cubemap.glsl"
#include "inc/area_phong.glsl"
#include "inc/monte_carlo.glsl"

int env_phong_base() {
    return data_base(DATA_LOBE);
}

// The cosine of the lobe's reach: max(0, R.w)^s <= tau/(s+1) beyond it
// (s = 0: the hemisphere about R). Twin: lobe_reach_cos.
float lobe_reach_cos(float s, float tau) {
    return s == 0.0 ? 0.0 : pow(tau / (s + 1.0), 1.0 / s);
}

// --- env-phong-prefiltered:R (PREFILTER_SIZE) -----------------------------
// PREFILTER_LEVELS cubes; level j holds (s_j+1)/(2 pi) S at s_j = 2^j, of
// face size min(R, max(8, ceil(16 sqrt(2^j)))). Twin: env_phong_prefiltered.
const int PREFILTER_LEVELS = 15;

int prefilter_level_size(int j) {
    int want = int(ceil(16.0 * sqrt(float(1 << j))));
    return min(PREFILTER_SIZE, max(8, want));
}

vec3 prefilter_level(int j, vec3 d) {
    int o = env_phong_base();
    for (int i = 0; i < j; i++) {
        int m = prefilter_level_size(i);
        o += 6 * m * m;
    }
    vec2 w;
    ivec4 t = cube_bilinear_taps(d, prefilter_level_size(j), w);
    return bilinear_mix(env_data[o + t.x].rgb, env_data[o + t.y].rgb, env_data[o + t.z].rgb, env_data[o + t.w].rgb, w);
}

vec3 env_phong_prefiltered(vec3 r, float s) {
    float t = min(log2(max(s, 1.0)), float(PREFILTER_LEVELS - 1));
    int j0 = int(floor(t));
    int j1 = min(j0 + 1, PREFILTER_LEVELS - 1);
    float f = t - float(j0);
    vec3 v = mix(prefilter_level(j0, r), prefilter_level(j1, r), f);
    return v * (2.0 * PI / (s + 1.0));
}

// --- env-phong-blocks:K (BLOCKS_K) ----------------------------------------
// 6 K^2 blocks, two vec4s each: (radiance, -), (unit centre direction,
// angular radius rho). A block is skipped when its cone lies beyond the
// lobe's reach at tau = 1e-6 or wholly below the horizon; a face is skipped
// first by the same test on its own cone (rho = acos(1/sqrt 3)). Twin:
// env_phong_blocks.
const float METHOD_SKIP = 1e-6;
// A block goes to patch_lobe_polar where the recurrence would subtract
// moments up to POLAR_SWITCH times its result: cos^-s(theta + rho) > 100.
// Twin: use_polar.
const float POLAR_SWITCH = 100.0;

bool use_polar(vec3 centre, float rho, vec3 r, float s) {
    float far = acos(clamp(dot(r, centre), -1.0, 1.0)) + rho;
    return far >= 0.5 * PI || s * -log(cos(far)) > log(POLAR_SWITCH);
}

// 16-point Gauss-Legendre on [-1, 1]: the positive nodes and their weights.
const float GL16_X[8] = float[8](0.095012509837637441, 0.28160355077925892, 0.45801677765722737, 0.61787624440264377,
                                 0.755404408355003, 0.86563120238783176, 0.9445750230732326, 0.98940093499164994);
const float GL16_W[8] = float[8](0.18945061045506864, 0.18260341504492364, 0.16915651939500265, 0.14959598881657671,
                                 0.12462897125553407, 0.095158511682492605, 0.062253523938647456, 0.027152459411754176);

// cos(x)^e for x in [0, pi/2]: exp(e log1p(-2 sin^2(x/2))), accurate
// where cos(x) is near 1 (pow's log there is not, on llvmpipe).
float cos_power(float x, float e) {
    float h = sin(0.5 * x);
    float c = -2.0 * h * h;
    return c <= -1.0 ? 0.0 : exp(e * log1p_(c));
}

// (Planes as separate arguments: with them as an array parameter, naga 30
// and lavapipe gave wrong sums, 95% low at s = 64; found by the twin test.)

// Along azimuth phi about r (w = cos(theta) r + sin(theta) e): narrows
// [lo, hi] to where m.w >= 0; false when nothing of [0, pi/2] is left.
bool clip_theta(vec3 m, vec3 r, vec3 e, inout float lo, inout float hi) {
    float a = dot(m, r);
    float b = dot(m, e);
    if (a >= 0.0 && b >= 0.0) {
        return true;
    }
    if (a < 0.0 && b < 0.0) {
        return false;
    }
    // The driver's atan: nothing cancels here, so its ~1e-6 is enough.
    if (a >= 0.0) {
        hi = min(hi, atan(a, -b));
    } else {
        lo = max(lo, atan(-a, b));
    }
    return true;
}

// The interval [lo, hi] of theta in [0, pi/2] the patch's four edge planes
// m0..m3 and the horizon n keep along e, and cos^e lo - cos^e hi over it.
float polar_along(vec3 m0, vec3 m1, vec3 m2, vec3 m3, vec3 n, vec3 r, vec3 e, float ex) {
    float lo = 0.0;
    float hi = 0.5 * PI;
    bool open_ = clip_theta(m0, r, e, lo, hi) && clip_theta(m1, r, e, lo, hi)
        && clip_theta(m2, r, e, lo, hi) && clip_theta(m3, r, e, lo, hi)
        && clip_theta(n, r, e, lo, hi);
    return open_ && hi > lo ? cos_power(lo, ex) - cos_power(hi, ex) : 0.0;
}

float azimuth(vec3 p, vec3 t, vec3 b) {
    float a = atan(dot(p, b), dot(p, t));
    return a < 0.0 ? a + 2.0 * PI : a;
}

// The lobe integral of the planar patch c[0..3] (either winding) seen from
// the origin, clipped to n.w >= 0: exact along each great semicircle from
// r, 16-point Gauss-Legendre in the azimuth on each arc between the
// azimuths where the clipping plane changes (corners; edges crossing the
// horizon or r's equator; where those two meet). No cancellation at any s
// (docs/math.md section 14.3). Twin: patch_lobe_polar.
float patch_lobe_polar(vec3 c[4], vec3 n, vec3 r, float s) {
    vec3 centre = c[0] + c[1] + c[2] + c[3];
    vec3 m0 = cross(c[0], c[1]);
    vec3 m1 = cross(c[1], c[2]);
    vec3 m2 = cross(c[2], c[3]);
    vec3 m3 = cross(c[3], c[0]);
    m0 = dot(m0, centre) < 0.0 ? -m0 : m0;
    m1 = dot(m1, centre) < 0.0 ? -m1 : m1;
    m2 = dot(m2, centre) < 0.0 ? -m2 : m2;
    m3 = dot(m3, centre) < 0.0 ? -m3 : m3;
    vec3 a = abs(r.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 t = normalize(cross(r, a));
    vec3 b = cross(r, t);
    float brk[14];
    int count = 0;
    for (int k = 0; k < 4; k++) {
        brk[count] = azimuth(c[k], t, b);
        count += 1;
    }
    for (int k = 0; k < 4; k++) {
        vec3 p = c[k];
        vec3 q = c[(k + 1) & 3];
        for (int j = 0; j < 2; j++) {
            vec3 m = j == 0 ? n : r;
            float fp = dot(m, p);
            float fq = dot(m, q);
            if ((fp < 0.0) != (fq < 0.0)) {
                brk[count] = azimuth(p + (q - p) * (fp / (fp - fq)), t, b);
                count += 1;
            }
        }
    }
    vec3 x = cross(n, r);
    if (dot(x, x) > 0.0) {
        brk[count] = azimuth(x, t, b);
        count += 1;
        brk[count] = azimuth(-x, t, b);
        count += 1;
    }
    // Each azimuth's arc runs to the next one round the circle (no sort);
    // a repeated azimuth is counted once.
    float ex = s + 1.0;
    float sum = 0.0;
    for (int i = 0; i < count; i++) {
        float next = 2.0 * PI;
        bool repeated = false;
        for (int j = 0; j < count; j++) {
            float d = brk[j] - brk[i];
            if (j < i && d == 0.0) {
                repeated = true;
            }
            d = d <= 0.0 ? d + 2.0 * PI : d;
            if (j != i && d < 2.0 * PI) {
                next = min(next, d);
            }
        }
        if (repeated) {
            continue;
        }
        float mid = brk[i] + 0.5 * next;
        float half_ = 0.5 * next;
        for (int k = 0; k < 8; k++) {
            float d = half_ * GL16_X[k];
            float pa = mid + d;
            float pb = mid - d;
            sum += GL16_W[k] * half_ * (polar_along(m0, m1, m2, m3, n, r, cos(pa) * t + sin(pa) * b, ex)
                                        + polar_along(m0, m1, m2, m3, n, r, cos(pb) * t + sin(pb) * b, ex));
        }
    }
    return sum / (s + 1.0);
}

bool below_horizon(vec3 n, vec3 a, vec3 b, vec3 c, vec3 d) {
    return dot(n, a) <= 0.0 && dot(n, b) <= 0.0 && dot(n, c) <= 0.0 && dot(n, d) <= 0.0;
}

vec3 env_phong_blocks(vec3 n, vec3 r, float s) {
    float reach = acos(clamp(lobe_reach_cos(s, METHOD_SKIP), -1.0, 1.0));
    int base = env_phong_base();
    float h = 2.0 / float(BLOCKS_K);
    vec3 sum = vec3(0.0);
    for (int face = 0; face < 6; face++) {
        vec3 f;
        vec3 u;
        vec3 v;
        face_axes(face, f, u, v);
        // The face's cone: its axis, out to its corners.
        if (acos(clamp(dot(r, f), -1.0, 1.0)) - 0.9553166181245093 > reach
            || below_horizon(n, f - u - v, f + u - v, f + u + v, f - u + v)) {
            continue;
        }
        // Blocks face the centre when u x v points along -f.
        bool inward = dot(cross(u, v), f) < 0.0;
        for (int row = 0; row < BLOCKS_K; row++) {
            for (int col = 0; col < BLOCKS_K; col++) {
                int b = base + 2 * ((face * BLOCKS_K + row) * BLOCKS_K + col);
                vec4 cone = env_data[b + 1];
                if (acos(clamp(dot(r, cone.xyz), -1.0, 1.0)) - cone.w > reach) {
                    continue;
                }
                vec3 c0 = face_point(face, -1.0 + float(col) * h, -1.0 + float(row) * h);
                vec3 e1 = h * u;
                vec3 e2 = h * v;
                if (below_horizon(n, c0, c0 + e1, c0 + e1 + e2, c0 + e2)) {
                    continue;
                }
                float w;
                if (use_polar(cone.xyz, cone.w, r, s)) {
                    vec3 c[4] = vec3[4](c0, c0 + e1, c0 + e1 + e2, c0 + e2);
                    w = patch_lobe_polar(c, n, r, s);
                } else {
                    // One call site: calls are inlined, and a second copy of
                    // phong_exact cost 0.45 s of lavapipe's JIT per variant.
                    // Without phong_small_light: llvmpipe ends every loop of
                    // an invocation once they have run 65535 iterations
                    // together (Mesa's LP_MAX_TGSI_LOOP_ITERATIONS), and its
                    // 36 to 64 a block over 1536 blocks (K = 16) passed that:
                    // 0 for 1.75e-4 at s = 64 (docs/math.md section 14.3).
                    vec3 ea = inward ? e1 : e2;
                    vec3 eb = inward ? e2 : e1;
                    w = h * h * phong_exact_df(df_vec_sum(c0, vec3(0.0)), ea, eb, n, r, int(s),
                                               light_height(c0, ea, eb, vec3(0.0)), false, false);
                }
                sum += env_data[b].rgb * w;
            }
        }
    }
    return sum;
}

// --- env-phong-sh:L (PHONG_SH_ORDER) ---------------------------------------
// (L+1)^2 RGB coefficients K_lm (sqrt 2 for m != 0) L_lm (index l^2 + l + m),
// times the lobe's zonal factors kappa_l = 2 pi I_l, I_0 = 1/(s+1),
// I_1 = 1/(s+2), I_(l+2) = (s - l)/(s + l + 3) I_l, computed per pixel.
// The basis loop is sh_irradiance's (env_sh.glsl). Twin: env_phong_sh.
vec3 env_phong_sh(vec3 d, float s) {
    float kappa[PHONG_SH_ORDER + 2];
    kappa[0] = 1.0 / (s + 1.0);
    kappa[1] = 1.0 / (s + 2.0);
    for (int l = 2; l <= PHONG_SH_ORDER; l++) {
        kappa[l] = (s - float(l - 2)) / (s + float(l + 1)) * kappa[l - 2];
    }
    int base = env_phong_base();
    vec3 e = vec3(0.0);
    float re = 1.0;
    float im = 0.0;
    float pmm = 1.0;
    for (int m = 0; m <= PHONG_SH_ORDER; m++) {
        float p_prev = 0.0;
        float p = pmm;
        for (int l = m; l <= PHONG_SH_ORDER; l++) {
            if (l > m) {
                float next = (l == m + 1) ? d.z * float(2 * m + 1) * p : (float(2 * l - 1) * d.z * p - float(l + m - 1) * p_prev) / float(l - m);
                p_prev = p;
                p = next;
            }
            int idx = base + l * l + l;
            float k = 2.0 * PI * kappa[l];
            if (m == 0) {
                e += env_data[idx].rgb * (k * p);
            } else {
                e += env_data[idx + m].rgb * (k * p * re) + env_data[idx - m].rgb * (k * p * im);
            }
        }
        float r2 = re * d.x - im * d.y;
        float i2 = re * d.y + im * d.x;
        re = r2;
        im = i2;
        pmm *= float(2 * m + 1);
    }
    return max(e, vec3(0.0));
}

// --- env-phong-mc:N (PHONG_MC_N) -------------------------------------------
// N directions from the normalised lobe about R (cos theta = u^(1/(s+1))),
// each worth 2 pi/(s+1) L(w) [n.w >= 0], L the texel of the CUBE_SIZE cube
// at env_data[base, base + 6 M^2) that w falls in. Twin: env_phong_mc
// (other random numbers: compared in distribution).
vec3 env_phong_mc(vec3 n, vec3 r, float s, uint seed) {
    vec3 a = abs(r.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 t = normalize(cross(r, a));
    vec3 b = cross(r, t);
    uint state = seed;
    int base = env_phong_base();
    int m = CUBE_SIZE;
    vec3 sum = vec3(0.0);
    for (int k = 0; k < PHONG_MC_N; k++) {
        float z = pow(uniform_float(state), 1.0 / (s + 1.0));
        float phi = 2.0 * PI * uniform_float(state);
        float rad = sqrt(max(1.0 - z * z, 0.0));
        vec3 w = rad * cos(phi) * t + rad * sin(phi) * b + z * r;
        if (dot(n, w) < 0.0) {
            continue;
        }
        float fs;
        float ft;
        int face = face_of(w, fs, ft);
        int col = min(int((fs + 1.0) * 0.5 * float(m)), m - 1);
        int row = min(int((ft + 1.0) * 0.5 * float(m)), m - 1);
        sum += env_data[base + (face * m + row) * m + col].rgb;
    }
    return (2.0 * PI / (s + 1.0)) * sum / float(PHONG_MC_N);
}
