//! The method registry ([`table`]) and what the rest of the crate asks of
//! it: parsing `name[:param]` against an entry's parameter range, the name
//! lists and help text, and the GPU ids of the frame variants.

pub mod table;

pub use table::{
    AREA_METHODS, DATA_SLOTS, DISPATCHES, DataSlot, Dispatch, ENV_METHODS, ENV_PHONG_METHODS,
    Entry, FRAME_DEFINES, FrameDefine, GpuForm, Param, SHADOW_METHODS, TEXTURED_METHODS, codegen,
    find, gpu_id, pattern,
};

/// The frame's methods when none is named, as `render` and `view` spell
/// them (README and docs/results.md: why these), and what the reports'
/// full frames use; a test parses each.
pub mod defaults {
    /// `--area-method`, `render` and `view`.
    pub const AREA: &str = "phong-exact";
    /// `--textured-method`.
    pub const TEXTURED: &str = "phong-textured-blocks:8";
    /// `render --env-method`: accuracy first for a capture.
    pub const RENDER_ENV: &str = "dct:4";
    /// `view --env-method`: what keeps interactive rates on lavapipe.
    pub const VIEW_ENV: &str = "sh:2";
    /// `--env-phong-method`.
    pub const ENV_PHONG: &str = "prefiltered:32";
    /// `render --shadows`: with [`RENDER_SPP`] samples a pixel, 16 rays a
    /// light and pixel spread over its footprint (docs/rendering.md,
    /// "Samples per pixel": less grain than `rt:16` in one frame, in 1.2x
    /// its time).
    pub const RENDER_SHADOWS: &str = "rt:4";
    /// `render --spp`: anti-aliased silhouettes and the rays above spread
    /// over the pixel.
    pub const RENDER_SPP: u32 = 4;
    /// `view --shadows`: what keeps interactive rates on lavapipe at 512x512.
    pub const VIEW_SHADOWS: &str = "pcss";
}

/// The GPU id of `none` in every table (it is their first GPU entry), and
/// of the shadow modes' `off`.
pub const NONE_ID: u32 = 0;
/// The name of both tables' frame setting "no lighting of this kind".
pub const NONE_NAME: &str = "none";
/// Every environment method's name starts so; `render --env-method`
/// takes the names without it (`dct:4`).
pub const ENV_PREFIX: &str = "env-";

/// The entry and parameter `s` names in `table`, among the methods with a
/// CPU twin (`cpu_only`) or a GPU form; the error is one line that lists
/// what is known.
pub fn parse(
    table: &'static [Entry],
    s: &str,
    what: &str,
    gpu: bool,
) -> Result<(&'static Entry, Option<usize>), String> {
    let (name, arg) = match s.split_once(':') {
        Some((n, a)) => (n, Some(a)),
        None => (s, None),
    };
    let entry = find(table, name)
        .filter(|e| if gpu { e.gpu.is_some() } else { e.cpu })
        .ok_or_else(|| format!("unknown {what} \"{s}\" (known: {})", names(table, gpu)))?;
    let value = match (entry.param, arg) {
        (None, None) => None,
        (None, Some(_)) => return Err(format!("\"{s}\": {name} takes no parameter")),
        (Some(p), None) if p.default.is_some() => p.default,
        (Some(p), None) => {
            return Err(format!(
                "\"{s}\": {name} needs its parameter, as in {name}:{}",
                p.symbol
            ));
        }
        (Some(p), Some(a)) => {
            let v: usize = if p.decades {
                // 1e-P, written exactly so.
                a.strip_prefix("1e-")
                    .and_then(|d| d.parse().ok())
                    .ok_or_else(|| {
                        format!("\"{s}\": {} is written 1e-P, as in {name}:1e-3", p.meaning)
                    })?
            } else {
                a.parse().map_err(|_| {
                    format!("\"{s}\": the parameter after ':' must be a non-negative integer")
                })?
            };
            let max = if gpu { p.gpu_max } else { p.max };
            if p.decades && !(p.min..=max).contains(&v) {
                return Err(format!(
                    "\"{s}\": {} must lie in 1e-{max}..=1e-{}",
                    p.meaning, p.min
                ));
            }
            if v < p.min {
                return Err(format!("\"{s}\": {} must be at least {}", p.meaning, p.min));
            }
            if v > max {
                return Err(format!("\"{s}\": {} at most {max}", p.meaning));
            }
            Some(v)
        }
    };
    Ok((entry, value))
}

