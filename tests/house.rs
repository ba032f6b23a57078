//! The shape of the source tree, checked: the top-level modules of `src/`
//! import one another without a cycle (from `crate::` paths, comments left
//! out; production code and the code with its `#[cfg(test)]` parts each),
//! each uses only the modules README.md's "Where things are" lists below
//! it, no source file is longer than 750 lines (600 is the aim), and that
//! map names every top-level module and every technique directory. A module that needs something of one above it moves that
//! thing down into a leaf instead.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `text` without `//` and `/* */` comments (string contents are kept:
/// a `crate::` path in a string is rare enough to count).
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i += 2;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The top-level module names `text` reaches by `crate::NAME` or
/// `use crate::{NAME, ...}`.
fn crate_uses(text: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + 7..];
        if let Some(group) = after.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for part in group[..end].split(',') {
                let name: String = part.trim().chars().take_while(|&c| is_ident(c)).collect();
                names.insert(name);
            }
        } else {
            names.insert(after.chars().take_while(|&c| is_ident(c)).collect());
        }
        rest = after;
    }
    names
}

/// Module -> the modules it uses (with the tests' code or without).
fn module_graph(with_tests: bool) -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(ROOT).join("src");
    let mut mods = BTreeMap::new();
    for e in fs::read_dir(&src).unwrap().flatten() {
        let name = e
            .file_name()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if !["main", "lib", "bin"].contains(&name.as_str()) {
            mods.insert(name, e.path());
        }
    }
    let names: BTreeSet<String> = mods.keys().cloned().collect();
    let mut graph = BTreeMap::new();
    for (m, path) in &mods {
        let files = if path.is_dir() {
            rust_files(path)
        } else {
            vec![path.clone()]
        };
        let mut edges = BTreeSet::new();
        for f in files {
            let text = strip_comments(&fs::read_to_string(&f).unwrap());
            let part = if with_tests {
                &text[..]
            } else {
                text.split("#[cfg(test)]").next().unwrap()
            };
            edges.extend(
                crate_uses(part)
                    .into_iter()
                    .filter(|t| t != m && names.contains(t)),
            );
        }
        graph.insert(m.clone(), edges);
    }
    graph
}

