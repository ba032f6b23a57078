//! Every Rust twin a shader's comments cite (`Twin: NAME in src/FILE.rs`,
//! `Twins: src/FILE.rs (NAME, NAME)`) exists: each cited file is there, and
//! each cited name is a `fn`, `struct`, `enum` or `const` of one of the
//! files the same citation names (of `src/` when it names none). A renamed
//! or removed twin fails here instead of leaving a shader pointing nowhere.

use std::fs;
use std::path::{Path, PathBuf};

/// The text of every comment block of `src`, each joined into one line.
fn comment_blocks(src: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut cur = String::new();
    for line in src.lines() {
        match line.trim_start().strip_prefix("//") {
            Some(text) => {
                cur.push(' ');
                cur.push_str(text.trim());
            }
            None if !cur.is_empty() => blocks.push(std::mem::take(&mut cur)),
            None => {}
        }
    }
    if !cur.is_empty() {
        blocks.push(cur);
    }
    blocks
}

/// The citations in a block: the text after each `Twin`/`Twins` marker up
/// to the end of its sentence (a period followed by a space, or the block's end).
fn citations(block: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = block;
    while let Some(i) = rest.find("Twin") {
        let after = &rest[i + 4..];
        let after = after.strip_prefix('s').unwrap_or(after);
        let Some(colon) = after.find(':').filter(|&c| c < 20) else {
            rest = after;
            continue;
        };
        let body = &after[colon + 1..];
        let end = body.find(". ").unwrap_or(body.len());
        out.push(body[..end].trim_end_matches('.').to_string());
        rest = &body[end..];
    }
    out
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Paths `src/...rs` and snake_case names (with an underscore: plain words
/// are prose) or `Type::name` paths in a citation.
fn cited(citation: &str) -> (Vec<String>, Vec<String>) {
    let mut paths = Vec::new();
    let mut names = Vec::new();
    for word in citation.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')') {
        let word = word.trim_matches(|c: char| c == '.' || c == ';' || c == '`');
        if word.starts_with("src/") && word.ends_with(".rs") {
            paths.push(word.to_string());
        } else if word.contains("::") {
            names.extend(word.split("::").map(str::to_string));
        } else if word.contains('_')
            && word.chars().all(is_ident_char)
            && word.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        {
            names.push(word.to_string());
        }
    }
    (paths, names)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn declares(src: &str, name: &str) -> bool {
    ["fn ", "struct ", "enum ", "const ", "trait ", "type "]
        .iter()
        .any(|kw| {
            src.match_indices(&format!("{kw}{name}")).any(|(i, m)| {
                let next = src[i + m.len()..].chars().next();
                !next.is_some_and(is_ident_char)
            })
        })
}

#[test]
fn every_twin_a_shader_cites_exists_in_rust() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all_src = Vec::new();
    rust_files(&root.join("src"), &mut all_src);
    let everything: String = all_src
        .iter()
        .map(|p| fs::read_to_string(p).unwrap())
        .collect();
    let mut shaders = Vec::new();
    for dir in ["shaders", "shaders/inc"] {
        for e in fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension()
                .is_some_and(|x| ["glsl", "frag", "vert", "comp"].contains(&x.to_str().unwrap()))
            {
                shaders.push(p);
            }
        }
    }
    let mut checked = 0;
    let mut missing = Vec::new();
    for shader in &shaders {
        let text = fs::read_to_string(shader).unwrap();
        for block in comment_blocks(&text) {
            for c in citations(&block) {
                let (paths, names) = cited(&c);
                let mut sources = Vec::new();
                for p in &paths {
                    match fs::read_to_string(root.join(p)) {
                        Ok(s) => sources.push(s),
                        Err(_) => missing.push(format!("{}: file {p}", shader.display())),
                    }
                }
                let haystack = if sources.is_empty() {
                    everything.clone()
                } else {
                    sources.concat()
                };
                for n in &names {
                    checked += 1;
                    if !declares(&haystack, n) {
                        missing.push(format!("{}: {n} (cited in \"{c}\")", shader.display()));
                    }
                }
                checked += paths.len();
            }
        }
    }
    // The shaders cite dozens of twins; far fewer means the parser broke.
    assert!(checked >= 40, "only {checked} citations parsed");
    assert!(
        missing.is_empty(),
        "twins cited but absent:\n{}",
        missing.join("\n")
    );
}
