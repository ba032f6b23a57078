//! The method registry: every area-light and environment method, declared
//! once. This file is plain data with no dependencies, so that `build.rs`
//! includes it too: the shader ids, the GLSL dispatch includes and the list
//! of variants validated at build time are generated from it, and the CLI
//! parsing, `--help`, `eval`, the frame variants and the reports read it.
//!
//! A GPU form names the GLSL includes that implement the method and the
//! expression that evaluates it, in the names the generated dispatch
//! functions give their arguments: `corner, e1, e2` (the rectangle), `p`,
//! `n`, `r` (mirror direction), `spec` (`spec.w`: shininess) for area
//! methods; `n` and `px` (the pixel) for environment methods.

/// A method's one integer parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Param {
    /// How `--help` writes it: `K` in `env-dct:K`.
    pub symbol: &'static str,
    /// What it is, for error messages ("SH order").
    pub meaning: &'static str,
    pub min: usize,
    /// Largest value on the CPU (`usize::MAX`: bounded elsewhere, e.g. `K <= M`).
    pub max: usize,
    /// Largest value the shader accepts.
    pub gpu_max: usize,
    /// The preprocessor define the shader reads it from.
    pub define: &'static str,
    /// The value `P` is written `1e-P` (an error budget in decades).
    pub decades: bool,
    /// The value may not exceed the cube's face size `M` (DCT truncation).
    pub cube_bounded: bool,
}

/// How a method runs in the lighting shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuForm {
    /// The method's id define (`ENV_DCT`); ids are positions in the table.
    pub define: &'static str,
    /// GLSL includes, in order (each spliced once).
    pub includes: &'static [&'static str],
    /// Area: the irradiance kernel `E / I`; environment: `E(n)` (vec3).
    pub call: &'static str,
    /// Area only: the lobe kernel `S / I`, for methods with a specular term.
    pub lobe_call: Option<&'static str>,
}

impl GpuForm {
    /// A method with no GLSL of its own: the frame replaces it, per map,
    /// by the method it chooses (`env-auto`) before it picks a variant, so
    /// no shader ever dispatches on its id.
    pub const fn chosen(define: &'static str) -> GpuForm {
        GpuForm {
            define,
            includes: &[],
            call: "",
            lobe_call: None,
        }
    }

    /// Whether this is [`GpuForm::chosen`]'s form.
    pub fn is_chosen(&self) -> bool {
        self.call.is_empty()
    }
}

/// One method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The name users type (`env-dct`; with a parameter, `env-dct:4`).
    pub name: &'static str,
    pub param: Option<Param>,
    /// Whether `closedlight eval` evaluates it (its f64 twin in `src/shading`).
    pub cpu: bool,
    pub gpu: Option<GpuForm>,
    /// One line: what it computes, and where its mathematics is written
    /// down (a section of docs/math.md).
    pub summary: &'static str,
    /// Parameters `report env-error` tabulates (environment methods).
    pub report: &'static [usize],
    /// Parameters `report gpu-timings` renders (environment methods); also
    /// what `report gpu-error --quick` renders.
    pub timing: &'static [usize],
    /// Parameters `report gpu-error` renders (environment methods): the
    /// error-against-GPU-time sweep.
    pub sweep: &'static [usize],
}

const N_SAMPLES: Param = Param {
    symbol: "N",
    meaning: "the sample count",
    min: 1,
    max: usize::MAX,
    gpu_max: 65536,
    define: "MC_N",
    decades: false,
    cube_bounded: false,
};
const DCT_K: Param = Param {
    symbol: "K",
    meaning: "K",
    min: 1,
    max: usize::MAX,
    gpu_max: 16,
    define: "DCT_K",
    decades: false,
    cube_bounded: true,
};

/// An area method's error budget `EPS = 1e-P`, `P` in 1 ..= 6.
const AREA_EPS: Param = Param {
    symbol: "EPS",
    meaning: "the error budget EPS",
    min: 1,
    max: 6,
    gpu_max: 6,
    define: "AREA_EPS",
    decades: true,
    cube_bounded: false,
};

