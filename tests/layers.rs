//! docs/ARCHITECTURE.md's layer table as a test: a module of the library
//! imports (names `crate::LAYER`) only the layers its row allows. The
//! imports that the table forbids and the tree still has are listed in
//! [`KNOWN`], each with the place it is in, so that a new one fails here
//! and a removed one must be struck from the list.

use std::collections::BTreeSet;
use std::path::Path;

/// Each layer and the layers it may import (docs/ARCHITECTURE.md).
const ALLOWED: &[(&str, &[&str])] = &[
    ("model", &[]),
    ("integrate", &["model"]),
    ("analysis", &["model", "integrate"]),
    ("sweep", &["model", "integrate", "analysis"]),
    ("backend", &["model", "integrate", "analysis", "sweep"]),
    (
        "output",
        &["model", "integrate", "analysis", "sweep", "backend"],
    ),
    (
        "job",
        &[
            "model",
            "integrate",
            "analysis",
            "sweep",
            "backend",
            "output",
        ],
    ),
    ("paper", &["model", "sweep", "analysis"]),
];

/// Forbidden imports still in the tree (issue 23, item 3): (file, layer).
const KNOWN: &[(&str, &str)] = &[];

/// `crate::LAYER` names in `text`.
fn layers_named(text: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for (at, _) in text.match_indices("crate::") {
        let name: String = text[at + "crate::".len()..]
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || *c == '_')
            .collect();
        found.insert(name);
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source tree") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_library_module_imports_only_the_layers_its_row_allows() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let layers: BTreeSet<&str> = ALLOWED.iter().map(|(l, _)| *l).collect();
    let mut violations = BTreeSet::new();
    for (layer, allowed) in ALLOWED {
        let mut files = Vec::new();
        rust_files(&root.join("src").join(layer), &mut files);
        assert!(!files.is_empty(), "src/{layer} holds Rust files");
        for file in files {
            let text = std::fs::read_to_string(&file).expect("UTF-8 source");
            let relative = file
                .strip_prefix(root)
                .expect("under the root")
                .to_string_lossy()
                .replace('\\', "/");
            for named in layers_named(&text) {
                let is_layer = layers.contains(named.as_str());
                if is_layer && named != *layer && !allowed.contains(&named.as_str()) {
                    violations.insert((relative.clone(), named));
                }
            }
        }
    }
    let known: BTreeSet<(String, String)> = KNOWN
        .iter()
        .map(|(f, l)| (f.to_string(), l.to_string()))
        .collect();
    let new: Vec<_> = violations.difference(&known).collect();
    assert!(
        new.is_empty(),
        "imports the layer table forbids (docs/ARCHITECTURE.md): {new:?}"
    );
    let gone: Vec<_> = known.difference(&violations).collect();
    assert!(
        gone.is_empty(),
        "fixed, so strike them from KNOWN: {gone:?}"
    );
}

#[test]
fn the_scan_finds_a_forbidden_import() {
    let named = layers_named("use crate::output::OutputError;\nlet x = crate::sweep::keys::SPEED;");
    assert_eq!(
        named,
        BTreeSet::from(["output".to_string(), "sweep".to_string()])
    );
}

#[test]
fn the_library_reads_no_environment_variable() {
    // The edges (src/main.rs, src/cli/, src/commands/, the Python package)
    // fill option structs from the environment; the library takes them.
    // The one read of the process's arguments is the lock file's holder
    // description (not provenance, which is passed in).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut readers = Vec::new();
    for (layer, _) in ALLOWED {
        let mut files = Vec::new();
        rust_files(&root.join("src").join(layer), &mut files);
        for file in files {
            let text = std::fs::read_to_string(&file).expect("UTF-8 source");
            let relative = file
                .strip_prefix(root)
                .expect("under the root")
                .to_path_buf();
            for needle in ["env::var(", "env::var_os(", "env::vars(", "env::args"] {
                let allowed = needle == "env::args" && relative.ends_with("output/recorder.rs");
                if text.contains(needle) && !allowed {
                    readers.push(format!("{} ({needle})", relative.display()));
                }
            }
        }
    }
    assert!(readers.is_empty(), "the library reads: {readers:?}");
}
