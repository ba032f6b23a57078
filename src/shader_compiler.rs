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
    compile_module(src, stage, defines).map(|(_, spv)| spv)
}

/// [`compile`], with the parsed module (for [`module_bindings`]).
pub fn compile_module(
    src: &Resolved,
    stage: naga::ShaderStage,
    defines: &[(String, String)],
) -> Result<(naga::Module, Vec<u32>), String> {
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
    let spv = naga::back::spv::write_vec(&module, &info, &spv_options, Some(&pipeline))
        .map_err(|e| format!("SPIR-V writer: {e}"))?;
    Ok((module, spv))
}

/// What one descriptor binding holds, as the shaders declare it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// A storage buffer (`buffer` block).
    Storage,
    /// A sampled 2D image (`texture2D`).
    Texture,
    /// A sampled 2D array image (`texture2DArray`).
    TextureArray,
    /// A sampler.
    Sampler,
}

impl BindingKind {
    fn parse(word: &str) -> Option<BindingKind> {
        Some(match word {
            "storage" => BindingKind::Storage,
            "texture" => BindingKind::Texture,
            "texture_array" => BindingKind::TextureArray,
            "sampler" => BindingKind::Sampler,
            _ => return None,
        })
    }
    /// Its Rust path, for generated code.
    pub fn rust(self) -> &'static str {
        match self {
            BindingKind::Storage => "BindingKind::Storage",
            BindingKind::Texture => "BindingKind::Texture",
            BindingKind::TextureArray => "BindingKind::TextureArray",
            BindingKind::Sampler => "BindingKind::Sampler",
        }
    }
}

/// One descriptor set of `layout.txt`: its name and its bindings
/// (`B_NAME`, number, kind) in order.
#[derive(Clone, Debug)]
pub struct BindingSet {
    pub name: String,
    pub bindings: Vec<(String, u32, BindingKind)>,
}

/// `layout.txt`: constants (`NAME VALUE`, bindings among them) and the
/// descriptor sets (`set NAME`, then `B_NAME VALUE KIND` lines).
#[derive(Clone, Debug, Default)]
pub struct Layout {
    pub constants: Vec<(String, u32)>,
    pub sets: Vec<BindingSet>,
}

/// Parses `layout.txt` (`#` comments): `NAME VALUE` constants, and
/// descriptor sets, each a `set NAME` line followed by its bindings as
/// `B_NAME VALUE KIND` (`storage`, `texture`, `texture_array`, `sampler`);
/// a binding is a constant too. The one source of binding numbers and
/// limits shared by the shaders and the Rust side.
pub fn parse_layout(text: &str) -> Result<Layout, String> {
    let mut out = Layout::default();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let at = || format!("layout.txt:{}", i + 1);
        match words[..] {
            ["set", name] => out.sets.push(BindingSet {
                name: name.to_string(),
                bindings: Vec::new(),
            }),
            [name, value, kind] => {
                let kind = BindingKind::parse(kind).ok_or_else(|| {
                    format!(
                        "{}: `{kind}` is not storage, texture, texture_array or sampler",
                        at()
                    )
                })?;
                let value: u32 = value
                    .parse()
                    .map_err(|_| format!("{}: `{value}` is not an integer", at()))?;
                let set = out
                    .sets
                    .last_mut()
                    .ok_or_else(|| format!("{}: a binding before any `set NAME` line", at()))?;
                if set.bindings.iter().any(|b| b.1 == value) {
                    return Err(format!(
                        "{}: binding {value} twice in set {}",
                        at(),
                        set.name
                    ));
                }
                set.bindings.push((name.to_string(), value, kind));
                // A binding another set shares (the probe's) is one constant.
                match out.constants.iter().find(|c| c.0 == name) {
                    Some(c) if c.1 != value => {
                        return Err(format!("{}: {name} is {} elsewhere", at(), c.1));
                    }
                    Some(_) => {}
                    None => out.constants.push((name.to_string(), value)),
                }
            }
            [name, value] => {
                let value: u32 = value
                    .parse()
                    .map_err(|_| format!("{}: `{value}` is not an integer", at()))?;
                out.constants.push((name.to_string(), value));
            }
            _ => {
                return Err(format!(
                    "{}: expected `NAME VALUE`, `NAME VALUE KIND` or `set NAME`",
                    at()
                ));
            }
        }
    }
    Ok(out)
}

