//! The method registry: every area-light and environment method, declared
//! once. This file is plain data with no dependencies, so that `build.rs`
//! includes it too: the shader ids, the GLSL dispatch includes and the list
//! of variants validated at build time are generated from it, and the CLI
//! parsing, `--help`, `eval`, the frame variants and the reports read it.
//!
//! A GPU form names the GLSL include that implements the method and the
//! expression that evaluates it, in the names the generated dispatch
//! functions give their arguments: `corner, e1, e2` (the rectangle), `p`,
//! `n`, `r` (mirror direction), `spec` (`spec.w`: shininess) for area
//! methods; `n` and `px` (the pixel) for environment methods.
//!
//! Each kind's rows are a file of their own (`area_methods.rs`,
//! `env_methods.rs`, `env_phong_methods.rs`, `textured_methods.rs`,
//! `shadow_methods.rs`); the
//! GLSL the build generates from them is [`codegen`]'s. Every file here is
//! plain data or string building with no dependencies.

#[path = "area_methods.rs"]
mod area_methods;
#[path = "codegen.rs"]
pub mod codegen;
#[path = "env_methods.rs"]
mod env_methods;
#[path = "env_phong_methods.rs"]
mod env_phong_methods;
#[path = "shadow_methods.rs"]
mod shadow_methods;
#[path = "textured_methods.rs"]
mod textured_methods;

pub use area_methods::AREA_METHODS;
#[allow(unused_imports)] // build.rs reads only some
pub use codegen::{DISPATCHES, Dispatch, methods_glsl};
pub use env_methods::ENV_METHODS;
pub use env_phong_methods::ENV_PHONG_METHODS;
pub use shadow_methods::SHADOW_METHODS;
pub use textured_methods::TEXTURED_METHODS;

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
    /// The preprocessor define the shader reads it from (empty: a uniform,
    /// as `rt:N`'s ray count, which changes no variant).
    pub define: &'static str,
    /// The value `P` is written `1e-P` (an error budget in decades).
    pub decades: bool,
    /// The value may not exceed the cube's face size `M` (DCT truncation).
    pub cube_bounded: bool,
    /// The value a name without `:value` means (`rt` is `rt:16`); `None`:
    /// the parameter must be written.
    pub default: Option<usize>,
}

/// How a method runs in the lighting shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuForm {
    /// The method's id define (`ENV_DCT`); ids are positions in the table.
    pub define: &'static str,
    /// The method's own GLSL include (it includes what it uses; every
    /// file is spliced once); empty for a form with no GLSL.
    pub include: &'static str,
    /// Area: the irradiance kernel `E / I`; environment: `E(n)` (vec3).
    pub call: &'static str,
    /// Area only: the lobe kernel `S / I`, for methods with a specular term.
    pub lobe_call: Option<&'static str>,
    /// The frame-data slots the method reads (see [`DataSlot`]).
    pub data: &'static [DataSlot],
}

impl GpuForm {
    /// A method with no GLSL of its own: the frame replaces it, per map,
    /// by the method it chooses (`env-auto`) before it picks a variant, so
    /// no shader ever dispatches on its id. `data`: the slots its choices
    /// read (the frame lays them out from the choice's data).
    pub const fn chosen(define: &'static str, data: &'static [DataSlot]) -> GpuForm {
        GpuForm {
            define,
            include: "",
            call: "",
            lobe_call: None,
            data,
        }
    }

    /// Whether this is [`GpuForm::chosen`]'s form.
    pub fn is_chosen(&self) -> bool {
        self.call.is_empty()
    }
}

/// A block of frame data beside the lights that a technique reads from the
/// frame's environment buffer (`env_data`), at the first vec4 the frame
/// writes in `frame.data_base[index]` (GLSL: `data_base(define)`). The frame
/// lays out, in this table's order, each slot that one of its methods (or
/// its shadow mode) declares, once however many declare it; the technique
/// supplies the data. The first slot is at vec4 0 whenever it is laid
/// out, so the diffuse environment methods index `env_data` directly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DataSlot {
    /// Its index in `frame.data_base` and its position in [`DATA_SLOTS`].
    pub index: usize,
    /// The GLSL define of its index.
    pub define: &'static str,
    pub meaning: &'static str,
}

/// The diffuse environment method's data (every such method's).
pub const DATA_ENV: DataSlot = DataSlot {
    index: 0,
    define: "DATA_ENV",
    meaning: "the diffuse environment method's data",
};
/// The glossy environment method's data.
pub const DATA_LOBE: DataSlot = DataSlot {
    index: 1,
    define: "DATA_LOBE",
    meaning: "the glossy environment method's data",
};
/// The map's importance table, which environment shadow rays draw from.
pub const DATA_ENV_SAMPLER: DataSlot = DataSlot {
    index: 2,
    define: "DATA_ENV_SAMPLER",
    meaning: "the map's importance-sampling table",
};
/// The fitted LTC table (docs/math.md section 13).
pub const DATA_LTC: DataSlot = DataSlot {
    index: 3,
    define: "DATA_LTC",
    meaning: "the fitted LTC table",
};

/// Every slot, in layout order (`frame.data_base` holds four).
pub const DATA_SLOTS: &[DataSlot] = &[DATA_ENV, DATA_LOBE, DATA_ENV_SAMPLER, DATA_LTC];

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
    /// Parameters `report env-error` tabulates (environment methods), or
    /// `report area-error` beside the closed forms (Monte Carlo's counts).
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
    default: None,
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
    default: None,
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
    default: None,
};

/// The K values `report gpu-error` renders for every DCT method.
const DCT_SWEEP: &[usize] = &[1, 2, 3, 4, 6, 8, 12, 16];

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
        name: "PLANAR_FORMS",
        meaning: "the near-plane forms of the exact shaders (lambert_planar, phong_planar_df): some object comes near a rectangle light's plane",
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
    FrameDefine {
        name: "AREA_LOOPS",
        meaning: "which of an area budget's three light loops the lighting pass has (bit 0: exact at every pixel, 1: the paper's model at every pixel, 2: each light as its record says): lavapipe runs an empty loop's body once, masked off",
        values: &[1, 2, 4, 7],
    },
    FrameDefine {
        name: "DENOISE",
        meaning: "the lighting pass writes the ray-traced shadows' terms with and without their ratios, for the denoiser",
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