const LAMBERT_INC: &[&str] = &["inc/area_lambert.glsl"];
const AUTO_INC: &[&str] = &[
    "inc/area_lambert.glsl",
    "inc/area_phong.glsl",
    "inc/area_auto.glsl",
];
const PHONG_INC: &[&str] = &["inc/area_lambert.glsl", "inc/area_phong.glsl"];
const LTC_INC: &[&str] = &["inc/area_lambert.glsl", "inc/area_ltc.glsl"];
/// The K values `report gpu-error` renders for every DCT method.
const DCT_SWEEP: &[usize] = &[1, 2, 3, 4, 6, 8, 12, 16];
const DCT_INC: &[&str] = &["inc/env_dct.glsl"];
const ENV_PHONG_INC: &[&str] = &["inc/monte_carlo.glsl", "inc/env_phong.glsl"];
const ENV_PHONG_BLOCKS_INC: &[&str] = &[
    "inc/area_lambert.glsl",
    "inc/area_phong.glsl",
    "inc/monte_carlo.glsl",
    "inc/env_phong.glsl",
];

/// Area-light methods. `none` and `point` are GPU-only frame settings (no
/// area lighting; each light as a point light at its centre, the timing
/// baseline); the rest are `closedlight eval` methods too.
pub const AREA_METHODS: &[Entry] = &[
    Entry {
        name: "none",
        param: None,
        cpu: false,
        gpu: Some(GpuForm {
            define: "AREA_NONE",
            includes: &[],
            call: "0.0",
            lobe_call: None,
        }),
        summary: "no area lighting",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-exact",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_LAMBERT_EXACT",
            includes: LAMBERT_INC,
            call: "lambert_exact(corner, e1, e2, p, n)",
            lobe_call: None,
        }),
        summary: "irradiance E by Lambert's polygon formula on the horizon-clipped light (docs/math.md section 2)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-paper-centre",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_LAMBERT_PAPER_CENTRE",
            includes: LAMBERT_INC,
            call: "lambert_paper(corner, e1, e2, p, n, false)",
            lobe_call: None,
        }),
        summary: "the paper's constant-distance E, d = distance to the light's centre (docs/math.md section 1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-paper-mean",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_LAMBERT_PAPER_MEAN",
            includes: LAMBERT_INC,
            call: "lambert_paper(corner, e1, e2, p, n, true)",
            lobe_call: None,
        }),
        summary: "the paper's constant-distance E, d^2 = mean squared distance over the light (docs/math.md section 1)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-exact",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_EXACT",
            includes: PHONG_INC,
            call: "lambert_exact(corner, e1, e2, p, n)",
            lobe_call: Some("phong_exact(corner, e1, e2, p, n, r, int(spec.w + 0.5))"),
        }),
        summary: "lobe integral S by Arvo's irradiance-tensor recurrence, integer s (docs/math.md section 4)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-ltc",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_LTC",
            includes: LTC_INC,
            call: "lambert_exact(corner, e1, e2, p, n)",
            lobe_call: Some("phong_ltc(corner, e1, e2, p, n, r, spec.w)"),
        }),
        summary: "lobe integral S by a linearly transformed cosine fitted to this lobe (Heitz et al. 2016; table assets/ltc/phong_ltc.txt, closedlight fit-ltc), what engines ship; E by lambert-exact (docs/math.md section 16)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-paper-trinomial-centre",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_PAPER_TRINOMIAL_CENTRE",
            includes: PHONG_INC,
            call: "lambert_paper(corner, e1, e2, p, n, false)",
            lobe_call: Some(
                "phong_paper_trinomial(corner, e1, e2, p, n, r, int(spec.w + 0.5), false)",
            ),
        }),
        summary: "the paper's S by its trinomial expansion as written, integer s <= 1000, centre distance (docs/math.md section 3)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-paper-trinomial-mean",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_PAPER_TRINOMIAL_MEAN",
            includes: PHONG_INC,
            call: "lambert_paper(corner, e1, e2, p, n, true)",
            lobe_call: Some(
                "phong_paper_trinomial(corner, e1, e2, p, n, r, int(spec.w + 0.5), true)",
            ),
        }),
        summary: "the paper's S by its trinomial expansion as written, integer s <= 1000, mean distance (docs/math.md section 3)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-paper-stable-centre",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_PAPER_STABLE_CENTRE",
            includes: PHONG_INC,
            call: "lambert_paper(corner, e1, e2, p, n, false)",
            lobe_call: Some("phong_paper_stable(corner, e1, e2, p, n, r, spec.w, false)"),
        }),
        summary: "the paper's constant-distance S evaluated without cancellation, real s, centre distance (docs/math.md section 3)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "phong-paper-stable-mean",
        param: None,
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_PAPER_STABLE_MEAN",
            includes: PHONG_INC,
            call: "lambert_paper(corner, e1, e2, p, n, true)",
            lobe_call: Some("phong_paper_stable(corner, e1, e2, p, n, r, spec.w, true)"),
        }),
        summary: "the paper's constant-distance S evaluated without cancellation, real s, mean distance (docs/math.md section 3)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "lambert-auto",
        param: Some(AREA_EPS),
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_LAMBERT_AUTO",
            includes: AUTO_INC,
            call: "lambert_auto(corner, e1, e2, p, n, AREA_BUDGET)",
            lobe_call: None,
        }),
        summary: "E with an error budget: per light and point the point form or the paper's mean-distance model where its a priori bound is <= EPS, else lambert-exact (docs/math.md section 15)",
        report: &[],
        timing: &[2, 4],
        sweep: &[2, 3, 4, 5],
    },
    Entry {
        name: "phong-auto",
        param: Some(AREA_EPS),
        cpu: true,
        gpu: Some(GpuForm {
            define: "AREA_PHONG_AUTO",
            includes: AUTO_INC,
            call: "lambert_auto(corner, e1, e2, p, n, AREA_BUDGET)",
            lobe_call: Some("phong_auto(corner, e1, e2, p, n, r, int(spec.w + 0.5), AREA_BUDGET)"),
        }),
        summary: "S with an error budget: per light and point the point form where its a priori bound is <= EPS, else phong-exact; E by lambert-auto, integer s (docs/math.md section 15)",
        report: &[],
        timing: &[2, 4],
        sweep: &[2, 3, 4, 5],
    },
    Entry {
        name: "point",
        param: None,
        cpu: false,
        gpu: Some(GpuForm {
            define: "AREA_POINT",
            includes: &["inc/point_light.glsl"],
            call: "point_baseline_e(corner, e1, e2, p, n)",
            lobe_call: None,
        }),
        summary: "timing baseline: each rectangle as a point light of intensity L A at its centre (docs/math.md section 8)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "mc-area",
        param: Some(N_SAMPLES),
        cpu: true,
        gpu: None,
        summary: "Monte Carlo, N points uniform on the light's area (docs/math.md section 6)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "mc-solid-angle",
        param: Some(N_SAMPLES),
        cpu: true,
        gpu: None,
        summary: "Monte Carlo, N directions uniform in the light's solid angle (docs/math.md section 6)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];

/// Environment methods. `none` is the GPU frame setting "no environment".
pub const ENV_METHODS: &[Entry] = &[
    Entry {
        name: "none",
        param: None,
        cpu: false,
        gpu: Some(GpuForm {
            define: "ENV_NONE",
            includes: &[],
            call: "vec3(0.0)",
            lobe_call: None,
        }),
        summary: "no environment lighting",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "env-dct",
        param: Some(DCT_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_DCT",
            includes: DCT_INC,
            call: "env_dct(n)",
            lobe_call: None,
        }),
        summary: "Jacobian-folded DCT, K x K per face: uncut faces exact by moments, cut faces by mean plus truncated residual (docs/math.md section 5.3)",
        report: &[1, 2, 3, 4, 5, 6, 7, 8],
        timing: &[1, 2, 4, 8],
        sweep: DCT_SWEEP,
    },
    Entry {
        name: "env-dct-plain",
        param: Some(DCT_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_DCT_PLAIN",
            includes: DCT_INC,
            call: "env_dct_paper(n, 1.0)",
            lobe_call: None,
        }),
        summary: "Jacobian-folded DCT truncated to K x K on every face, as first written (docs/math.md section 5.2)",
        report: &[1, 2, 4, 8],
        timing: &[4],
        sweep: DCT_SWEEP,
    },
    Entry {
        name: "env-dct-paper-centre",
        param: Some(DCT_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_DCT_PAPER_CENTRE",
            includes: DCT_INC,
            call: "env_dct_paper(n, 1.0)",
            lobe_call: None,
        }),
        summary: "the paper's DCT model, constant distance d = 1 (face centre) (docs/math.md section 5.1)",
        report: &[1, 4],
        timing: &[1],
        sweep: DCT_SWEEP,
    },
    Entry {
        name: "env-dct-paper-mean",
        param: Some(DCT_K),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_DCT_PAPER_MEAN",
            includes: DCT_INC,
            call: "env_dct_paper(n, 5.0 / 3.0)",
            lobe_call: None,
        }),
        summary: "the paper's DCT model, constant distance d^2 = 5/3 (face mean) (docs/math.md section 5.1)",
        report: &[1, 4],
        timing: &[4],
        sweep: DCT_SWEEP,
    },
    Entry {
        name: "env-dct-auto",
        param: Some(Param {
            symbol: "EPS",
            meaning: "the error budget EPS",
            min: 1,
            max: 6,
            gpu_max: 6,
            define: "DCT_EPS",
            decades: true,
            cube_bounded: false,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_DCT_AUTO",
            includes: DCT_INC,
            call: "env_dct_auto(n)",
            lobe_call: None,
        }),
        summary: "env-dct with each face's residual truncated to its own K_f, the cheapest truncation whose error against env-reference, measured on 4096 normals, is at most EPS x the mean irradiance (docs/math.md section 5.5)",
        report: &[1, 2],
        timing: &[2],
        sweep: &[1, 2, 3],
    },
    Entry {
        name: "env-auto",
        param: Some(Param {
            symbol: "EPS",
            meaning: "the error budget EPS",
            min: 1,
            max: 6,
            gpu_max: 6,
            define: "ENV_AUTO_EPS",
            decades: true,
            cube_bounded: false,
        }),
        cpu: true,
        gpu: Some(GpuForm::chosen("ENV_AUTO")),
        summary: "the cheapest environment method and parameter (irradiance map size, SH order, env-dct-auto) whose error against env-reference, measured on 4096 normals, is at most EPS x the mean irradiance; renders as that method (docs/math.md section 5.5)",
        report: &[1, 2],
        timing: &[2, 3],
        sweep: &[1, 2, 3],
    },
    Entry {
        name: "env-sh",
        param: Some(Param {
            symbol: "L",
            meaning: "SH order",
            min: 0,
            max: 8,
            gpu_max: 8,
            define: "SH_ORDER",
            decades: false,
            cube_bounded: false,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_SH",
            includes: &["inc/env_sh.glsl"],
            call: "sh_irradiance(n)",
            lobe_call: None,
        }),
        summary: "spherical-harmonics irradiance to order L, Ramamoorthi and Hanrahan 2001 (docs/math.md section 6)",
        report: &[1, 2, 3, 4, 5, 6, 7, 8],
        timing: &[2, 8],
        sweep: &[1, 2, 3, 4, 5, 6, 7, 8],
    },
    Entry {
        name: "env-irradiance-map",
        param: Some(Param {
            symbol: "R",
            meaning: "irradiance map size",
            min: 1,
            max: 256,
            gpu_max: 256,
            define: "IRR_SIZE",
            decades: false,
            cube_bounded: false,
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_IRRADIANCE_MAP",
            includes: &["inc/env_irradiance_map.glsl"],
            call: "sample_bilinear(n)",
            lobe_call: None,
        }),
        summary: "prefiltered irradiance cube of R x R per face, bilinear lookup (docs/math.md section 6)",
        report: &[16, 32],
        timing: &[16, 32],
        sweep: &[8, 16, 32, 64],
    },
    Entry {
        name: "env-mc",
        param: Some(N_SAMPLES),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_MC",
            includes: &["inc/monte_carlo.glsl"],
            call: "mc_env_cosine(n, pcg_hash(uint(px.y) * frame.counts.z + uint(px.x)) ^ frame.counts.y)",
            lobe_call: None,
        }),
        summary: "cosine-weighted Monte Carlo with N samples (docs/math.md section 6)",
        report: &[16, 64, 256, 1024, 4096],
        timing: &[16, 256],
        sweep: &[4, 16, 64, 256, 1024, 4096],
    },
    Entry {
        name: "env-reference",
        param: None,
        cpu: true,
        gpu: None,
        summary: "ground truth: the exact sum over the cube's texels, horizon-cut texels clipped (docs/math.md section 7)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
    Entry {
        name: "env-reference-source",
        param: None,
        cpu: true,
        gpu: None,
        summary: "ground truth of the map itself: the exact sum over the source equirect's texels, horizon-cut texels clipped (docs/math.md section 7)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];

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
            includes: &[],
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
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_PREFILTERED",
            includes: ENV_PHONG_INC,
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
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_BLOCKS",
            includes: ENV_PHONG_BLOCKS_INC,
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
        }),
        cpu: true,
        gpu: Some(GpuForm {
            define: "ENV_PHONG_SH",
            includes: ENV_PHONG_INC,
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
            includes: ENV_PHONG_INC,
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

const TEX_K: Param = Param {
    symbol: "K",
    meaning: "K",
    min: 1,
    max: 32,
    gpu_max: 16,
    define: "TEX_K",
    decades: false,
    cube_bounded: false,
};
const TEXTURED_INC: &[&str] = &[
    "inc/area_lambert.glsl",
    "inc/area_phong.glsl",
    "inc/area_ltc.glsl",
    "inc/env_dct.glsl",
    "inc/area_textured.glsl",
];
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
            includes: &[],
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
            includes: TEXTURED_INC,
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
            includes: TEXTURED_INC,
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
            includes: TEXTURED_INC,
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
            includes: TEXTURED_INC,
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
            includes: TEXTURED_INC,
            call: "lambert_textured_ltc(corner, e1, e2, base, p, n)",
            lobe_call: Some("phong_textured_ltc(corner, e1, e2, base, p, n, r, spec.w)"),
        }),
        summary: "S by phong-ltc times the prefiltered texture fetched after the LTC's transform (Heitz et al. 2016, section 5.3); E by lambert-textured-ltc (docs/math.md section 17.4)",
        report: &[],
        timing: &[],
        sweep: &[],
    },
];

