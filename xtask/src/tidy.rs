//! `cargo xtask tidy`: the docs stay true to the code. Reads the workspace as text (no
//! build) and lists every drift it finds:
//!
//! - a crate under `crates/` (or `xtask`) that docs/ARCHITECTURE.md does not name, or a
//!   `crates/NAME` it names that does not exist;
//! - an `icvt` subcommand (a variant of `enum Command` in `cvt-cli/src/main.rs`) that
//!   ARCHITECTURE.md or the README does not name, or a `` `icvt NAME `` in either that is
//!   not a subcommand;
//! - a `--flag` of an `icvt` command line in the README or docs/*.md that no argument
//!   declares;
//! - a file name (`.rs`, `.md`, `.toml`) in backticks in the README or docs/*.md that no
//!   file of the workspace has;
//! - a `` `Error::Variant` `` (or `` `SomethingError::Variant` ``) in ARCHITECTURE.md that no
//!   enum declares, or a variant of a public `*Error` / `*Problem` enum that it does not name;
//! - a `[[bench]]` that neither ARCHITECTURE.md nor BENCHMARKS.md names;
//! - a `[workspace.dependencies]` entry no member declares;
//! - a tracked text file that names an absolute path of one machine (a home or work
//!   folder).

use anyhow::{Result, bail};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Runs every check on the workspace at `root`; fails listing the drifts when there are any.
pub fn run(root: &Path) -> Result<()> {
    let found = check(root)?;
    if found.is_empty() {
        println!("tidy: the docs match the code");
        return Ok(());
    }
    for f in &found {
        eprintln!("tidy: {f}");
    }
    bail!("{} drift(s) between the docs and the code", found.len())
}

/// The texts every check reads, read once.
struct Workspace<'a> {
    root: &'a Path,
    architecture: String,
    readme: String,
    benchmarks: String,
    /// `(name, folder)` of every crate under `crates/`, sorted.
    crates: Vec<(String, PathBuf)>,
}

impl Workspace<'_> {
    fn read(&self, rel: &str) -> String {
        std::fs::read_to_string(self.root.join(rel)).unwrap_or_default()
    }
}

/// Every drift found in the workspace at `root`, one message each.
pub fn check(root: &Path) -> Result<Vec<String>> {
    let read = |rel: &str| std::fs::read_to_string(root.join(rel)).unwrap_or_default();
    let mut crates: Vec<(String, PathBuf)> = Vec::new();
    if let Ok(dir) = std::fs::read_dir(root.join("crates")) {
        for e in dir.flatten() {
            if e.path().join("Cargo.toml").is_file() {
                crates.push((e.file_name().to_string_lossy().into_owned(), e.path()));
            }
        }
    }
    crates.sort();
    let ws = Workspace {
        root,
        architecture: read("docs/ARCHITECTURE.md"),
        readme: read("README.md"),
        benchmarks: read("docs/BENCHMARKS.md"),
        crates,
    };
    let mut found = Vec::new();
    check_crates(&ws, &mut found);
    check_subcommands(&ws, &mut found);
    check_flags_and_files(&ws, &mut found);
    check_error_variants(&ws, &mut found);
    check_benches(&ws, &mut found);
    check_workspace_dependencies(&ws, &mut found);
    check_machine_paths(&ws, &mut found);
    Ok(found)
}

/// Every crate is named in ARCHITECTURE.md, and every `crates/NAME` it names exists.
fn check_crates(ws: &Workspace<'_>, found: &mut Vec<String>) {
    for (name, _) in &ws.crates {
        if !ws.architecture.contains(&format!("crates/{name}")) {
            found.push(format!(
                "crate `{name}` is not named in docs/ARCHITECTURE.md"
            ));
        }
    }
    for name in words_after(&ws.architecture, "crates/") {
        if !ws.crates.iter().any(|(c, _)| *c == name) {
            found.push(format!(
                "docs/ARCHITECTURE.md names `crates/{name}`, which does not exist"
            ));
        }
    }
}