/// The GLSL form of the layout: `#define NAME VALUE` lines.
pub fn layout_glsl(layout: &Layout) -> String {
    let mut s = String::from("// Generated by build.rs from shaders/layout.txt. Do not edit.\n");
    for (k, v) in &layout.constants {
        s += &format!("#define {k} {v}\n");
    }
    s
}

/// `B_GBUF_NORMAL` as a Rust variant name, `GbufNormal`.
fn variant_name(define: &str) -> String {
    define
        .trim_start_matches("B_")
        .split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + &c.as_str().to_ascii_lowercase())
                .unwrap_or_default()
        })
        .collect()
}

/// The Rust form of the layout: `pub const NAME: u32` for every constant,
/// and for each set an enum of its bindings (`LightingBinding`) with
/// `ALL`, `binding()` and `kind()`, so that a binding added to
/// `layout.txt` is a compile error wherever a set is written.
pub fn layout_rust(layout: &Layout) -> String {
    let mut rs = String::from("// Generated by build.rs from shaders/layout.txt. Do not edit.\n");
    for (k, v) in &layout.constants {
        rs += &format!("pub const {k}: u32 = {v};\n");
    }
    for set in &layout.sets {
        let ty = variant_name(&format!("B_{}", set.name)) + "Binding";
        let names: Vec<String> = set.bindings.iter().map(|b| variant_name(&b.0)).collect();
        rs += &format!(
            "/// The bindings of descriptor set `{}` (shaders/layout.txt).\n#[derive(Clone, Copy, Debug, PartialEq, Eq)]\npub enum {ty} {{\n",
            set.name
        );
        for (n, b) in names.iter().zip(&set.bindings) {
            rs += &format!("    /// `{}`\n    {n},\n", b.0);
        }
        rs += "}\n";
        rs += &format!(
            "impl {ty} {{\n    pub const ALL: [{ty}; {}] = [",
            names.len()
        );
        rs += &names
            .iter()
            .map(|n| format!("{ty}::{n}"))
            .collect::<Vec<_>>()
            .join(", ");
        rs += "];\n    pub const fn binding(self) -> u32 {\n        match self {\n";
        for (n, b) in names.iter().zip(&set.bindings) {
            rs += &format!("            {ty}::{n} => {},\n", b.1);
        }
        rs += "        }\n    }\n    pub const fn kind(self) -> BindingKind {\n        match self {\n";
        for (n, b) in names.iter().zip(&set.bindings) {
            rs += &format!("            {ty}::{n} => {},\n", b.2.rust());
        }
        rs += "        }\n    }\n}\n";
    }
    rs
}

/// The resource bindings a shader module declares in descriptor set 0:
/// (binding, kind), sorted; an error for a kind the table has no name for.
pub fn module_bindings(module: &naga::Module) -> Result<Vec<(u32, BindingKind)>, String> {
    let mut out = Vec::new();
    for (_, var) in module.global_variables.iter() {
        let Some(rb) = &var.binding else { continue };
        if rb.group != 0 {
            return Err(format!(
                "binding {} is in set {}, not 0",
                rb.binding, rb.group
            ));
        }
        let kind = match (&module.types[var.ty].inner, var.space) {
            (_, naga::AddressSpace::Storage { .. }) => BindingKind::Storage,
            (naga::TypeInner::Sampler { .. }, _) => BindingKind::Sampler,
            (naga::TypeInner::Image { arrayed: false, .. }, _) => BindingKind::Texture,
            (naga::TypeInner::Image { arrayed: true, .. }, _) => BindingKind::TextureArray,
            (t, space) => {
                return Err(format!(
                    "binding {}: {t:?} in {space:?} has no kind in layout.txt",
                    rb.binding
                ));
            }
        };
        out.push((rb.binding, kind));
    }
    out.sort_by_key(|b| b.0);
    Ok(out)
}
