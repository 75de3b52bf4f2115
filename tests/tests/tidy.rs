//! Tidy checks (rust-analyzer style): what the docs promise about the tree is true.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') && name != "out" {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

fn all_rust_files() -> Vec<PathBuf> {
    let mut v = Vec::new();
    for d in ["crates", "xtask", "tests"] {
        rust_files(&root().join(d), &mut v);
    }
    v
}

#[test]
fn every_rust_file_starts_with_a_module_doc() {
    let bad: Vec<_> = all_rust_files()
        .into_iter()
        .filter(|p| !std::fs::read_to_string(p).unwrap().starts_with("//!"))
        .collect();
    assert!(bad.is_empty(), "files without a leading //! line: {bad:?}");
}

#[test]
fn no_mul_add_or_fast_math() {
    for p in all_rust_files() {
        if p.ends_with("tidy.rs") {
            continue;
        }
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(!s.contains(".mul_add("), "{} uses mul_add", p.display());
    }
    for manifest in manifests() {
        let text = std::fs::read_to_string(&manifest).unwrap();
        assert!(
            !text.contains("fast-math"),
            "{} enables fast-math",
            manifest.display()
        );
    }
}

/// Every Cargo.toml of the workspace: the root's and each member's.
fn manifests() -> Vec<PathBuf> {
    let mut v = vec![
        root().join("Cargo.toml"),
        root().join("xtask/Cargo.toml"),
        root().join("tests/Cargo.toml"),
    ];
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let p = e.unwrap().path().join("Cargo.toml");
        if p.exists() {
            v.push(p);
        }
    }
    assert!(v.len() >= 11, "{v:?}");
    v
}

#[test]
fn only_raster_io_knows_file_formats() {
    // No other crate depends on a format library, nor names one in its code.
    let formats = ["image", "tobj", "toml", "serde", "exr", "png"];
    for manifest in manifests() {
        if manifest.ends_with("raster-io/Cargo.toml") || manifest == root().join("Cargo.toml") {
            continue;
        }
        let text = std::fs::read_to_string(&manifest).unwrap();
        for line in text.lines() {
            let name = line.split(['.', ' ', '=']).next().unwrap_or("");
            assert!(
                !formats.contains(&name),
                "{} depends on {name}: only raster-io knows file formats",
                manifest.display()
            );
        }
    }
    for p in all_rust_files() {
        let s = p.to_string_lossy();
        if s.contains("/raster-io/") || p.ends_with("tidy.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        for bad in ["tobj::", "image::", "toml::", "serde::"] {
            assert!(!names_path(&text, bad), "{} uses {bad}", p.display());
        }
    }
}

/// True when `text` has `path` not as the tail of a longer name (`visibility_image::` is
/// not `image::`).
fn names_path(text: &str, path: &str) -> bool {
    text.match_indices(path).any(|(i, _)| {
        text[..i]
            .chars()
            .next_back()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
    })
}

#[test]
fn architecture_md_names_only_paths_that_exist() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut checked = 0;
    let mut section = String::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("### `") {
            section = h.trim_end_matches('`').to_owned();
        }
        for (i, part) in line.split('`').enumerate() {
            if i % 2 == 0 || !(part.ends_with(".rs") || part.ends_with('/')) || part.contains(' ') {
                continue;
            }
            let direct = root().join(part);
            let under_section = root().join(&section).join(part);
            let under_src = root().join(&section).join("src").join(part);
            assert!(
                direct.exists() || under_section.exists() || under_src.exists(),
                "ARCHITECTURE.md names `{part}` (section {section}), which does not exist"
            );
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} paths checked");
}

fn dependencies(krate: &str) -> String {
    std::fs::read_to_string(root().join("crates").join(krate).join("Cargo.toml")).unwrap()
}

