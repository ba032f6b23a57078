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
    let wanted = wanted_tables(&p.settings);
    if mode == "gpu"
        && wanted != (false, false, false)
        && let Some(env) = p.env.take()
    {
        p.env = Some(match compute() {
            Ok(c) => tables_on(env, wanted, c, &warn),
            Err(e) => {
                warn("tables", e);
                env
            }
        });
    }
    Ok((p, gpu))
}

/// Which of the map's tables the frame reads that the GPU's passes make
/// (`--precompute gpu`): the faces' DCT tables where the environment
/// method reads them, the SH coefficients where the environment or the
/// glossy method does (not beside a budget, which measures on the CPU's
/// tables, cached), and the shadow rays' importance table where the
/// shadows trace rays.
fn wanted_tables(s: &closedlight::render::RenderSettings) -> (bool, bool, bool) {
    use closedlight::technique::env::EnvTables;
    let diffuse = s.env_method.map(|m| m.technique().tables());
    let glossy = s.env_phong_method.map(|m| m.technique().tables());
    let budgeted = s.env_method.is_some_and(|m| m.is_budgeted());
    (
        diffuse == Some(EnvTables::Dct),
        !budgeted && (diffuse == Some(EnvTables::Sh) || glossy == Some(EnvTables::Sh)),
        s.shadows.technique().traces_rays(),
    )
}

/// `env` with the tables [`wanted_tables`] names made on the GPU, after
/// the bake (which the replacement keeps). A pass that fails or refuses
/// the cube leaves the CPU's data.
fn tables_on(
    env: closedlight::env::Environment,
    (dct, sh, importance): (bool, bool, bool),
    c: &EnvCompute,
    warn: &dyn Fn(&str, String),
) -> closedlight::env::Environment {
    let mut env = env;
    let refused = |what: &str| warn(what, "the cube is more than a dispatch holds".into());
    if dct {
        match c.dct_tables(&env.cube) {
            Ok(Some((tables, _))) => env = env.with_dcts(tables),
            Ok(None) => refused("DCT tables"),
            Err(e) => warn("DCT tables", e.to_string()),
        }
    }
    if sh {
        match c.sh_project(&env.cube) {
            Ok((coefficients, _)) => env = env.with_sh(coefficients),
            Err(e) => warn("SH projection", e.to_string()),
        }
    }
    if importance {
        match c.alias_table(&env.cube) {
            Ok(Some((table, _))) => env = env.with_importance(table.data),
            Ok(None) => refused("importance table"),
            Err(e) => warn("importance table", e.to_string()),
        }
    }
    env
}

#[cfg(test)]
mod tests {
    use super::wanted_tables;
    use closedlight::methods::{ENV_METHODS, ENV_PHONG_METHODS, defaults, spell};
    use closedlight::render::RenderSettings;
    use closedlight::technique::env::EnvTables;
    use closedlight::technique::shadows::{Shadows, UNSHADOWED};
    use closedlight::technique::{EnvMethod, EnvPhongMethod};

    /// Every GPU method of a registry table, at its least parameter.
    fn every<T>(
        table: &[closedlight::methods::Entry],
        parse: impl Fn(&str) -> Option<T>,
    ) -> Vec<T> {
        table
            .iter()
            .filter(|e| e.gpu.is_some())
            .filter_map(|e| parse(&e.param.map_or(e.name.to_string(), |p| spell(e, p.min))))
            .collect()
    }

    /// `--precompute gpu` replaces the tables the frame's methods read:
    /// `render`'s defaults read the DCT tables and trace rays, `view`'s
    /// read SH; and SH beside a budget never (it measures on the CPU's
    /// tables), though a glossy method reads it.
    #[test]
    fn the_gpu_makes_the_tables_the_frame_reads_but_a_budgets() {
        let env = |n: &str| EnvMethod::parse_frame(n).unwrap();
        let with = |env, glossy, shadows| RenderSettings {
            env_method: env,
            env_phong_method: glossy,
            shadows,
            ..RenderSettings::default()
        };
        let rays = Shadows::parse_frame(defaults::RENDER_SHADOWS).unwrap();
        let view = Shadows::parse_frame(defaults::VIEW_SHADOWS).unwrap();
        let render = with(env(defaults::RENDER_ENV), None, rays);
        assert_eq!(wanted_tables(&render), (true, false, true));
        let view = with(env(defaults::VIEW_ENV), None, view);
        assert_eq!(wanted_tables(&view), (false, true, false));
        let glossy_sh = every(ENV_PHONG_METHODS, |n| EnvPhongMethod::parse_gpu(n).ok())
            .into_iter()
            .find(|m| m.technique().tables() == EnvTables::Sh)
            .expect("a glossy method reads SH");
        let budgets: Vec<EnvMethod> = every(ENV_METHODS, |n| EnvMethod::parse_gpu(n).ok())
            .into_iter()
            .filter(|m| m.is_budgeted())
            .collect();
        assert!(!budgets.is_empty());
        for b in budgets {
            let s = with(Some(b), Some(glossy_sh), UNSHADOWED);
            assert_eq!(wanted_tables(&s), (false, false, false), "{b}");
        }
        let alone = with(None, Some(glossy_sh), UNSHADOWED);
        assert_eq!(wanted_tables(&alone), (false, true, false));
    }
}
