//! Structure checks (tidy style): the file-level import graph of every crate has no circle,
//! and raster-core's layers import only downward (ARCHITECTURE.md, "Layers").
//!
//! The graph: file A → file B when A names a path `crate::…` or `super::…` (in a `use` or
//! inline, outside comments and strings) that resolves to B, the deepest module file the
//! path's segments reach, and parent → child for every `mod child;`. A path through a
//! module's re-exports resolves to that module's file, so a child that imports through its
//! parent's `pub use` closes a circle: files import one another directly. `super::` inside
//! an inline module (`mod tests { use super::*; }`) that stays in its own file is no edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The text with comments, string and char literals blanked (same length, newlines kept).
fn strip(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |out: &mut String, c: char| out.push(if c == '\n' { '\n' } else { ' ' });
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                blank(&mut out, b[i]);
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, b[i]);
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('#') || next == Some('"')) && !ident_before(&b, i) {
            // Raw string r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &b[i..j.min(b.len())] {
                blank(&mut out, ch);
            }
            i = j;
        } else if c == '"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != '"' {
                j += if b[j] == '\\' { 2 } else { 1 };
            }
            for &ch in &b[i..(j + 1).min(b.len())] {
                blank(&mut out, ch);
            }
            i = j + 1;
        } else if c == '\'' {
            // A char literal ('x', '\n', '\u{..}'), not a lifetime.
            let end = if next == Some('\\') {
                (i + 2..b.len().min(i + 12)).find(|&k| b[k] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    for &ch in &b[i..=e] {
                        blank(&mut out, ch);
                    }
                    i = e + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// The paths of a `use` tree (`a::{b, c::{d as e}}` → `a::b`, `a::c::d`).
fn expand_use(tree: &str) -> Vec<String> {
    // Drop renames (`X as Y`) before the spaces go: `raster` contains "as".
    let mut words = tree.split_whitespace().peekable();
    let mut kept = String::new();
    while let Some(w) = words.next() {
        if w == "as" {
            let renamed = words.next().unwrap_or("");
            // Keep what follows the new name (`Y,` or `Y}`).
            kept.push_str(renamed.trim_start_matches(|c: char| c.is_alphanumeric() || c == '_'));
        } else {
            kept.push_str(w);
        }
    }
    let tree = kept;
    let mut out = Vec::new();
    expand_into("", &tree, &mut out);
    out
}

fn expand_into(prefix: &str, tree: &str, out: &mut Vec<String>) {
    let mut depth = 0;
    let mut start = 0;
    let mut parts = Vec::new();
    for (i, c) in tree.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&tree[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&tree[start..]);
    for p in parts.into_iter().filter(|p| !p.is_empty()) {
        if let Some(open) = p.find("::{").filter(|_| p.ends_with('}')) {
            let head = format!("{prefix}{}::", &p[..open]);
            expand_into(&head, &p[open + 3..p.len() - 1], out);
        } else if p.starts_with('{') && p.ends_with('}') {
            expand_into(prefix, &p[1..p.len() - 1], out);
        } else {
            out.push(format!("{prefix}{p}"));
        }
    }
}

/// Byte ranges of the bodies of inline modules (`mod name { … }`).
fn inline_modules(s: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let b = s.as_bytes();
    let mut from = 0;
    while let Some(k) = s[from..].find("mod ") {
        let at = from + k;
        from = at + 4;
        if at > 0 && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_') {
            continue;
        }
        let rest = &s[at + 4..];
        let name_len = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let after = rest[name_len..].trim_start();
        if name_len == 0 || !after.starts_with('{') {
            continue;
        }
        let open = at + 4 + name_len + (rest[name_len..].len() - after.len());
        let mut depth = 0;
        let mut end = s.len();
        for (j, c) in s[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + j;
                        break;
                    }
                }
                _ => {}
            }
        }
        spans.push((open, end));
    }
    spans
}

/// One crate's source files by module path (`[]` the root, `["ray", "bvh"]` …).
type Files = BTreeMap<Vec<String>, (String, String)>;

/// The files of a crate: relative path → text.
fn crate_files(src: &Path) -> BTreeMap<String, String> {
    fn walk(dir: &Path, src: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, src, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(src)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, src, &mut out);
    out
}

/// The module path of each file (`lib.rs`/`main.rs` the root, `a/mod.rs` and `a.rs` `a`).
fn by_module(files: &BTreeMap<String, String>) -> Files {
    let mut out = Files::new();
    for (rel, text) in files {
        let stem = rel.trim_end_matches(".rs");
        let mut segs: Vec<String> = stem.split('/').map(str::to_owned).collect();
        if rel == "lib.rs" || rel == "main.rs" {
            segs.clear();
        } else if segs.last().is_some_and(|s| s == "mod") {
            segs.pop();
        }
        out.insert(segs, (rel.clone(), text.clone()));
    }
    out
}

