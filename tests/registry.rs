//! The method registry is the one list of methods: the method tables of
//! docs/methods.md and `eval --help` name exactly its methods (a method added to the
//! registry without documentation, or documented without existing, fails).

use closedlight::methods::{
    AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, SHADOW_METHODS, TEXTURED_METHODS,
};
use std::collections::BTreeSet;
use std::process::Command;

/// Method names in the first column of docs/methods.md's Markdown tables in the
/// section headed `heading` (up to the next `## `): backticked, `a-x|y`
/// expanded to `a-x`, `a-y`, a `:K` parameter dropped.
fn readme_names(heading: &str) -> BTreeSet<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/methods.md"))
        .expect("docs/methods.md");
    let start = readme.find(heading).expect("section");
    let section = &readme[start + heading.len()..];
    let section = &section[..section.find("\n## ").unwrap_or(section.len())];
    let mut names = BTreeSet::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split(" | ").next().unwrap_or("");
        for cell in first.split('`').skip(1).step_by(2) {
            let base = cell.split(':').next().unwrap();
            match base.split_once('|') {
                Some((head, alt)) => {
                    names.insert(head.to_string());
                    let stem = head.rsplit_once('-').map_or("", |(s, _)| s);
                    names.insert(format!("{stem}-{alt}"));
                }
                None => {
                    names.insert(base.to_string());
                }
            }
        }
    }
    names
}

fn registry(table: &[closedlight::methods::Entry]) -> BTreeSet<String> {
    table
        .iter()
        .filter(|e| e.cpu)
        .map(|e| e.name.to_string())
        .collect()
}

#[test]
fn the_methods_doc_tables_list_exactly_the_registry() {
    assert_eq!(readme_names("## Methods"), registry(AREA_METHODS));
    assert_eq!(readme_names("## Environments"), registry(ENV_METHODS));
    assert_eq!(
        readme_names("## Glossy environments"),
        registry(ENV_PHONG_METHODS)
    );
    assert_eq!(
        readme_names("## Textured lights"),
        registry(TEXTURED_METHODS)
    );
    assert_eq!(readme_names("## Shadows"), registry(SHADOW_METHODS));
}

#[test]
fn eval_help_names_every_method() {
    let out = Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args(["eval", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    for e in AREA_METHODS
        .iter()
        .chain(ENV_METHODS)
        .chain(ENV_PHONG_METHODS)
        .chain(TEXTURED_METHODS)
        .filter(|e| e.cpu)
    {
        assert!(
            help.contains(&closedlight::methods::pattern(e)),
            "{} missing from eval --help",
            e.name
        );
    }
}

#[test]
fn the_methods_doc_holds_the_techniques_stated_gpu_bounds() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/methods.md"))
        .expect("docs/methods.md");
    let table = closedlight::technique::bounds::bounds_table();
    assert!(
        doc.contains(&table),
        "docs/methods.md's \"GPU bounds\" table differs from the techniques' bounds; it is:\n{table}"
    );
}