/// Every subcommand is named in ARCHITECTURE.md and the README, and every `icvt NAME`
/// they name is a subcommand.
fn check_subcommands(ws: &Workspace<'_>, found: &mut Vec<String>) {
    let subcommands = subcommands(&ws.read("crates/cvt-cli/src/main.rs"));
    let docs = [
        ("docs/ARCHITECTURE.md", &ws.architecture),
        ("README.md", &ws.readme),
    ];
    for s in &subcommands {
        for (doc, text) in docs {
            if !text.contains(&format!("icvt {s}")) {
                found.push(format!("subcommand `icvt {s}` is not named in {doc}"));
            }
        }
    }
    for (doc, text) in docs {
        for name in words_after(text, "`icvt ") {
            if !subcommands.contains(&name) {
                found.push(format!(
                    "{doc} names `icvt {name}`, which is not a subcommand"
                ));
            }
        }
    }
}

/// The flags of `icvt` command lines and the file names in the README and the docs exist.
fn check_flags_and_files(ws: &Workspace<'_>, found: &mut Vec<String>) {
    let declared = declared_flags(ws.root);
    let files = workspace_files(ws.root);
    for (doc, text) in docs(ws.root) {
        for flag in icvt_flags(&text) {
            if !declared.contains(&flag) {
                found.push(format!(
                    "{doc} names `--{flag}`, which no argument declares"
                ));
            }
        }
        for name in file_names(&text) {
            if !files
                .iter()
                .any(|f| *f == name || f.ends_with(&format!("/{name}")))
            {
                found.push(format!("{doc} names `{name}`, which does not exist"));
            }
        }
    }
}

/// Every error variant ARCHITECTURE.md names is declared, and every declared one is named.
fn check_error_variants(ws: &Workspace<'_>, found: &mut Vec<String>) {
    let sources = rust_sources(ws.root);
    for (ty, variant) in error_variants(&ws.architecture) {
        if !sources.iter().any(|s| declares_variant(s, &variant)) {
            found.push(format!(
                "docs/ARCHITECTURE.md names `{ty}::{variant}`, which no enum declares"
            ));
        }
    }
    for (file, ty, variant) in declared_error_variants(ws.root) {
        let named = ws.architecture.contains(&format!("`{variant}`"))
            || ws.architecture.contains(&format!("::{variant}`"));
        if !named {
            found.push(format!(
                "`{ty}::{variant}` ({file}) is not named in docs/ARCHITECTURE.md"
            ));
        }
    }
}

/// Every `[[bench]]` is named in ARCHITECTURE.md or BENCHMARKS.md.
fn check_benches(ws: &Workspace<'_>, found: &mut Vec<String>) {
    for (name, path) in &ws.crates {
        let toml = std::fs::read_to_string(path.join("Cargo.toml")).unwrap_or_default();
        for bench in bench_names(&toml) {
            let named = [&ws.architecture, &ws.benchmarks].iter().any(|d| {
                d.contains(&format!("--bench {bench}"))
                    || d.contains(&format!("benches/{bench}.rs"))
            });
            if !named {
                found.push(format!(
                    "bench `{bench}` of `{name}` is named in neither docs/ARCHITECTURE.md nor \
                     docs/BENCHMARKS.md"
                ));
            }
        }
    }
}

/// Every `[workspace.dependencies]` entry is declared by a member.
fn check_workspace_dependencies(ws: &Workspace<'_>, found: &mut Vec<String>) {
    let mut members: Vec<String> = ws
        .crates
        .iter()
        .map(|(_, p)| std::fs::read_to_string(p.join("Cargo.toml")).unwrap_or_default())
        .collect();
    members.push(ws.read("xtask/Cargo.toml"));
    for dep in workspace_dependencies(&ws.read("Cargo.toml")) {
        let used = members.iter().any(|m| {
            m.lines().any(|l| {
                let l = l.trim_start();
                l.starts_with(&format!("{dep}.workspace"))
                    || l.starts_with(&format!("{dep} = {{ workspace"))
            })
        });
        if !used {
            found.push(format!(
                "workspace dependency `{dep}` is declared by no member"
            ));
        }
    }
}

/// No tracked text file names an absolute path of one machine.
fn check_machine_paths(ws: &Workspace<'_>, found: &mut Vec<String>) {
    let markers = machine_path_markers();
    for file in text_files(ws.root) {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if let Some(m) = markers.iter().find(|m| line.contains(m.as_str())) {
                let rel = file.strip_prefix(ws.root).unwrap_or(&file);
                found.push(format!(
                    "{}:{}: names an absolute path of one machine (`{m}…`)",
                    rel.display(),
                    i + 1
                ));
            }
        }
    }
}