/// The import graph of one crate: file → files it imports (see the module doc).
fn import_graph(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let modules = by_module(files);
    let resolve = |segs: &[String]| -> Option<String> {
        (0..=segs.len())
            .rev()
            .find_map(|k| modules.get(&segs[..k]).map(|(rel, _)| rel.clone()))
    };
    let mut graph = BTreeMap::new();
    for (module, (rel, text)) in &modules {
        let s = strip(text);
        let spans = inline_modules(&s);
        let mut found: Vec<(usize, String)> = Vec::new();
        let mut from = 0;
        while let Some(k) = s[from..].find("use ") {
            let at = from + k;
            from = at + 4;
            if at > 0
                && (s.as_bytes()[at - 1].is_ascii_alphanumeric() || s.as_bytes()[at - 1] == b'_')
            {
                continue;
            }
            if let Some(end) = s[at..].find(';') {
                found.extend(
                    expand_use(&s[at + 4..at + end])
                        .into_iter()
                        .map(|p| (at, p)),
                );
            }
        }
        for head in ["crate::", "super::"] {
            for (at, _) in s.match_indices(head) {
                if at > 0
                    && (s.as_bytes()[at - 1].is_ascii_alphanumeric()
                        || s.as_bytes()[at - 1] == b'_'
                        || s.as_bytes()[at - 1] == b':')
                {
                    continue;
                }
                if s[..at].trim_end().ends_with("(in") {
                    continue; // a visibility, `pub(in crate::a)`: no import
                }
                let len = s[at..]
                    .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .unwrap_or(s.len() - at);
                if s[at + len..].starts_with('{') {
                    continue; // a use group: expanded above
                }
                found.push((at, s[at..at + len].trim_end_matches(':').to_owned()));
            }
        }
        let mut edges = BTreeSet::new();
        for (at, path) in found {
            let mut segs: Vec<String> = path.split("::").map(str::to_owned).collect();
            let base: Vec<String> = match segs.first().map(String::as_str) {
                Some("crate") => {
                    segs.remove(0);
                    Vec::new()
                }
                Some("super") => {
                    let mut n = 0;
                    while segs.first().is_some_and(|s| s == "super") {
                        segs.remove(0);
                        n += 1;
                    }
                    let inline = spans.iter().filter(|&&(a, b)| a <= at && at <= b).count();
                    if n <= inline {
                        continue;
                    }
                    let up = n - inline;
                    module[..module.len().saturating_sub(up)].to_vec()
                }
                _ => continue,
            };
            let full: Vec<String> = base.into_iter().chain(segs).collect();
            if let Some(target) = resolve(&full).filter(|t| t != rel) {
                edges.insert(target);
            }
        }
        // `mod child;` declarations.
        for line in s.lines() {
            let mut l = line.trim_start();
            // Attributes on the same line (`#[cfg(test)] mod tests;`).
            while l.starts_with("#[") {
                match l.find(']') {
                    Some(e) => l = l[e + 1..].trim_start(),
                    None => break,
                }
            }
            // Any visibility: `pub`, `pub(crate)`, `pub(in a::b)`, `pub(self)`.
            if let Some(rest) = l.strip_prefix("pub") {
                let rest = rest.trim_start();
                l = match rest.strip_prefix('(') {
                    Some(r) => r.find(')').map_or(rest, |e| r[e + 1..].trim_start()),
                    None => rest,
                };
            }
            if let Some(name) = l
                .strip_prefix("mod ")
                .and_then(|r| r.trim().strip_suffix(';'))
            {
                let mut child = module.clone();
                child.push(name.trim().to_owned());
                if let Some((c, _)) = modules.get(&child) {
                    edges.insert(c.clone());
                }
            }
        }
        graph.insert(rel.clone(), edges);
    }
    graph
}