#[test]
fn visibility_crates_do_not_depend_on_each_other() {
    let crates = [
        "visibility-object",
        "visibility-list-priority",
        "visibility-image",
    ];
    for a in crates {
        let manifest = dependencies(a);
        let deps = manifest.split("[dev-dependencies]").next().unwrap();
        for b in crates {
            if a != b {
                assert!(
                    !deps.contains(&format!("{b}.workspace")) && !deps.contains(&format!("{b} =")),
                    "{a} depends on {b}"
                );
            }
        }
    }
}

#[test]
fn one_glam_in_the_lock_file() {
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).unwrap();
    let n = lock.matches("name = \"glam\"").count();
    assert_eq!(n, 1, "Cargo.lock holds {n} glam versions");
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    let cmd = readme
        .lines()
        .find(|l| l.starts_with("cargo test"))
        .expect("README has a test command")
        .split('#')
        .next()
        .unwrap()
        .trim();
    assert!(
        ci.lines().any(|l| l.trim() == cmd),
        ".ci/run does not run `{cmd}`"
    );
}

#[test]
fn no_crate_but_xtask_prints() {
    for p in all_rust_files() {
        let s = p.to_string_lossy();
        if !s.contains("/crates/")
            || s.contains("/benches/")
            || s.contains("/tests/")
            || s.contains("/examples/")
        {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        for bad in [
            "println!",
            "eprintln!",
            "print!(",
            "std::fs::",
            "stdout()",
            "stderr()",
            "io::Write",
        ] {
            let allowed = bad == "std::fs::" && (s.contains("raster-io") || s.contains("testkit"));
            assert!(
                allowed || !text.contains(bad),
                "{} contains {bad}",
                p.display()
            );
        }
    }
}

/// The library crates: every member under `crates/`.
fn library_crates() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").exists())
        .collect();
    v.sort();
    v
}

#[test]
fn every_library_crate_is_a_package_of_its_own() {
    let ws = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    for dir in library_crates() {
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        for key in [
            "description = ",
            "readme = \"README.md\"",
            "keywords = ",
            "categories = ",
            "documentation = ",
            "include = ",
        ] {
            assert!(manifest.contains(key), "{name}: Cargo.toml lacks `{key}`");
        }
        assert!(
            !manifest.contains("publish = false"),
            "{name} is a library crate"
        );
        // Names another project holds on crates.io cannot be published (testkit's is
        // `realism-testkit`; the workspace still depends on it as `testkit`).
        const TAKEN: &[&str] = &["testkit"];
        for taken in TAKEN {
            assert!(
                !manifest.contains(&format!("name = \"{taken}\"")),
                "{name}: the package name `{taken}` is taken on crates.io"
            );
        }
        let dep = ws
            .lines()
            .find(|l| l.starts_with(&format!("{name} = ")))
            .unwrap_or_else(|| panic!("{name} is not in [workspace.dependencies]"));
        assert!(
            dep.contains("version = "),
            "{name}: no version on its path dependency"
        );
        let readme = std::fs::read_to_string(dir.join("README.md"))
            .unwrap_or_else(|_| panic!("{name} has no README.md"));
        assert!(readme.contains("```rust"), "{name}: README has no example");
        assert!(
            readme.contains("**Features:**"),
            "{name}: README says nothing of features"
        );
        let lib = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap();
        assert!(
            lib.contains("include_str!(\"../README.md\")"),
            "{name}: the README's example is not a doc test"
        );
        let examples: Vec<_> = std::fs::read_dir(dir.join("examples"))
            .unwrap_or_else(|_| panic!("{name} has no examples/"))
            .collect();
        assert!(!examples.is_empty(), "{name}: examples/ is empty");
    }
    assert!(!ws.contains("example.invalid"), "a placeholder repository");
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    for cmd in [
        "cargo package --workspace",
        "--examples",
        "--no-default-features",
    ] {
        assert!(ci.contains(cmd), ".ci/run does not run `{cmd}`");
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.contains("<!-- snippet:Cargo.toml -->")
            && readme.contains("<!-- snippet:main.rs -->")
    );
    assert!(
        root().join("RELEASING.md").exists() && root().join("scripts/try-packages.sh").exists()
    );
}