/// The README and every `docs/*.md`, as `(relative path, text)`.
fn docs(root: &Path) -> Vec<(String, String)> {
    let mut out = vec![(
        "README.md".to_string(),
        std::fs::read_to_string(root.join("README.md")).unwrap_or_default(),
    )];
    for f in files_with(root.join("docs"), "md") {
        let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
        out.push((rel, std::fs::read_to_string(&f).unwrap_or_default()));
    }
    out
}

/// The `--flags` of the `icvt` command lines in a doc: from each `icvt ` to the end of its
/// backtick span (or of the line), list items that open with a flag, and what follows
/// ` -- ` on a `cargo run` line of the CLI (what cargo hands to icvt).
fn icvt_flags(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let t = line.trim_start();
        if let Some(item) = t.strip_prefix("- `--") {
            out.extend(flags_in(&format!(
                "--{}",
                item.split('`').next().unwrap_or("")
            )));
        }
        if t.contains("cargo run") && (t.contains("cvt-cli") || t.contains("--bin icvt")) {
            let after = t.split_once(" -- ").map_or("", |x| x.1);
            out.extend(flags_in(after.split('`').next().unwrap_or("")));
        }
        let mut rest = t;
        while let Some(i) = rest.find("icvt ") {
            let starts_word = i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric();
            rest = &rest[i + "icvt ".len()..];
            if starts_word {
                out.extend(flags_in(rest.split('`').next().unwrap_or("")));
            }
        }
    }
    out
}

/// The workspace's files as `/`-separated paths relative to `root` (no `target/`, no
/// hidden folders but `.ci`).
fn workspace_files(root: &Path) -> Vec<String> {
    walk(
        root,
        |dir| dir == "target" || dir.starts_with('.') && dir != ".ci",
        |_| true,
    )
    .iter()
    .map(|f| {
        let rel = f.strip_prefix(root).unwrap_or(f);
        rel.components()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/")
    })
    .collect()
}

/// The Rust, Markdown and TOML file names in backticks in a doc (`` `query.rs` ``,
/// `` `crates/ich/src/query.rs` ``), leaving out paths outside the repository (`../`,
/// `/`), another crate's files (under its `name-X.Y.Z/` folder) and placeholders.
fn file_names(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for chunk in text.split('`').skip(1).step_by(2) {
        let c = chunk.trim_end_matches([':', ',', ')']);
        let ok_chars = c
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '_' | '-' | '.' | '/'));
        let ext = [".rs", ".md", ".toml"].iter().any(|x| c.ends_with(x));
        // Another crate's files are named under its `name-X.Y.Z/` folder.
        let foreign = c
            .split('/')
            .next()
            .and_then(|first| first.rsplit_once('-'))
            .is_some_and(|(_, v)| c.contains('/') && v.starts_with(|ch: char| ch.is_ascii_digit()));
        let outside =
            foreign || c.starts_with("../") || c.starts_with('/') || c.starts_with("target/");
        if ok_chars && ext && !outside && !c.starts_with('.') && c.len() > 3 {
            out.insert(c.to_string());
        }
    }
    out
}

/// `(file, enum, variant)` for every variant of a public enum named `Error`, `…Error` or
/// `…Problem` in `crates/*/src`.
fn declared_error_variants(root: &Path) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    for file in files_with(root.join("crates"), "rs") {
        let rel = file
            .strip_prefix(root)
            .unwrap_or(&file)
            .display()
            .to_string();
        if !rel.contains("/src/") {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap_or_default();
        let mut lines = text.lines();
        while let Some(line) = lines.next() {
            let Some(rest) = line.trim_start().strip_prefix("pub enum ") else {
                continue;
            };
            let ty: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !(ty.ends_with("Error") || ty.ends_with("Problem")) {
                continue;
            }
            // Variants: lines one level in (four more spaces than the enum), up to its `}`.
            let indent = line.len() - line.trim_start().len() + 4;
            for l in lines.by_ref() {
                if l.trim_start().starts_with('}') && l.len() - l.trim_start().len() < indent {
                    break;
                }
                let inner = l.len() - l.trim_start().len();
                let t = l.trim_start();
                if inner == indent && t.chars().next().is_some_and(|c| c.is_ascii_uppercase()) {
                    let v: String = t
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric())
                        .collect();
                    out.push((rel.clone(), ty.clone(), v));
                }
            }
        }
    }
    out
}

