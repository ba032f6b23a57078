//! What one change of the map costs `report dynamic-env` before any
//! method, both routes, and the GPU's derived data for its rows of their
//! own (docs/results.md, "A changing environment").

use super::ms_since;
use crate::env::Environment;
use crate::env::sky::Sky;
use crate::render::env_compute::EnvCompute;
use crate::report::ReportError;
use crate::technique::{EnvMethod, EnvPhongMethod};
use std::time::Instant;

/// What one change of the map costs before any method: the cube, and
/// the DCT and SH parts every DCT or SH method shares; the environment
/// made from it, and the same with the GPU's SH coefficients and DCT
/// tables.
pub(super) struct Change {
    pub(super) cube_ms: f64,
    pub(super) dct_ms: f64,
    pub(super) dct_gpu_ms: f64,
    pub(super) sh_cpu_ms: f64,
    pub(super) sh_gpu_ms: f64,
    pub(super) env: Environment,
    pub(super) gpu_env: Environment,
}

pub(super) fn change(
    sky: Sky,
    compute: &EnvCompute,
    gpu: &crate::gpu::Gpu,
) -> Result<Change, ReportError> {
    let t = Instant::now();
    let cube = sky.cubemap(crate::env::DEFAULT_CUBE_SIZE);
    let cube_ms = ms_since(t);
    // All three DCT images (each DCT method reads one or two) and the
    // faces' exact parts that env-dct takes for uncut faces.
    let t = Instant::now();
    let dct = crate::env::dct::all_images(&cube);
    let moments = crate::shading::env_reference::face_moments(&cube);
    let dct_ms = ms_since(t);
    drop((dct, moments));
    // The GPU's tables (wall time, the upload and readback included), and
    // the moments still on the CPU.
    let t = Instant::now();
    let (gpu_dct, _) = compute
        .dct_tables(&cube)?
        .ok_or_else(|| crate::env::EnvError::Invalid("the GPU's DCT refused the cube".into()))?;
    std::hint::black_box(crate::shading::env_reference::face_moments(&cube));
    let dct_gpu_ms = ms_since(t);
    let t = Instant::now();
    drop(crate::env::sh::sh_project(&cube));
    let sh_cpu_ms = ms_since(t);
    // Its wall time, the upload and readback included: what a change
    // costs the frame on this machine (lavapipe's timestamps are not).
    let t = Instant::now();
    let (gpu_sh, _) = compute.sh_project(&cube)?;
    let sh_gpu_ms = ms_since(t);
    // The shadow rays' importance table (no row reads it: rt:N shadows
    // are not an environment method), both routes, for the change line.
    let t = Instant::now();
    std::hint::black_box(crate::env::importance::EnvSampler::new(&cube).gpu_data());
    let alias_ms = ms_since(t);
    let t = Instant::now();
    std::hint::black_box(compute.alias_table(&cube)?);
    let alias_gpu_ms = ms_since(t);
    crate::report::validated(gpu)?;
    eprintln!(
        "{sky}: cube {cube_ms:.1} ms, DCT {dct_ms:.1} ms (CPU), {dct_gpu_ms:.1} ms (GPU), SH {sh_cpu_ms:.1} ms (CPU), {sh_gpu_ms:.1} ms (GPU), importance table {alias_ms:.1} ms (CPU), {alias_gpu_ms:.1} ms (GPU)"
    );
    Ok(Change {
        cube_ms,
        dct_ms,
        dct_gpu_ms,
        sh_cpu_ms,
        sh_gpu_ms,
        // The GPU rows' frames read the GPU's coefficients and tables.
        gpu_env: Environment::from_cubemap(cube.clone(), &sky.to_string())
            .with_sh(gpu_sh)
            .with_dcts(gpu_dct),
        env: Environment::from_cubemap(cube, &sky.to_string()),
    })
}

/// The data of `diffuse` (an irradiance cube, by direct sum) or `glossy`
/// (a prefilter bake) made by the GPU's passes and kept in `env`, which
/// its frames then read.
pub(super) fn derive_on_gpu(
    env: &Environment,
    compute: &EnvCompute,
    diffuse: Option<EnvMethod>,
    glossy: Option<EnvPhongMethod>,
) -> Result<(), ReportError> {
    let failed = |e: crate::gpu::GpuError| crate::env::EnvError::Invalid(e.to_string());
    if let Some(method) = diffuse {
        crate::technique::env::make_on(env, method, &|cube, r| {
            compute
                .irradiance_map(cube, r)
                .map_err(failed)?
                .map(|(data, _)| data)
                .ok_or_else(|| crate::env::EnvError::Invalid("the GPU refused".into()))
        })?;
    }
    if let Some(method) = glossy {
        crate::technique::env_phong::bake_on(env, method, &|cube, r| {
            compute
                .prefilter(cube, r)
                .map(|(data, _)| data)
                .map_err(failed)
        })?;
    }
    Ok(())
}