/// A cycle of `graph` as a path `a -> b -> ... -> a`, if it has one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    // 0: unvisited, 1: on the stack, 2: done.
    fn visit(
        v: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        stack.push(v.to_string());
        for w in &g[v] {
            match state.get(w).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|x| x == w).unwrap();
                    let mut c = stack[at..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(w, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if state.get(v).copied().unwrap_or(0) == 0
            && let Some(c) = visit(v, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(k, v)| (k.into(), v.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(find_cycle(&g).unwrap(), ["a", "b", "c", "a"]);
    assert_eq!(
        crate_uses("use crate::{env::X, shading};\nlet x = crate::bvh::Bvh;"),
        ["bvh", "env", "shading"].map(String::from).into()
    );
}

#[test]
fn top_level_modules_have_no_cycle() {
    for with_tests in [false, true] {
        let g = module_graph(with_tests);
        assert!(g.len() > 10, "found only {:?}", g.keys());
        if let Some(c) = find_cycle(&g) {
            panic!(
                "module cycle ({}): {}",
                if with_tests {
                    "with the tests' code"
                } else {
                    "production code"
                },
                c.join(" -> ")
            );
        }
    }
}

/// The top-level modules in the order README.md's "Where things are"
/// lists them (`src/NAME`; the binary's line names `cli.rs` too).
fn readme_order() -> Vec<String> {
    let readme = fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap();
    let start = readme.find("## Where things are").expect("README's map");
    let map = &readme[start..];
    let map = &map[..map[3..].find("\n## ").map_or(map.len(), |i| i + 3)];
    let mut order: Vec<String> = Vec::new();
    for line in map.lines() {
        let Some(rest) = line.strip_prefix("    src/") else {
            continue;
        };
        let name: String = rest.chars().take_while(|&c| is_ident(c)).collect();
        if !order.contains(&name) {
            order.push(name.clone());
        }
        if name == "main" {
            order.push("cli".into());
        }
    }
    order
}

#[test]
fn every_module_uses_only_those_the_readme_lists_below_it() {
    let order = readme_order();
    let pos = |m: &str| order.iter().position(|x| x == m);
    for (m, uses) in module_graph(true) {
        let at = pos(&m).unwrap_or_else(|| panic!("README's map lacks src/{m}"));
        for u in uses {
            let below = pos(&u).unwrap_or_else(|| panic!("README's map lacks src/{u}"));
            assert!(
                below > at,
                "{m} uses {u}, which README's map lists above it: move the shared part down"
            );
        }
    }
}

#[test]
fn no_source_file_is_over_750_lines() {
    let mut files = rust_files(&Path::new(ROOT).join("src"));
    for e in fs::read_dir(Path::new(ROOT).join("shaders/inc"))
        .unwrap()
        .flatten()
    {
        files.push(e.path());
    }
    for f in files {
        let n = fs::read_to_string(&f).unwrap().lines().count();
        assert!(n <= 750, "{} has {n} lines", f.display());
    }
}

#[test]
fn the_readme_map_names_every_module_and_technique_directory() {
    let readme = fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap();
    let start = readme.find("## Where things are").expect("README's map");
    let map = &readme[start..];
    let map = &map[..map[3..].find("\n## ").map_or(map.len(), |i| i + 3)];
    let mut wanted = Vec::new();
    for e in fs::read_dir(Path::new(ROOT).join("src")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        wanted.push(if e.path().is_dir() {
            format!("src/{name}/")
        } else {
            name
        });
    }
    for e in fs::read_dir(Path::new(ROOT).join("src/technique"))
        .unwrap()
        .flatten()
    {
        if e.path().is_dir() {
            wanted.push(format!("{}/", e.file_name().to_string_lossy()));
        }
    }
    for w in wanted {
        assert!(map.contains(&w), "README's \"Where things are\" lacks {w}");
    }
    assert!(
        readme.lines().count() <= 200,
        "README.md is a map: at most 200 lines"
    );
}

/// Every place in `src/` outside the registry (`src/methods/`) and the
/// technique files (`src/technique/`) that names a method: a handle's
/// variant (`AreaMethod::PhongExact`, in a match or a hand list) or a
/// string literal that is a registry name (`"phong-exact"`, `"env-dct:{k}"`;
/// `none`, the frame setting, is not a method). Comments are left out.
fn method_knowledge() -> Vec<String> {
    use closedlight::methods::{
        AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, SHADOW_METHODS, TEXTURED_METHODS,
    };
    let names: BTreeSet<&str> = [
        AREA_METHODS,
        ENV_METHODS,
        ENV_PHONG_METHODS,
        TEXTURED_METHODS,
        SHADOW_METHODS,
    ]
    .iter()
    .flat_map(|t| t.iter().map(|e| e.name))
    .filter(|n| *n != closedlight::methods::NONE_NAME)
    .collect();
    let handles = [
        "AreaMethod",
        "EnvMethod",
        "EnvPhongMethod",
        "TexturedMethod",
        "Shadows",
    ];
    let src = Path::new(ROOT).join("src");
    let mut hits = Vec::new();
    for f in rust_files(&src) {
        let rel = f.strip_prefix(ROOT).unwrap().display().to_string();
        if rel.starts_with("src/technique/") || rel.starts_with("src/methods/") {
            continue;
        }
        let text = strip_comments(&fs::read_to_string(&f).unwrap());
        for (i, line) in text.lines().enumerate() {
            for h in handles {
                let pat = format!("{h}::");
                for (at, _) in line.match_indices(&pat) {
                    let before = line[..at].chars().next_back();
                    let next = line[at + pat.len()..].chars().next();
                    if !before.is_some_and(is_ident) && next.is_some_and(|c| c.is_ascii_uppercase())
                    {
                        hits.push(format!("{rel}:{}: {}", i + 1, line.trim()));
                    }
                }
            }
            let quoted: Vec<(usize, &str)> = line.match_indices('"').collect();
            for w in quoted.windows(2) {
                let (a, b) = (w[0].0, w[1].0);
                if line[..a].ends_with('\\') {
                    continue;
                }
                let lit = &line[a + 1..b];
                let (name, param) = lit.split_once(':').unwrap_or((lit, ""));
                let param_like = param
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "{}._".contains(c));
                if names.contains(name) && param_like {
                    hits.push(format!("{rel}:{}: {}", i + 1, line.trim()));
                }
            }
        }
    }
    hits.dedup();
    hits
}

/// The reports whose subject is named methods, each with what it studies:
/// the rows they choose are the study, not a decision the registry should
/// make. Every other file asks the handle, a technique or the registry; a
/// file here that no longer names a method must leave the list.
const STUDIES: &[(&str, &str)] = &[
    (
        "src/report/gpu_error/paper.rs",
        "the paper's figures: its models and DCT against its Monte Carlo truth",
    ),
    (
        "src/report/gpu_error/verdicts.rs",
        "the verdicts on the paper's claims, by the methods they are about",
    ),
    (
        "src/report/env.rs",
        "the budget study: env-dct-auto and env-auto beside the full DCT",
    ),
    (
        "src/report/gpu_error/scenes.rs",
        "the shadow panel's fixed map shading (env-dct:8)",
    ),
    (
        "src/report/denoise.rs",
        "the ratio's filter on rt:N against rt:256 and the unshadowed frame",
    ),
    (
        "src/report/dynamic_env.rs",
        "the changing map: each environment method's precompute beside its shading",
    ),
    (
        "src/report/gpu_error/picture.rs",
        "the picture panel: samples x rt:N x the filter, and one cheaper method a term",
    ),
];

#[test]
fn no_method_is_named_outside_the_registry_and_the_technique_files() {
    let hits = method_knowledge();
    let study = |h: &&String| STUDIES.iter().any(|(f, _)| h.starts_with(&format!("{f}:")));
    let outside: Vec<&String> = hits.iter().filter(|h| !study(h)).collect();
    assert!(
        outside.is_empty(),
        "{} places name a method (ask the handle, a technique or the registry instead):\n{}",
        outside.len(),
        outside
            .iter()
            .map(|h| h.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    for (f, what) in STUDIES {
        assert!(
            hits.iter().any(|h| h.starts_with(&format!("{f}:"))),
            "{f} ({what}) names no method now: remove it from STUDIES"
        );
    }
}