/// The lower-case words (letters, digits, `-`, `_`) right after each `prefix` in `text`.
fn words_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find(prefix) {
        rest = &rest[i + prefix.len()..];
        let w: String = rest
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-' || *c == '_')
            .collect();
        if !w.is_empty() {
            out.insert(w);
        }
    }
    out
}

/// The subcommands of `enum Command` in the CLI's main.rs, in kebab case.
fn subcommands(main: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let Some(start) = main.find("enum Command") else {
        return out;
    };
    for line in main[start..].lines().skip(1) {
        let t = line.trim();
        if t.starts_with('}') {
            break;
        }
        if let Some((name, _)) = t.split_once('(')
            && name.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && name.chars().all(|c| c.is_ascii_alphanumeric())
        {
            out.insert(kebab(name));
        }
    }
    out
}

/// `FixTopology` → `fix-topology`.
fn kebab(name: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                s.push('-');
            }
            s.push(c.to_ascii_lowercase());
        } else {
            s.push(c);
        }
    }
    s
}

/// The `--flags` in a piece of text (without the dashes).
fn flags_in(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let b = text.as_bytes();
    let mut i = 0;
    while i + 2 < b.len() {
        let starts = b[i] == b'-'
            && b[i + 1] == b'-'
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'-');
        if starts && b[i + 2].is_ascii_lowercase() {
            let w: String = text[i + 2..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '-')
                .collect();
            out.insert(w.trim_end_matches('-').to_string());
            i += 2 + w.len();
        } else {
            i += 1;
        }
    }
    out
}

/// The long flags the CLI declares: `long = "name"` and fields under `#[arg(long` in
/// `cvt-cli/src`, plus clap's own (`help`, `version`).
fn declared_flags(root: &Path) -> BTreeSet<String> {
    let mut out: BTreeSet<String> = ["help", "version"].map(String::from).into();
    for file in files_with(root.join("crates/cvt-cli/src"), "rs") {
        let text = std::fs::read_to_string(&file).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if let Some(rest) = line.split("long = \"").nth(1)
                && let Some((name, _)) = rest.split_once('"')
            {
                out.insert(name.to_string());
            }
            if line.contains("#[arg(") && line.contains("long") && !line.contains("long = \"") {
                // The field this attribute (possibly over several lines) belongs to.
                if let Some(field) = lines[i + 1..]
                    .iter()
                    .map(|l| l.trim())
                    .find(|l| l.starts_with("pub ") && l.contains(':'))
                {
                    let name = field
                        .trim_start_matches("pub ")
                        .split(':')
                        .next()
                        .unwrap_or("");
                    out.insert(name.trim().replace('_', "-"));
                }
            }
        }
    }
    out
}

/// `(Type, Variant)` for every `` `Type::Variant` `` in `text` whose type ends in `Error`.
fn error_variants(text: &str) -> BTreeSet<(String, String)> {
    let mut out = BTreeSet::new();
    for chunk in text.split('`').skip(1).step_by(2) {
        let Some((ty, variant)) = chunk.split_once("::") else {
            continue;
        };
        let ty = ty.rsplit("::").next().unwrap_or(ty);
        let variant: String = variant
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric())
            .collect();
        if ty.ends_with("Error")
            && ty.chars().all(|c| c.is_ascii_alphanumeric())
            && variant
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_uppercase())
        {
            out.insert((ty.to_string(), variant));
        }
    }
    out
}

/// Whether `source` declares an enum variant `variant` (a line starting with it, then
/// `,`, `(`, `{` or the end).
fn declares_variant(source: &str, variant: &str) -> bool {
    source.lines().any(|l| {
        let t = l.trim();
        t.strip_prefix(variant)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with([',', '(', '{', ' ']))
    })
}

/// The `name`s of the `[[bench]]` tables of a Cargo.toml.
fn bench_names(toml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_bench = false;
    for line in toml.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_bench = t == "[[bench]]";
            continue;
        }
        if in_bench && let Some(v) = t.strip_prefix("name") {
            let v = v
                .trim_start()
                .trim_start_matches('=')
                .trim()
                .trim_matches('"');
            out.push(v.to_string());
        }
    }
    out
}

