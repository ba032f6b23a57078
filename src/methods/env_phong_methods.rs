//! The glossy environment methods' registry rows (see [`super`] for the fields).

use super::*;

/// Glossy environment methods: `S_env(n, R, s)`, the Phong lobe under the
/// map (docs/math.md section 14). `none` is the GPU frame setting "no
/// glossy environment light". A GPU form's `call` is `S_env` (vec3) in the
/// names `n`, `r` (mirror direction), `s` (the integer shininess as a
/// float, at most `MAX_SHININESS`) and `px` (the pixel).
pub const ENV_PHONG_METHODS: &[Entry] = &[
    Entry {
        name: "none",
        param: None,
        cpu: false,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_NONE",
            include: "",
            data: &[],
            call: "vec3(0.0)",
            lobe_call: None,
        }),
        summary: "no glossy environment light",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "env-phong-prefiltered",
        param: Some(Param {
            symbol: "R",
            meaning: "prefiltered cube size",
            min: 1,
            max: 256,
            gpu_max: 256,
            define: "PREFILTER_SIZE",
            decades: false,
            cube_bounded: false,
            default: None,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_PREFILTERED",
            include: "inc/env_phong.glsl",
            data: &[DATA_LOBE],
            call: "env_phong_prefiltered(r, s)",
            lobe_call: None,
        }),
        summary: "what engines ship: cubes prefiltered with the lobe at s = 2^j (up to R x R per face), bilinear along R, blended in log s; no horizon clip (docs/math.md section 14.2)",
        report: &[],
        timing: &[32],
        sweep: &[8, 16, 32, 64],
    },
    Entry {
        name: "env-phong-blocks",
        param: Some(Param {
            symbol: "K",
            meaning: "blocks per face side",
            min: 1,
            max: usize::MAX,
            gpu_max: 64,
            define: "BLOCKS_K",
            decades: false,
            cube_bounded: true,
            default: None,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_BLOCKS",
            include: "inc/env_phong.glsl",
            data: &[DATA_LOBE],
            call: "env_phong_blocks(n, r, s)",
            lobe_call: None,
        }),
        summary: "the faces as K x K constant rectangles (block means), each by the exact lobe closed form with both clips; blocks beyond the lobe's reach skipped by a bound (docs/math.md section 14.3)",
        report: &[],
        timing: &[8],
        sweep: &[2, 4, 8, 16],
    },
    Entry {
        name: "env-phong-sh",
        param: Some(Param {
            symbol: "L",
            meaning: "SH order",
            min: 0,
            max: 8,
            gpu_max: 8,
            define: "PHONG_SH_ORDER",
            decades: false,
            cube_bounded: false,
            default: None,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_SH",
            include: "inc/env_phong.glsl",
            data: &[DATA_LOBE],
            call: "env_phong_sh(r, s)",
            lobe_call: None,
        }),
        summary: "spherical harmonics to order L times the lobe's zonal factors (Ramamoorthi and Hanrahan's frequency-space analysis); no horizon clip (docs/math.md section 14.4)",
        report: &[],
        timing: &[8],
        sweep: &[2, 4, 8],
    },
    Entry {
        name: "env-phong-mc",
        param: Some(Param {
            define: "PHONG_MC_N",
            ..N_SAMPLES
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_MC",
            include: "inc/env_phong.glsl",
            data: &[DATA_LOBE],
            call: "env_phong_mc(n, r, s, pcg_hash(uint(px.y) * frame.counts.z + uint(px.x)) ^ frame.counts.y ^ 0x9e3779b9u)",
            lobe_call: None,
        }),
        summary: "lobe-importance Monte Carlo with N samples of the cube's texels (docs/math.md section 14.5)",
        report: &[],
        timing: &[64],
        sweep: &[4, 16, 64, 256, 1024],
    },
    Entry {
        name: "env-phong-reference",
        param: None,
        cpu: true,
        gpu: None,
        summary: "ground truth: every cube texel's lobe integral by the exact closed form with both clips, texels beyond the lobe's reach bounded and skipped (docs/math.md section 14.1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "env-phong-reference-source",
        param: None,
        cpu: true,
        gpu: None,
        summary: "ground truth of the map itself: the lobe over the source equirect's own texels, both clips exact in z, Gauss-Legendre split at the clips' crossings in the azimuth (docs/math.md section 14.1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];