/// A define every lighting variant sets besides the methods' own
/// parameters: the one list `build.rs` validates (every value below at
/// least once, in both entry points), the renderer's `Variant::defines`
/// sets (a test fails for one it has no value for), and
/// `generated/methods.glsl` gives a default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameDefine {
    pub name: &'static str,
    /// What it switches or sizes.
    pub meaning: &'static str,
    /// The values `build.rs` compiles: both branches of a switch, a small
    /// value of a size.
    pub values: &'static [u32],
}

const SWITCH: &[u32] = &[0, 1];

pub const FRAME_DEFINES: &[FrameDefine] = &[
    FrameDefine {
        name: "CUBE_SIZE",
        meaning: "the cube's face size (Monte Carlo's texel lookup)",
        values: &[4],
    },
    FrameDefine {
        name: "POINT_LIGHTS",
        meaning: "punctual lights are shaded",
        values: SWITCH,
    },
    FrameDefine {
        name: "SHADOWS",
        meaning: "the shadow mode: off, PCSS from the distance cubes, or ray-traced through the BVH",
        values: &[0, 1, 2],
    },
    FrameDefine {
        name: "SHADOW_SIZE",
        meaning: "the shadow cubes' face size",
        values: &[8],
    },
    FrameDefine {
        name: "SPECULAR",
        meaning: "some material has a specular term (lobe integrals, the specular G-buffer channel)",
        values: SWITCH,
    },
    FrameDefine {
        name: "EMISSIVE",
        meaning: "some material emits (the emission G-buffer channel)",
        values: SWITCH,
    },
    FrameDefine {
        name: "HORIZON_EARLY_OUT",
        meaning: "the per-pixel early out for lights behind or below the horizon",
        values: SWITCH,
    },
    FrameDefine {
        name: "FUSED_TONEMAP",
        meaning: "the lighting pass applies the display transform",
        values: SWITCH,
    },
    FrameDefine {
        name: "AOV",
        meaning: "the lighting pass writes the AOVs (what it read, decoded)",
        values: SWITCH,
    },
];

