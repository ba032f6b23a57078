//! The textured-light methods' registry rows (see [`super`] for the fields).

use super::*;

const TEX_K: Param = Param {
    symbol: "K",
    meaning: "K",
    min: 1,
    max: 32,
    gpu_max: 16,
    define: "TEX_K",
    decades: false,
    cube_bounded: false,
    default: None,
};
/// The K values `report gpu-error` renders for the textured block and DCT methods.
const TEX_SWEEP: &[usize] = &[1, 2, 4, 8, 16];

/// Methods for textured rectangle lights (docs/math.md section 17): each
/// returns per-channel kernels, the texture's pattern weighted by the
/// light's `E` or `S` kernel. `none` is the GPU frame setting "textured
/// lights off". A GPU form's `call` is `E / I` (vec3) and its `lobe_call`
/// `S / I` in the names of the area methods plus `base`, the light's first
/// vec4 of method data in `env_data`.
pub const TEXTURED_METHODS: &[Entry] = &[
    Entry {
        name: "none",
        param: None,
        cpu: false,
        gpu: Some(GpuForm {
            define: "TEXTURED_NONE",
            include: "",
            data: &[],
            call: "vec3(0.0)",
            lobe_call: None,
        }),
        summary: "no textured area lighting",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-textured-reference",
        param: None,
        cpu: true,
        gpu: None,
        summary: "E exact for the texture: every texel's rectangle by Lambert's formula with the horizon clip, summed (docs/math.md section 17.1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-textured-dct",
        param: Some(TEX_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "TEXTURED_LAMBERT_DCT",
            include: "inc/area_textured.glsl",
            data: &[],
            call: "lambert_textured_dct(corner, e1, e2, base, p, n)",
            lobe_call: None,
        }),
        summary: "the paper's non-constant light at finite distance: the texture's cosine series truncated to K x K, E in closed form over the horizon-clipped light, its constant part exact (docs/math.md section 17.3)",
        report: &[],
        timing: &[4],
        sweep: TEX_SWEEP,
    },
    Entry {
        name: "lambert-textured-blocks",
        param: Some(TEX_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "TEXTURED_LAMBERT_BLOCKS",
            include: "inc/area_textured.glsl",
            data: &[],
            call: "lambert_textured_blocks(corner, e1, e2, base, p, n)",
            lobe_call: None,
        }),
        summary: "E on K x K block means of the texture, each block by Lambert's formula (docs/math.md section 17.2)",
        report: &[],
        timing: &[4],
        sweep: TEX_SWEEP,
    },
    Entry {
        name: "lambert-textured-ltc",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "TEXTURED_LAMBERT_LTC",
            include: "inc/area_textured.glsl",
            data: &[],
            call: "lambert_textured_ltc(corner, e1, e2, base, p, n)",
            lobe_call: None,
        }),
        summary: "what engines ship (Heitz et al. 2016, section 5.3): the untextured exact E times the prefiltered texture at the point's foot on the light (docs/math.md section 17.4)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-textured-reference",
        param: None,
        cpu: true,
        gpu: None,
        summary: "S exact for the texture (integer s): every texel's rectangle by phong-exact, summed; E by lambert-textured-reference (docs/math.md section 17.1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-textured-blocks",
        param: Some(TEX_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "TEXTURED_PHONG_BLOCKS",
            include: "inc/area_textured.glsl",
            data: &[],
            call: "lambert_textured_blocks(corner, e1, e2, base, p, n)",
            lobe_call: Some(
                "phong_textured_blocks(corner, e1, e2, base, p, n, r, int(spec.w + 0.5))",
            ),
        }),
        summary: "S on K x K block means, each block by phong-exact (integer s); E by lambert-textured-blocks:K (docs/math.md section 17.2)",
        report: &[],
        timing: &[4],
        sweep: TEX_SWEEP,
    },
    Entry {
        name: "phong-textured-ltc",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "TEXTURED_PHONG_LTC",
            include: "inc/area_textured.glsl",
            data: &[DATA_LTC],
            call: "lambert_textured_ltc(corner, e1, e2, base, p, n)",
            lobe_call: Some("phong_textured_ltc(corner, e1, e2, base, p, n, r, spec.w)"),
        }),
        summary: "S by phong-ltc times the prefiltered texture fetched after the LTC's transform (Heitz et al. 2016, section 5.3); E by lambert-textured-ltc (docs/math.md section 17.4)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];