/// The keys of `[workspace.dependencies]`.
fn workspace_dependencies(toml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in toml.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t == "[workspace.dependencies]";
            continue;
        }
        if inside
            && !t.starts_with('#')
            && let Some((key, _)) = t.split_once('=')
        {
            out.push(key.trim().to_string());
        }
    }
    out
}

/// Path prefixes that name one machine's folders (built at run time, so that this file
/// does not name them itself).
fn machine_path_markers() -> Vec<String> {
    ["home", "Users", "work", "root"]
        .iter()
        .map(|d| format!("/{d}/"))
        .collect()
}

/// The workspace's text files worth checking: sources, manifests, docs and scripts,
/// skipping `target/` and hidden folders (`.ci` aside).
fn text_files(root: &Path) -> Vec<PathBuf> {
    walk(
        root,
        |dir| dir == "target" || dir.starts_with('.') && dir != ".ci",
        |file| {
            file == "run"
                || ["rs", "md", "toml", "sh"]
                    .iter()
                    .any(|x| file.ends_with(&format!(".{x}")))
        },
    )
}

/// Files under `dir` (recursively) whose name ends in `.ext`.
fn files_with(dir: PathBuf, ext: &str) -> Vec<PathBuf> {
    let suffix = format!(".{ext}");
    walk(&dir, |_| false, |file| file.ends_with(&suffix))
}

