//! Compiles every shader in `shaders/` to SPIR-V with naga (GLSL in, SPIR-V
//! out), resolving `#include "inc/..."` here (naga has no includes) and
//! validating each module; a failure stops the build with naga's full
//! diagnostic and the original file and line. The lighting pass is also
//! validated in every method variant, and its include-resolved source is
//! kept for the renderer, which compiles the variant a scene needs at run
//! time. Binding numbers and constants come from `shaders/layout.txt` only;
//! method ids, parameter defines and one dispatch include per kind (the
//! rows of `DISPATCHES` in `src/methods/codegen.rs`) are generated from the
//! method registry, `src/methods/table.rs`.

#[path = "src/methods/table.rs"]
#[allow(dead_code)]
mod methods;
#[path = "src/shader_compiler.rs"]
#[allow(dead_code)]
mod shader_compiler;

use shader_compiler::{
    BindingSet, Resolved, compile, compile_module, layout_glsl, layout_rust, module_bindings,
    parse_layout, resolve_includes, stage_of,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn main() {
    if let Err(e) = run() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let root = Path::new("shaders");
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=src/shader_compiler.rs");
    println!("cargo:rerun-if-changed=src/methods");
    let layout_text = std::fs::read_to_string(root.join("layout.txt"))
        .map_err(|e| format!("shaders/layout.txt: {e}"))?;
    println!("cargo:rerun-if-changed=shaders/layout.txt");
    let layout = parse_layout(&layout_text)?;
    std::fs::write(out.join("layout.rs"), layout_rust(&layout)).map_err(|e| e.to_string())?;
    let mut virtual_files = BTreeMap::new();
    virtual_files.insert("generated/layout.glsl".to_string(), layout_glsl(&layout));
    virtual_files.insert(
        "generated/methods.glsl".to_string(),
        methods::methods_glsl(),
    );
    for d in methods::DISPATCHES {
        virtual_files.insert(d.file.to_string(), methods::codegen::dispatch_glsl(d));
    }
    virtual_files.insert(
        methods::codegen::SHADOW_INCLUDES.to_string(),
        methods::codegen::shadow_includes_glsl(),
    );
    for (name, text) in &virtual_files {
        // Kept next to the SPIR-V for readers of the generated code.
        let file = out.join(name.replace('/', "_"));
        std::fs::write(file, text).map_err(|e| e.to_string())?;
    }

    let mut names: Vec<String> = std::fs::read_dir(root)
        .map_err(|e| format!("shaders/: {e}"))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| stage_of(n).is_some())
        .collect();
    names.sort();
    for name in &names {
        let stage = stage_of(name).unwrap();
        let src =
            resolve_includes(root, name, &virtual_files).map_err(|e| format!("shaders/{e}"))?;
        for f in &src.files {
            println!("cargo:rerun-if-changed={}", f.display());
        }
        let set = layout
            .sets
            .iter()
            .find(|set| Some(set.name.as_str()) == set_of(name));
        if matches!(name.as_str(), "lighting.frag" | "probe.frag") {
            let set = set.expect("both entry points have a set");
            validate_variants(name, &src, stage, set)?;
            let stem = name.trim_end_matches(".frag");
            std::fs::write(out.join(format!("{stem}.frag.glsl")), &src.text)
                .map_err(|e| e.to_string())?;
            let lines: Vec<String> = src.lines.iter().map(|(f, l)| format!("{f}:{l}")).collect();
            std::fs::write(out.join(format!("{stem}.frag.lines")), lines.join("\n"))
                .map_err(|e| e.to_string())?;
        } else {
            let (module, spv) =
                compile_module(&src, stage, &[]).map_err(|e| format!("shaders/{name}:\n{e}"))?;
            check_bindings(name, &module, set)?;
            let bytes: Vec<u8> = spv.iter().flat_map(|w| w.to_le_bytes()).collect();
            std::fs::write(out.join(format!("{name}.spv")), bytes).map_err(|e| e.to_string())?;
            if name == "denoise.frag" {
                // The last level, which also writes the frame's image.
                let defines = [("DENOISE_FINAL".to_string(), "1".to_string())];
                let spv = compile(&src, stage, &defines)
                    .map_err(|e| format!("shaders/{name} (DENOISE_FINAL 1):\n{e}"))?;
                let bytes: Vec<u8> = spv.iter().flat_map(|w| w.to_le_bytes()).collect();
                std::fs::write(out.join("denoise_final.frag.spv"), bytes)
                    .map_err(|e| e.to_string())?;
            }
            if name == "gbuffer.frag" {
                // The G-buffer pass with and without a specular attachment
                // (no specular material), an emission attachment (an
                // emissive material) and texture lookups (no texture):
                // gbuffer_SET.frag.spv, one digit for each.
                for variant in 0..8u32 {
                    let (specular, emissive, textured) =
                        (variant & 1, (variant >> 1) & 1, (variant >> 2) & 1);
                    let defines = [
                        ("SPECULAR".to_string(), specular.to_string()),
                        ("EMISSIVE".to_string(), emissive.to_string()),
                        ("TEXTURED".to_string(), textured.to_string()),
                    ];
                    let spv = compile(&src, stage, &defines).map_err(|e| {
                        format!(
                            "shaders/{name} (SPECULAR {specular}, EMISSIVE {emissive}, TEXTURED {textured}):\n{e}"
                        )
                    })?;
                    let bytes: Vec<u8> = spv.iter().flat_map(|w| w.to_le_bytes()).collect();
                    let file = format!("gbuffer_{specular}{emissive}{textured}.frag.spv");
                    std::fs::write(out.join(file), bytes).map_err(|e| e.to_string())?;
                }
            }
        }
    }
    Ok(())
}

