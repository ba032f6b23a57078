//! GLSL to SPIR-V through naga, shared by `build.rs` (every shader, at build
//! time) and the renderer (the lighting pass's variants, at run time).
//!
//! naga's GLSL front end has no `#include`, so [`resolve_includes`] splices
//! `#include "inc/..."` lines itself (each file once) and keeps a line map,
//! so that a diagnostic names the original file and line.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

/// A shader source with its includes spliced in.
#[derive(Clone, Debug)]
pub struct Resolved {
    pub text: String,
    /// For line `i` of `text` (0-based): its file and 1-based line.
    pub lines: Vec<(String, usize)>,
    /// Every file read (for `cargo:rerun-if-changed`).
    pub files: Vec<PathBuf>,
}

impl Resolved {
    /// `file:line` of 1-based line `n` of the resolved text.
    pub fn origin(&self, n: usize) -> String {
        match self.lines.get(n.wrapping_sub(1)) {
            Some((f, l)) => format!("{f}:{l}"),
            None => format!("<resolved>:{n}"),
        }
    }
}

/// Reads `root/name` and splices its includes, relative to `root`.
/// `virtual_files` are includes that exist only in memory (generated code).
pub fn resolve_includes(
    root: &Path,
    name: &str,
    virtual_files: &BTreeMap<String, String>,
) -> Result<Resolved, String> {
    let mut out = Resolved {
        text: String::new(),
        lines: Vec::new(),
        files: Vec::new(),
    };
    let mut seen = HashSet::new();
    splice(root, name, virtual_files, &mut seen, &mut out, 0)?;
    Ok(out)
}

fn splice(
    root: &Path,
    name: &str,
    virtual_files: &BTreeMap<String, String>,
    seen: &mut HashSet<String>,
    out: &mut Resolved,
    depth: usize,
) -> Result<(), String> {
    if depth > 16 {
        return Err(format!("{name}: includes nested deeper than 16"));
    }
    if !seen.insert(name.to_string()) {
        return Ok(());
    }
    let text = match virtual_files.get(name) {
        Some(t) => t.clone(),
        None => {
            let path = root.join(name);
            out.files.push(path.clone());
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?
        }
    };
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix("#include") {
            let inc = rest.trim();
            let inc = inc
                .strip_prefix('"')
                .and_then(|s| s.strip_suffix('"'))
                .ok_or_else(|| format!("{name}:{}: #include needs a \"quoted\" path", i + 1))?;
            splice(root, inc, virtual_files, seen, out, depth + 1)?;
            continue;
        }
        out.text.push_str(line);
        out.text.push('\n');
        out.lines.push((name.to_string(), i + 1));
    }
    Ok(())
}

/// Shader stage of a file name (`.vert`, `.frag`, `.comp`).
pub fn stage_of(name: &str) -> Option<naga::ShaderStage> {
    match Path::new(name).extension()?.to_str()? {
        "vert" => Some(naga::ShaderStage::Vertex),
        "frag" => Some(naga::ShaderStage::Fragment),
        "comp" => Some(naga::ShaderStage::Compute),
        _ => None,
    }
}

/// Parses, validates and writes SPIR-V. `defines` go to naga's preprocessor.
/// Errors carry naga's full diagnostic and the original file and line.
pub fn compile(
    src: &Resolved,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
) -> Result<Vec<u32>, String> {
    let mut options = naga::front::glsl::Options::from(stage);
    for (k, v) in defines {
        options.defines.insert(k.clone(), v.clone());
    }
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, &src.text)
        .map_err(|e| {
            let at: Vec<String> = e
                .errors
                .iter()
                .filter_map(|er| er.location(&src.text))
                .map(|loc| src.origin(loc.line_number as usize))
                .collect();
            format!("{}\nat {}", e.emit_to_string(&src.text), at.join(", "))
        })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| {
        let at = e
            .spans()
            .next()
            .map(|(span, _)| src.origin(span.location(&src.text).line_number as usize))
            .unwrap_or_default();
        format!("{}\nat {at}", e.emit_to_string(&src.text))
    })?;
    let mut spv_options = naga::back::spv::Options {
        lang_version: (1, 3),
        ..Default::default()
    };
    // Vulkan's clip space as written in the shaders: no Y flip by naga.
    spv_options
        .flags
        .remove(naga::back::spv::WriterFlags::ADJUST_COORDINATE_SPACE);
    spv_options.force_loop_bounding = false;
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: stage,
        entry_point: "main".into(),
    };
    naga::back::spv::write_vec(&module, &info, &spv_options, Some(&pipeline))
        .map_err(|e| format!("SPIR-V writer: {e}"))
}

/// Parses `layout.txt` lines `NAME VALUE` (`#` comments): the one source of
/// binding numbers and shared constants.
pub fn parse_layout(text: &str) -> Result<Vec<(String, u32)>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut it = line.split_whitespace();
        let (Some(name), Some(value), None) = (it.next(), it.next(), it.next()) else {
            return Err(format!("layout.txt:{}: expected `NAME VALUE`", i + 1));
        };
        let value: u32 = value
            .parse()
            .map_err(|_| format!("layout.txt:{}: `{value}` is not an integer", i + 1))?;
        out.push((name.to_string(), value));
    }
    Ok(out)
}

/// The GLSL form of the layout: `#define NAME VALUE` lines.
pub fn layout_glsl(layout: &[(String, u32)]) -> String {
    let mut s = String::from("// Generated by build.rs from shaders/layout.txt. Do not edit.\n");
    for (k, v) in layout {
        s += &format!("#define {k} {v}\n");
    }
    s
}