/// The files below `dir` whose name `keep` accepts, not descending into folders whose
/// name `skip` accepts; sorted.
fn walk(dir: &Path, skip: impl Fn(&str) -> bool, keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if p.is_dir() {
                if !skip(&name) {
                    stack.push(p);
                }
            } else if keep(&name) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The Rust sources of every crate and of xtask.
fn rust_sources(root: &Path) -> Vec<String> {
    let mut files = files_with(root.join("crates"), "rs");
    files.extend(files_with(root.join("xtask"), "rs"));
    files
        .iter()
        .filter_map(|f| std::fs::read_to_string(f).ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal workspace that tidy passes, written under a fresh temporary folder.
    fn clean_workspace(tag: &str) -> PathBuf {
        let root = std::env::temp_dir().join(format!("icvt-tidy-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let w = |rel: &str, text: &str| {
            let p = root.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        };
        w(
            "Cargo.toml",
            "[workspace]\nmembers = [\"crates/*\"]\n\n[workspace.dependencies]\nrayon = \"1\"\n",
        );
        w(
            "crates/alpha/Cargo.toml",
            "[package]\nname = \"alpha\"\n\n[dependencies]\nrayon.workspace = true\n\n[[bench]]\nname = \"speed\"\nharness = false\n",
        );
        w(
            "crates/alpha/src/lib.rs",
            "pub enum Error {\n    NoSites,\n    Bad(String),\n}\n",
        );
        w(
            "crates/cvt-cli/Cargo.toml",
            "[package]\nname = \"cvt-cli\"\n",
        );
        w(
            "crates/cvt-cli/src/main.rs",
            "enum Command {\n    Info(info::InfoArgs),\n    Remesh(remesh::RemeshArgs),\n}\n\
             struct RemeshArgs {\n    #[arg(long)]\n    pub max_iter: usize,\n    \
             #[arg(long = \"sites-out\")]\n    pub sites_out: String,\n}\n",
        );
        w("xtask/Cargo.toml", "[package]\nname = \"xtask\"\n");
        w(
            "docs/ARCHITECTURE.md",
            "`crates/alpha` returns `Error::NoSites` or `Bad` (`lib.rs`). `crates/cvt-cli` runs \
             `icvt info` and `icvt remesh`. Bench: `cargo bench -p alpha --bench speed`.\n",
        );
        w(
            "README.md",
            "```text\nicvt remesh MESH --max-iter K --sites-out F --help\n```\n\
             `icvt info` prints a report.\n",
        );
        w(
            "docs/BENCHMARKS.md",
            "figures of `icvt remesh --max-iter 9` by `cargo run -p cvt-cli -- remesh --max-iter 9`\n",
        );
        root
    }

    fn edit(root: &Path, rel: &str, from: &str, to: &str) {
        let p = root.join(rel);
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains(from), "{rel} lacks {from}");
        std::fs::write(&p, s.replacen(from, to, 1)).unwrap();
    }

    #[test]
    fn a_clean_workspace_passes_and_each_drift_is_found() {
        let root = clean_workspace("drifts");
        assert_eq!(check(&root).unwrap(), Vec::<String>::new());
        let cases: [(&str, &str, &str, &str); 13] = [
            // A crate ARCHITECTURE.md does not name.
            (
                "docs/ARCHITECTURE.md",
                "`crates/alpha` returns",
                "`alpha` returns",
                "crate `alpha`",
            ),
            // A crate it names that does not exist.
            (
                "docs/ARCHITECTURE.md",
                "figures",
                "figures",
                "`crates/gone`",
            ),
            // A subcommand the README does not name.
            (
                "README.md",
                "`icvt info` prints",
                "info prints",
                "`icvt info` is not named in README.md",
            ),
            // A subcommand named that does not exist.
            (
                "README.md",
                "`icvt info` prints",
                "`icvt info` and `icvt mesh` print",
                "`icvt mesh`",
            ),
            // A flag no argument declares.
            (
                "README.md",
                "--max-iter K",
                "--max-iter K --speed 2",
                "`--speed`",
            ),
            // An error variant no enum declares.
            (
                "docs/ARCHITECTURE.md",
                "`Error::NoSites`",
                "`Error::NoSources`",
                "`Error::NoSources`",
            ),
            // An error variant ARCHITECTURE.md does not name.
            (
                "docs/ARCHITECTURE.md",
                "or `Bad`",
                "or a bad one",
                "`Error::Bad` (crates/alpha/src/lib.rs) is not named",
            ),
            // A file a doc names that does not exist.
            (
                "docs/ARCHITECTURE.md",
                "(`lib.rs`)",
                "(`alpha/src/lib.rs`, `gone.rs`)",
                "`gone.rs`, which does not exist",
            ),
            // A flag of an icvt line in another doc than the README.
            (
                "docs/BENCHMARKS.md",
                "`icvt remesh --max-iter 9`",
                "`icvt remesh --max-iters 9`",
                "docs/BENCHMARKS.md names `--max-iters`",
            ),
            // A flag handed to icvt by cargo run.
            (
                "docs/BENCHMARKS.md",
                "-- remesh --max-iter 9",
                "-- remesh --maxiter 9",
                "`--maxiter`",
            ),
            // A bench neither doc names.
            (
                "docs/ARCHITECTURE.md",
                "--bench speed",
                "--bench",
                "bench `speed`",
            ),
            // A workspace dependency nobody declares.
            (
                "Cargo.toml",
                "rayon = \"1\"\n",
                "rayon = \"1\"\nglam = \"0.30\"\n",
                "`glam`",
            ),
            // An absolute path of one machine.
            (
                "crates/alpha/src/lib.rs",
                "pub enum",
                &format!("// {}x/y\npub enum", machine_path_markers()[0]),
                "absolute path",
            ),
        ];
        for (rel, from, to, needle) in cases {
            let fresh = clean_workspace("case");
            if rel == "docs/ARCHITECTURE.md" && needle == "`crates/gone`" {
                edit(
                    &fresh,
                    rel,
                    "runs `icvt info`",
                    "runs `icvt info` (see `crates/gone`)",
                );
            } else {
                edit(&fresh, rel, from, to);
            }
            let found = check(&fresh).unwrap();
            assert!(
                found.iter().any(|f| f.contains(needle)),
                "{needle}: not found in {found:?}"
            );
            let _ = std::fs::remove_dir_all(&fresh);
        }
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn flags_and_words_are_read_as_written() {
        assert_eq!(
            flags_in("icvt remesh --sites N --edge-length L -x --- a--b"),
            ["edge-length", "sites"].map(String::from).into()
        );
        assert_eq!(kebab("FixTopology"), "fix-topology");
        assert_eq!(
            words_after("see `crates/ich` and `crates/gvd`.", "crates/"),
            ["gvd", "ich"].map(String::from).into()
        );
        // Other programs' flags on the same line are not icvt's; cargo's own are not either.
        assert_eq!(
            icvt_flags(
                "`cargo test --workspace -- --nocapture`, then `icvt remesh M --sites 5` and \
                 `vorpalite --x`\n`cargo run --release -p cvt-cli -- info --json m.obj`"
            ),
            ["json", "sites"].map(String::from).into()
        );
        assert_eq!(
            file_names("`a/b.rs`, `gltf-1.4.1/src/import.rs`, `../shared/X.md`, `c.toml`: `x`"),
            ["a/b.rs", "c.toml"].map(String::from).into()
        );
    }
}
