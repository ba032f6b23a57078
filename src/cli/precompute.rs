//! `render`'s precomputes of a new map on the GPU (`--precompute`;
//! docs/math.md sections 5.7, 7.1 and 14.2.1).

use super::{Prepared, RenderArgs, prepare};
use anyhow::Result;
use closedlight::env::prefilter_plan::gpu_rule_holds;
use closedlight::gpu::{Gpu, GpuOptions};
use closedlight::render::env_compute::EnvCompute;

/// [`prepare`], with a new map's precomputes on the GPU as `--precompute`
/// says (docs/math.md sections 7.1 and 14.2.1), and the device: made only
/// once the arguments and the scene have been read (or where a map needs
/// it), so that their errors come first; the compute pipelines only where
/// something must be made.
pub(super) fn prepare_on(a: &RenderArgs) -> Result<(Prepared, std::sync::Arc<Gpu>)> {
    let options = GpuOptions {
        validation: a.validation,
        ..Default::default()
    };
    let device = std::cell::OnceCell::new();
    let device = || -> std::result::Result<&std::sync::Arc<Gpu>, String> {
        device
            .get_or_init(|| Gpu::new(&options).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(Clone::clone)
    };
    let compute = std::cell::OnceCell::new();
    let compute = || {
        compute
            .get_or_init(|| device().and_then(|g| EnvCompute::new(g).map_err(|e| e.to_string())))
            .as_ref()
            .map_err(Clone::clone)
    };
    let warn = |what: &str, e: String| {
        eprintln!("closedlight: warning: the GPU's {what} failed ({e}); made on the CPU");
    };
    // No device ends the load (the render cannot go on); a pass that fails
    // is made on the CPU.
    let gather = |img: &closedlight::env::load::HdrImage, m: usize| {
        device().map_err(closedlight::env::EnvError::Invalid)?;
        Ok(compute()
            .and_then(|c| c.cube_from_equirect(img, m).map_err(|e| e.to_string()))
            .unwrap_or_else(|e| {
                warn("resample", e);
                None
            })
            .map(|(cube, _)| cube))
    };
    let mode = a.precompute.as_str();
    let p = prepare(
        a,
        (mode != "cpu").then_some(&gather as closedlight::env::Gather),
    )?;
    let gpu = device().map_err(|e| anyhow::anyhow!(e))?.clone();
    let bake = mode == "gpu" || (mode == "auto" && !gpu.cpu_device);
    if let (true, Some(env), Some(method)) = (bake, &p.env, p.settings.env_phong_method)
        && gpu_rule_holds(env.cube.size)
        && let Err(e) = closedlight::technique::env_phong::bake_on(env, method, &|cube, r| {
            let c = compute().map_err(closedlight::env::EnvError::Invalid)?;
            c.prefilter(cube, r)
                .map(|(data, _)| data)
                .map_err(|e| closedlight::env::EnvError::Invalid(e.to_string()))
        })
    {
        warn("glossy prefilter", e.to_string());
    }
    // The irradiance cube by the GPU's direct sum where asked (`gpu`
    // only): it is kept in memory, so made again every run, while `auto`
    // reads the exact cube from the disk cache after the first (and
    // lavapipe's direct sum is slower than the CPU's exact one).
    if let (true, Some(env), Some(method)) = (mode == "gpu", &p.env, p.settings.env_method)
        && let Err(e) = closedlight::technique::env::make_on(env, method, &|cube, r| {
            let c = compute().map_err(closedlight::env::EnvError::Invalid)?;
            match c.irradiance_map(cube, r) {
                Ok(Some((data, _))) => Ok(data),
                Ok(None) => Err(closedlight::env::EnvError::Invalid(format!(
                    "an irradiance cube of {r} is more than a dispatch holds"
                ))),
                Err(e) => Err(closedlight::env::EnvError::Invalid(e.to_string())),
            }
        })
    {
        warn("irradiance cube", e.to_string());
    }
    let mut p = p;
    if mode == "gpu"
        && let Some(env) = p.env.take()
    {
        let c = compute().map_err(|e| anyhow::anyhow!(e))?;
        p.env = Some(tables_on(env, &p.settings, c, &warn));
    }
    Ok((p, gpu))
}

/// `env` with the tables its frame reads made on the GPU (`--precompute
/// gpu`, after the bake, which the replacement keeps): the faces' DCT
/// tables or the SH coefficients where the frame's environment method
/// reads them (not a budget's: it measures on the CPU's, cached), and the
/// shadow rays' importance table where the shadows trace rays. A pass
/// that fails or refuses the cube leaves the CPU's data.
fn tables_on(
    env: closedlight::env::Environment,
    s: &closedlight::render::RenderSettings,
    c: &EnvCompute,
    warn: &dyn Fn(&str, String),
) -> closedlight::env::Environment {
    use closedlight::technique::env::EnvTables;
    let mut env = env;
    let refused = |what: &str| warn(what, "the cube is more than a dispatch holds".into());
    match s.env_method.map(|m| m.technique().tables()) {
        Some(EnvTables::Dct) => match c.dct_tables(&env.cube) {
            Ok(Some((tables, _))) => env = env.with_dcts(tables),
            Ok(None) => refused("DCT tables"),
            Err(e) => warn("DCT tables", e.to_string()),
        },
        Some(EnvTables::Sh) => match c.sh_project(&env.cube) {
            Ok((sh, _)) => env = env.with_sh(sh),
            Err(e) => warn("SH projection", e.to_string()),
        },
        _ => {}
    }
    if s.shadows.technique().traces_rays() {
        match c.alias_table(&env.cube) {
            Ok(Some((table, _))) => env = env.with_importance(table.data),
            Ok(None) => refused("importance table"),
            Err(e) => warn("importance table", e.to_string()),
        }
    }
    env
}