/// The entry named `name` in `table`.
pub fn find(table: &'static [Entry], name: &str) -> Option<&'static Entry> {
    table.iter().find(|e| e.name == name)
}

/// The GPU id of `entry` (its position among `table`'s GPU methods).
pub fn gpu_id(table: &[Entry], name: &str) -> Option<u32> {
    table
        .iter()
        .filter(|e| e.gpu.is_some())
        .position(|e| e.name == name)
        .map(|i| i as u32)
}

/// `name` or `name:K` as users write it.
pub fn pattern(e: &Entry) -> String {
    match e.param {
        Some(p) => format!("{}:{}", e.name, p.symbol),
        None => e.name.to_string(),
    }
}

/// The method ids and the default value of every parameter define, as GLSL.
pub fn methods_glsl() -> String {
    let mut s = String::from("// Generated by build.rs from src/methods/table.rs. Do not edit.\n");
    for table in [
        AREA_METHODS,
        ENV_METHODS,
        ENV_PHONG_METHODS,
        TEXTURED_METHODS,
    ] {
        for (i, g) in table.iter().filter_map(|e| e.gpu).enumerate() {
            s += &format!("#define {} {i}\n", g.define);
        }
    }
    let mut params: Vec<&str> = AREA_METHODS
        .iter()
        .chain(ENV_METHODS)
        .chain(ENV_PHONG_METHODS)
        .chain(TEXTURED_METHODS)
        .filter_map(|e| e.param.map(|p| p.define))
        .chain(FRAME_DEFINES.iter().map(|d| d.name))
        .collect();
    params.sort();
    params.dedup();
    for d in params {
        s += &format!("#ifndef {d}\n#define {d} 1\n#endif\n");
    }
    s
}

fn includes_of(table: &[Entry]) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for inc in table.iter().filter_map(|e| e.gpu).flat_map(|g| g.includes) {
        if !seen.contains(inc) {
            seen.push(inc);
        }
    }
    seen.iter().map(|i| format!("#include \"{i}\"\n")).collect()
}