/// The descriptor set of `layout.txt` a shader file declares (none: it
/// declares no resources).
fn set_of(name: &str) -> Option<&'static str> {
    match name {
        "lighting.frag" => Some("lighting"),
        "probe.frag" => Some("probe"),
        "gbuffer.frag" => Some("gbuffer"),
        "tonemap.frag" => Some("tonemap"),
        "denoise.frag" => Some("denoise"),
        "sh_project.comp" => Some("sh_project"),
        "sh_reduce.comp" => Some("sh_reduce"),
        "cube_from_equirect.comp" => Some("cube_from_equirect"),
        "prefilter.comp" => Some("prefilter"),
        "irradiance_map.comp" => Some("irradiance_map"),
        "dct_rows.comp" => Some("dct_rows"),
        "dct_cols.comp" => Some("dct_cols"),
        "block_means.comp" => Some("block_means"),
        "alias_sums.comp" => Some("alias_sums"),
        "alias_fixed.comp" => Some("alias_fixed"),
        "alias_prefix.comp" => Some("alias_prefix"),
        "alias_table.comp" => Some("alias_table"),
        _ => None,
    }
}

/// The shader declares exactly its set's bindings, numbers and kinds.
fn check_bindings(
    name: &str,
    module: &naga::Module,
    set: Option<&BindingSet>,
) -> Result<(), String> {
    let got = module_bindings(module).map_err(|e| format!("shaders/{name}: {e}"))?;
    let mut want: Vec<(u32, shader_compiler::BindingKind)> = set
        .map(|s| s.bindings.iter().map(|b| (b.1, b.2)).collect())
        .unwrap_or_default();
    want.sort_by_key(|b| b.0);
    if got != want {
        return Err(format!(
            "shaders/{name} declares bindings {got:?}, shaders/layout.txt's set {} lists {want:?}",
            set.map_or("(none)", |s| s.name.as_str())
        ));
    }
    Ok(())
}

/// Compiles a lighting entry point in enough variants that every GPU method
/// of the registry (with small parameters) appears, paired with
/// environment methods in turn, and every value of every frame define
/// (`FRAME_DEFINES`) appears at least once; each is checked by naga's
/// validator and its bindings against `set`.
fn validate_variants(
    name: &str,
    src: &Resolved,
    stage: naga::ShaderStage,
    set: &BindingSet,
) -> Result<(), String> {
    // Every kind's GPU methods; a chosen form (env-auto) has no shader: the
    // frame replaces it.
    let kinds: Vec<(&methods::Dispatch, Vec<&'static methods::Entry>)> = methods::DISPATCHES
        .iter()
        .map(|d| {
            let forms = d
                .table
                .iter()
                .filter(|e| e.gpu.is_some_and(|g| !g.is_chosen()))
                .collect();
            (d, forms)
        })
        .collect();
    let widest = methods::FRAME_DEFINES
        .iter()
        .map(|d| d.values.len())
        .max()
        .unwrap_or(1);
    let rounds = kinds
        .iter()
        .map(|(_, forms)| forms.len())
        .max()
        .unwrap_or(1)
        .max(2 * widest);
    let mut seen: Vec<Vec<bool>> = methods::FRAME_DEFINES
        .iter()
        .map(|d| vec![false; d.values.len()])
        .collect();
    for i in 0..rounds {
        // Two variants a round: kind k's method steps by k between them, so
        // that every method of every kind appears and the pairings vary.
        for j in 0..2 {
            let picked: Vec<(&methods::Dispatch, &methods::Entry)> = kinds
                .iter()
                .enumerate()
                .map(|(k, (d, forms))| (*d, forms[(i + j * k) % forms.len()]))
                .collect();
            let mut defines: Vec<(String, String)> = picked
                .iter()
                .map(|(d, e)| {
                    (
                        d.method_define.to_string(),
                        e.gpu.unwrap().define.to_string(),
                    )
                })
                .collect();
            // Each define steps through its values at its own rate, so
            // that the combinations vary as well.
            for (k, d) in methods::FRAME_DEFINES.iter().enumerate() {
                let v = (i / (1 + k % 3) + k + j) % d.values.len();
                seen[k][v] = true;
                defines.push((d.name.to_string(), d.values[v].to_string()));
            }
            for p in picked.iter().filter_map(|(_, e)| e.param) {
                if !defines.iter().any(|(n, _)| n == p.define) {
                    defines.push((p.define.to_string(), p.min.clamp(2, 4).to_string()));
                }
            }
            let (module, _) = compile_module(src, stage, &defines).map_err(|err| {
                let names: Vec<&str> = picked.iter().map(|(_, e)| e.name).collect();
                format!("shaders/{name} ({}):\n{err}", names.join(", "))
            })?;
            check_bindings(name, &module, Some(set))?;
        }
    }
    for (d, seen) in methods::FRAME_DEFINES.iter().zip(&seen) {
        if let Some(v) = seen.iter().position(|s| !s) {
            return Err(format!(
                "shaders/{name}: {} = {} was never validated",
                d.name, d.values[v]
            ));
        }
    }
    Ok(())
}