/// The circles of a graph (strongly connected components of more than one file).
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan, iterative enough for a few hundred files.
    struct T<'g> {
        g: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on: BTreeSet<&'g str>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    impl<'g> T<'g> {
        fn visit(&mut self, v: &'g str) {
            self.index.insert(v, self.next);
            self.low.insert(v, self.next);
            self.next += 1;
            self.stack.push(v);
            self.on.insert(v);
            for w in self.g.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on.remove(w);
                    comp.push(w.to_owned());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = T {
        g: graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.out
}

/// raster-core's layers, bottom first, each with the layers it may import.
const LAYERS: [(&str, &[&str]); 7] = [
    ("numeric", &[]),
    ("geom", &["numeric"]),
    ("raster", &["numeric", "geom"]),
    ("ray", &["numeric", "geom"]),
    ("scene", &["numeric", "geom", "raster", "ray"]),
    ("view", &["numeric", "geom", "raster", "ray", "scene"]),
    (
        "method",
        &["numeric", "geom", "raster", "ray", "scene", "view"],
    ),
];

/// Every `crate::…` path in a layer file that names something the layer may not import:
/// a higher layer, a sibling it does not list, or the crate root (its re-exports and the
/// former flat paths of `compat`). Returns `(file, path)` pairs.
fn layer_violations(files: &BTreeMap<String, String>) -> Vec<(String, String)> {
    let mut bad = Vec::new();
    for (rel, text) in files {
        let layer = rel.split('/').next().unwrap_or("");
        let Some((_, allowed)) = LAYERS.iter().find(|(l, _)| *l == layer) else {
            continue;
        };
        let s = strip(text);
        let mut paths: Vec<String> = Vec::new();
        let mut from = 0;
        while let Some(k) = s[from..].find("use ") {
            let at = from + k;
            from = at + 4;
            if let Some(end) = s[at..].find(';') {
                paths.extend(expand_use(&s[at + 4..at + end]));
            }
        }
        for (at, _) in s.match_indices("crate::") {
            let len = s[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(s.len() - at);
            if s[at + len..].starts_with('{') {
                continue; // a use group: expanded above
            }
            paths.push(s[at..at + len].to_owned());
        }
        // `super::` paths, made absolute from the file's module (a `super::` inside an
        // inline module of the file first leaves that module).
        let module: Vec<&str> = {
            let mut m: Vec<&str> = rel.trim_end_matches(".rs").split('/').collect();
            if m.last() == Some(&"mod") {
                m.pop();
            }
            m
        };
        let spans = inline_modules(&s);
        for (at, _) in s.match_indices("super::") {
            let before = at.checked_sub(1).map(|i| s.as_bytes()[i]);
            if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b':') {
                continue;
            }
            let len = s[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(s.len() - at);
            let mut segs: Vec<&str> = s[at..at + len].trim_end_matches(':').split("::").collect();
            let mut up = 0;
            while segs.first() == Some(&"super") {
                segs.remove(0);
                up += 1;
            }
            let inline = spans.iter().filter(|&&(a, b)| a <= at && at <= b).count();
            if up <= inline {
                continue;
            }
            let base = &module[..module.len().saturating_sub(up - inline)];
            let abs: Vec<&str> = base.iter().copied().chain(segs).collect();
            paths.push(format!("crate::{}", abs.join("::")));
        }
        for p in paths {
            let Some(rest) = p.strip_prefix("crate::") else {
                continue;
            };
            let first = rest.split("::").next().unwrap_or("");
            if first != layer && !allowed.contains(&first) {
                bad.push((rel.clone(), p));
            }
        }
    }
    bad.sort();
    bad.dedup();
    bad
}

fn crate_sources() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    v.push(root().join("xtask/src"));
    v.push(root().join("tests/src"));
    v.sort();
    assert!(v.len() >= 11, "{v:?}");
    v
}

#[test]
fn no_circle_of_files_in_any_crate() {
    let mut found = Vec::new();
    let mut files_seen = 0;
    for src in crate_sources() {
        let files = crate_files(&src);
        files_seen += files.len();
        for c in circles(&import_graph(&files)) {
            found.push(format!("{}: {}", src.display(), c.join(" → ")));
        }
    }
    assert!(files_seen > 80, "only {files_seen} files read");
    assert!(found.is_empty(), "circles of files:\n{}", found.join("\n"));
}

#[test]
fn raster_core_layers_import_only_downward() {
    let src = root().join("crates/raster-core/src");
    let files = crate_files(&src);
    for (layer, _) in LAYERS {
        let mod_rs = format!("{layer}/mod.rs");
        let text = files
            .get(&mod_rs)
            .unwrap_or_else(|| panic!("the layer {layer} is a folder with a mod.rs"));
        assert!(
            text.starts_with("//!") && text.contains("May import"),
            "{mod_rs} says in its //! what it holds and what it may import"
        );
    }
    let unlayered: Vec<&String> = files
        .keys()
        .filter(|f| !LAYERS.iter().any(|(l, _)| f.starts_with(&format!("{l}/"))))
        .collect();
    assert_eq!(
        unlayered,
        ["compat.rs", "lib.rs"],
        "every file but lib.rs and compat.rs sits in a layer"
    );
    // Each layer's "May import" sentence names exactly the layers the rule allows.
    for (layer, allowed) in LAYERS {
        let text = &files[&format!("{layer}/mod.rs")];
        let from = text.find("May import:").unwrap() + "May import:".len();
        let sentence = &text[from..];
        let end = sentence
            .find(".\n")
            .or_else(|| sentence.find(". "))
            .unwrap_or(sentence.len());
        for (other, _) in LAYERS.iter().filter(|(o, _)| *o != layer) {
            let named = sentence[..end].contains(&format!("crate::{other}`"));
            assert_eq!(
                named,
                allowed.contains(other),
                "{layer}/mod.rs: its \"May import\" sentence and the rule disagree on {other}"
            );
        }
    }
    let bad = layer_violations(&files);
    assert!(bad.is_empty(), "imports against the layer order: {bad:?}");
}

/// The checks on small made-up crates: they find what they are meant to find (a check that
/// cannot fail proves nothing).
#[test]
fn the_checks_catch_circles_and_upward_imports() {
    let tree = |files: &[(&str, &str)]| -> BTreeMap<String, String> {
        files
            .iter()
            .map(|(p, t)| ((*p).to_owned(), (*t).to_owned()))
            .collect()
    };
    // A sibling importing through its parent's re-export closes a circle.
    let through_parent = tree(&[
        ("lib.rs", "//! x\nmod a;\n"),
        ("a/mod.rs", "//! a\nmod b;\nmod c;\npub use b::B;\n"),
        ("a/b.rs", "//! b\npub struct B;\n"),
        ("a/c.rs", "//! c\nuse crate::a::B;\n"),
    ]);
    assert_eq!(circles(&import_graph(&through_parent)).len(), 1);
    // The same import straight from the file is no circle.
    let direct = tree(&[
        ("lib.rs", "//! x\nmod a;\n"),
        ("a/mod.rs", "//! a\nmod b;\nmod c;\npub use b::B;\n"),
        ("a/b.rs", "//! b\npub struct B;\n"),
        (
            "a/c.rs",
            "//! c\nuse crate::a::{b::B, b};\n// crate::a::B in a comment\nconst S: &str = \"crate::a::B\";\n",
        ),
    ]);
    assert!(circles(&import_graph(&direct)).is_empty());
    // Two files naming each other, one through `super::`.
    let pair = tree(&[
        ("lib.rs", "//! x\nmod p;\nmod q;\n"),
        ("p.rs", "//! p\nfn f() { super::q::g(); }\n"),
        ("q.rs", "//! q\nuse crate::p;\n"),
    ]);
    assert_eq!(
        circles(&import_graph(&pair)),
        vec![vec!["p.rs".to_owned(), "q.rs".to_owned()]]
    );
    // `use super::*` in an inline test module stays in its file.
    let tests = tree(&[
        ("lib.rs", "//! x\nmod p;\n"),
        (
            "p.rs",
            "//! p\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
        ),
    ]);
    assert!(circles(&import_graph(&tests)).is_empty());
    // A lower layer naming a higher one, a sibling, or the crate root.
    let layers = tree(&[
        ("geom/plane.rs", "//! p\nuse crate::view::space::View;\n"),
        (
            "ray/bvh.rs",
            "//! b\nfn f(_: crate::raster::fixed::ScreenPlane) {}\n",
        ),
        (
            "scene/mesh.rs",
            "//! m\nuse crate::{Polygon, geom::plane::Plane};\n",
        ),
        (
            "view/space.rs",
            "//! v\nuse crate::scene::world::Scene;\nuse crate::ray::{Bvh, Hit};\n",
        ),
    ]);
    let mut layers = layers;
    layers.insert(
        "ray/slab.rs".to_owned(),
        "//! s\nuse super::super::scene::world::Scene;\npub(in crate::ray) fn f() {}\n".to_owned(),
    );
    let bad = layer_violations(&layers);
    let files: Vec<&str> = bad.iter().map(|(f, _)| f.as_str()).collect();
    assert_eq!(
        files,
        [
            "geom/plane.rs",
            "ray/bvh.rs",
            "ray/slab.rs",
            "scene/mesh.rs"
        ],
        "{bad:?}"
    );
    // A `#[cfg(test)] mod x;` on one line is an edge; `pub(in crate::a)` is none.
    let cfg_mod = tree(&[
        ("lib.rs", "//! x\nmod a;\n"),
        ("a/mod.rs", "//! a\n#[cfg(test)] mod t;\npub fn f() {}\n"),
        ("a/t.rs", "//! t\nuse crate::a::f;\n"),
    ]);
    assert_eq!(circles(&import_graph(&cfg_mod)).len(), 1);
    let restricted = tree(&[
        ("lib.rs", "//! x\nmod a;\n"),
        ("a/mod.rs", "//! a\nmod b;\n"),
        ("a/b.rs", "//! b\npub(in crate::a) fn f() {}\n"),
    ]);
    assert!(circles(&import_graph(&restricted)).is_empty());
}