/// The `#if` chain that picks `method_define`'s branch.
fn chain(table: &[Entry], method_define: &str, body: impl Fn(&GpuForm) -> String) -> String {
    let mut s = String::new();
    // A chosen form has no branch: no variant is ever built for it.
    let forms = table
        .iter()
        .filter_map(|e| e.gpu)
        .filter(|g| !g.is_chosen());
    for (i, g) in forms.enumerate() {
        let kw = if i == 0 { "#if" } else { "#elif" };
        s += &format!("{kw} {method_define} == {}\n{}", g.define, body(&g));
    }
    s + "#endif\n"
}

/// `generated/area_dispatch.glsl`: every area method's include and
/// `area_kernels`, the kernels `E / I` and `S / I` of one rectangle by the
/// frame's `AREA_METHOD`; `AREA_HAS_LOBE` says whether it has an `S`.
pub fn area_dispatch_glsl() -> String {
    let mut s = String::from(
        "// Generated by build.rs from src/methods/table.rs (AREA_METHODS). Do not edit.\n",
    );
    s += &includes_of(AREA_METHODS);
    let lobed: Vec<&str> = AREA_METHODS
        .iter()
        .filter_map(|e| e.gpu)
        .filter(|g| g.lobe_call.is_some())
        .map(|g| g.define)
        .collect();
    s += &format!(
        "#if {}\n#define AREA_HAS_LOBE 1\n#else\n#define AREA_HAS_LOBE 0\n#endif\n",
        lobed
            .iter()
            .map(|d| format!("AREA_METHOD == {d}"))
            .collect::<Vec<_>>()
            .join(" || ")
    );
    s += "// e: irradiance per unit intensity; s: lobe integral per unit intensity.\n";
    s += "void area_kernels(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, vec4 spec, out float e, out float s) {\n";
    // SPECULAR 0 (no material has a specular term): the lobe integral is
    // never multiplied by anything but zero, so it is not evaluated.
    s += &chain(AREA_METHODS, "AREA_METHOD", |g| match g.lobe_call {
        Some(lobe) => format!(
            "    e = {};\n#if SPECULAR\n    s = {lobe};\n#else\n    s = 0.0;\n#endif\n",
            g.call
        ),
        None => format!("    e = {};\n    s = 0.0;\n", g.call),
    });
    s + "}\n"
}

