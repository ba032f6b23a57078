//! The shadow modes' registry rows (see [`super`] for the fields).

use super::*;

/// Shadow modes: what scales each light's closed forms, and with
/// ray-traced shadows the map's too, by a visibility in `[0, 1]`
/// (docs/math.md section 12). `render --shadows` and `view --shadows` take
/// the GPU ones by name. A GPU form's `define` is the value of the frame's
/// `SHADOWS` define (`generated/methods.glsl` numbers them in this order,
/// and `lighting.frag` and `inc/accumulate.glsl` branch on it: shadows have
/// no generated dispatch function). `include` is the GLSL file the mode
/// adds (`generated/shadow_includes.glsl` includes each under its value);
/// `call` is documentation only: the visibility a rectangle light's `E`
/// and `S` are multiplied by, as `inc/accumulate.glsl` calls it (punctual
/// lights have their own call there). `cpu`: the mode has f64 twins that the
/// shadowed references run (`closedlight eval` takes no shadows). The ray
/// counts each place runs: `timing`, `report gpu-timings` and the
/// preview's `s` key; `sweep`, `report gpu-error`'s shadowed panel;
/// `report`, that panel in its quick run.
pub const SHADOW_METHODS: &[Entry] = &[
    Entry {
        name: "off",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "SHADOW_OFF",
            include: "",
            data: &[],
            call: "1.0",
            lobe_call: None,
        }),
        summary: "unshadowed: the closed forms alone (docs/math.md section 12)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "pcss",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "SHADOW_PCSS",
            include: "inc/shadow.glsl",
            data: &[],
            call: "light_visibility(li, corner + 0.5 * (e1 + e2), e1, e2, p, n, shadow_angle(px))",
            lobe_call: None,
        }),
        summary: "percentage-closer soft shadows from a distance cube per light, an approximation; the map unshadowed (docs/math.md section 12.1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "rt",
        param: Some(Param {
            symbol: "N",
            meaning: "the ray count per light and pixel",
            min: 1,
            max: 4096,
            gpu_max: 4096,
            define: "",
            decades: false,
            cube_bounded: false,
            default: Some(16),
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "SHADOW_RT",
            include: "inc/visibility.glsl",
            data: &[DATA_ENV_SAMPLER],
            call: "area_visibility(corner, e1, e2, p, ng, n, r, spec.w, px, uint(li))",
            lobe_call: None,
        }),
        summary: "N rays per light and pixel through a BVH of the scene by the ratio estimator, each light's closed form kept, the map's light shadowed too; exact as N grows (docs/math.md sections 12.2, 12.3)",
        report: &[4],
        timing: &[1, 4, 16],
        sweep: &[1, 4, 16, 64, 256],
    },
    Entry {
        name: "exact-shadowed",
        param: None,
        cpu: true,
        gpu: None,
        summary: "the shadowed references' visibility: a jittered 32 x 32 grid of rays per light and 2048 per map term at each point (docs/math.md section 12.2)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];