/// `name:value` as users write it (`env-dct:4`, `env-dct-auto:1e-3`).
pub fn spell(e: &Entry, value: usize) -> String {
    match e.param {
        Some(p) if p.decades => format!("{}:1e-{value}", e.name),
        _ => format!("{}:{value}", e.name),
    }
}

/// `name[:X]` of every method with a CPU twin (or a GPU form), joined by ", ".
pub fn names(table: &[Entry], gpu: bool) -> String {
    table
        .iter()
        .filter(|e| if gpu { e.gpu.is_some() } else { e.cpu })
        .map(|e| {
            let range = e.param.and_then(|p| {
                let max = if gpu { p.gpu_max } else { p.max };
                if p.decades {
                    return Some(format!(" ({} in 1e-{max}..1e-{})", p.symbol, p.min));
                }
                (max != usize::MAX).then(|| format!(" ({} <= {max})", p.symbol))
            });
            format!("{}{}", pattern(e), range.unwrap_or_default())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// One line per method (only those with a GPU form if `gpu_only`):
/// `pattern  cpu|gpu|cpu+gpu  summary`, for `--help`; `strip_prefix` is
/// left off the names (`render --env-method` takes `dct:4` for `env-dct:4`).
pub fn help_lines(table: &[Entry], strip_prefix: &str, gpu_only: bool) -> String {
    let shown = || table.iter().filter(move |e| !gpu_only || e.gpu.is_some());
    let width = shown()
        .map(|e| pattern(e).len() - strip_prefix.len().min(pattern(e).len()))
        .max()
        .unwrap_or(0);
    shown()
        .map(|e| {
            let p = pattern(e);
            let p = p.strip_prefix(strip_prefix).unwrap_or(&p).to_string();
            let runs = match (e.cpu, e.gpu.is_some()) {
                (true, true) => "cpu+gpu",
                (true, false) => "cpu",
                (false, true) => "gpu",
                (false, false) => "-",
            };
            format!("  {p:width$}  {runs:7}  {}", e.summary)
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `render`/`view --area-method`'s long help.
pub fn render_area_help() -> String {
    format!(
        "Area-light method (the GPU methods of the registry; `none` turns area lights off, \
`point` is the timing baseline):\n{}",
        help_lines(AREA_METHODS, "", true)
    )
}

/// `render`/`view --env-method`'s long help (names without the `env-` prefix).
pub fn render_env_help() -> String {
    format!(
        "Environment method (the GPU methods of the registry, written without `env-`; \
`none` turns the environment off, its reflections too):\n{}",
        help_lines(ENV_METHODS, "env-", true)
    )
}

/// `render`/`view --env-phong-method`'s long help (names without `env-phong-`).
pub fn render_env_phong_help() -> String {
    format!(
        "Glossy environment method: the map reflected by specular materials, S_env(n, R, s) \
(docs/math.md section 14), a GPU method of the registry written without `env-phong-`; \
`none` turns it off (and `--env-method none` with the whole environment). Shininess is \
rounded and clamped to 10000 (the mirror limit):\n{}",
        help_lines(ENV_PHONG_METHODS, "env-phong-", true)
    )
}

/// `render`/`view --textured-method`'s long help.
pub fn render_textured_help() -> String {
    format!(
        "Method for textured rectangle lights (`texture = \"file\"` in the scene; untextured \
lights keep --area-method), a GPU method of the registry; `none` turns textured lights \
off. Default: phong-textured-blocks:8 when a material is specular, else \
lambert-textured-blocks:8, the lowest measured error for its cost (docs/results.md):\n{}",
        help_lines(TEXTURED_METHODS, "", true)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_is_the_first_gpu_method_of_every_table() {
        assert_eq!(gpu_id(AREA_METHODS, NONE_NAME), Some(NONE_ID));
        assert_eq!(gpu_id(ENV_METHODS, NONE_NAME), Some(NONE_ID));
        assert_eq!(gpu_id(ENV_PHONG_METHODS, NONE_NAME), Some(NONE_ID));
        assert_eq!(gpu_id(TEXTURED_METHODS, NONE_NAME), Some(NONE_ID));
    }

    #[test]
    fn every_environment_method_has_the_prefix() {
        for e in ENV_METHODS.iter().filter(|e| e.name != NONE_NAME) {
            assert!(e.name.starts_with(ENV_PREFIX), "{}", e.name);
        }
        for e in AREA_METHODS {
            assert!(!e.name.starts_with(ENV_PREFIX), "{}", e.name);
        }
    }

    #[test]
    fn names_are_unique_and_gpu_defines_distinct() {
        for table in [AREA_METHODS, ENV_METHODS] {
            let mut names: Vec<&str> = table.iter().map(|e| e.name).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), table.len());
            let mut defines: Vec<&str> = table
                .iter()
                .filter_map(|e| e.gpu.map(|g| g.define))
                .collect();
            defines.sort();
            defines.dedup();
            assert_eq!(
                defines.len(),
                table.iter().filter(|e| e.gpu.is_some()).count()
            );
        }
    }

    #[test]
    fn every_gpu_parameter_list_parses_on_the_gpu() {
        // What `report gpu-timings` and `report gpu-error` render: every
        // parametrised GPU method has both lists, and each value is in range.
        for e in ENV_METHODS.iter().filter(|e| e.gpu.is_some() && e.cpu) {
            if e.param.is_none() {
                continue;
            }
            assert!(!e.timing.is_empty() && !e.sweep.is_empty(), "{}", e.name);
            for &v in e.timing.iter().chain(e.sweep) {
                let name = spell(e, v);
                assert!(parse(ENV_METHODS, &name, "method", true).is_ok(), "{name}");
            }
        }
    }

    #[test]
    fn parameters_are_checked_against_their_ranges() {
        assert_eq!(
            parse(ENV_METHODS, "env-dct:4", "method", true).unwrap().1,
            Some(4)
        );
        let e = parse(ENV_METHODS, "env-dct:17", "method", true).unwrap_err();
        assert!(e.contains("K at most 16"), "{e}");
        assert!(parse(ENV_METHODS, "env-dct:17", "method", false).is_ok());
        let e = parse(ENV_METHODS, "env-sh:9", "method", false).unwrap_err();
        assert!(e.contains("SH order at most 8"), "{e}");
        let e = parse(ENV_METHODS, "env-reference", "method", true).unwrap_err();
        assert!(e.contains("unknown method"), "{e}");
        assert!(parse(AREA_METHODS, "point", "method", false).is_err());
        assert!(parse(AREA_METHODS, "point", "method", true).is_ok());
        let e = parse(AREA_METHODS, "mc-area:0", "method", false).unwrap_err();
        assert!(e.contains("at least 1"), "{e}");
    }

    #[test]
    fn the_dispatch_includes_name_every_gpu_method() {
        for d in DISPATCHES {
            let glsl = codegen::dispatch_glsl(d);
            for e in d.table.iter().filter_map(|e| e.gpu) {
                // A chosen form never reaches a shader (see GpuForm::chosen).
                assert_eq!(
                    glsl.contains(&format!("{} == {}", d.method_define, e.define)),
                    !e.is_chosen(),
                    "{}",
                    e.define
                );
            }
        }
    }

    #[test]
    fn every_table_has_one_dispatch() {
        for t in [
            AREA_METHODS,
            ENV_METHODS,
            ENV_PHONG_METHODS,
            TEXTURED_METHODS,
        ] {
            let n = DISPATCHES
                .iter()
                .filter(|d| std::ptr::eq(d.table, t))
                .count();
            assert_eq!(n, 1, "{}", t[1].name);
        }
    }
}