/// `generated/textured_dispatch.glsl`: every textured-light method's
/// include and `textured_kernels`, the per-channel kernels of one textured
/// rectangle by the frame's `TEXTURED_METHOD` (its data at `base`).
pub fn textured_dispatch_glsl() -> String {
    let mut s = String::from(
        "// Generated by build.rs from src/methods/table.rs (TEXTURED_METHODS). Do not edit.\n",
    );
    s += &includes_of(TEXTURED_METHODS);
    s += "void textured_kernels(vec3 corner, vec3 e1, vec3 e2, int base, vec3 p, vec3 n, vec3 r, vec4 spec, out vec3 e, out vec3 s) {\n";
    s += &chain(TEXTURED_METHODS, "TEXTURED_METHOD", |g| match g.lobe_call {
        Some(lobe) => format!(
            "    e = {};\n#if SPECULAR\n    s = {lobe};\n#else\n    s = vec3(0.0);\n#endif\n",
            g.call
        ),
        None => format!("    e = {};\n    s = vec3(0.0);\n", g.call),
    });
    s + "}\n"
}

/// `generated/env_dispatch.glsl`: every environment method's include and
/// `env_irradiance`, `E(n)` by the frame's `ENV_METHOD`.
pub fn env_dispatch_glsl() -> String {
    let mut s = String::from(
        "// Generated by build.rs from src/methods/table.rs (ENV_METHODS). Do not edit.\n",
    );
    s += &includes_of(ENV_METHODS);
    s += "vec3 env_irradiance(vec3 n, ivec2 px) {\n";
    s += &chain(ENV_METHODS, "ENV_METHOD", |g| {
        format!("    return {};\n", g.call)
    });
    s + "}\n"
}

/// `generated/env_phong_dispatch.glsl`: every glossy environment method's
/// include and `env_lobe`, `S_env(n, R, s)` by the frame's
/// `ENV_PHONG_METHOD` (`s` rounded and clamped to `MAX_SHININESS`, as the
/// f64 twins take it).
pub fn env_phong_dispatch_glsl() -> String {
    let mut s = String::from(
        "// Generated by build.rs from src/methods/table.rs (ENV_PHONG_METHODS). Do not edit.\n",
    );
    s += &includes_of(ENV_PHONG_METHODS);
    s += "vec3 env_lobe(vec3 n, vec3 r, float shininess, ivec2 px) {\n";
    s += "    float s = clamp(floor(shininess + 0.5), 0.0, float(MAX_SHININESS));\n";
    s += &chain(ENV_PHONG_METHODS, "ENV_PHONG_METHOD", |g| {
        format!("    return {};\n", g.call)
    });
    s + "}\n"
}
