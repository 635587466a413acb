//! `cargo xtask tidy`: the docs stay true to the code. Reads the workspace as text (no
//! build) and lists every drift it finds:
//!
//! - a crate under `crates/` (or `xtask`) that docs/ARCHITECTURE.md does not name, or a
//!   `crates/NAME` it names that does not exist;
//! - an `icvt` subcommand (a variant of `enum Command` in `cvt-cli/src/main.rs`) that
//!   ARCHITECTURE.md or the README does not name, or a `` `icvt NAME `` in either that is
//!   not a subcommand;
//! - a `--flag` of an `icvt` command line in the README that no argument declares;
//! - a `` `Error::Variant` `` (or `` `SomethingError::Variant` ``) in ARCHITECTURE.md that no
//!   enum declares;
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

/// Every drift found in the workspace at `root`, one message each.
pub fn check(root: &Path) -> Result<Vec<String>> {
    let read = |rel: &str| std::fs::read_to_string(root.join(rel)).unwrap_or_default();
    let architecture = read("docs/ARCHITECTURE.md");
    let readme = read("README.md");
    let benchmarks = read("docs/BENCHMARKS.md");
    let mut found = Vec::new();

    // Crates.
    let mut crates: Vec<(String, PathBuf)> = Vec::new();
    if let Ok(dir) = std::fs::read_dir(root.join("crates")) {
        for e in dir.flatten() {
            if e.path().join("Cargo.toml").is_file() {
                crates.push((e.file_name().to_string_lossy().into_owned(), e.path()));
            }
        }
    }
    crates.sort();
    for (name, _) in &crates {
        if !architecture.contains(&format!("crates/{name}")) {
            found.push(format!(
                "crate `{name}` is not named in docs/ARCHITECTURE.md"
            ));
        }
    }
    for name in words_after(&architecture, "crates/") {
        if !crates.iter().any(|(c, _)| *c == name) {
            found.push(format!(
                "docs/ARCHITECTURE.md names `crates/{name}`, which does not exist"
            ));
        }
    }

    // Subcommands.
    let main = read("crates/cvt-cli/src/main.rs");
    let subcommands = subcommands(&main);
    for s in &subcommands {
        for (doc, text) in [
            ("docs/ARCHITECTURE.md", &architecture),
            ("README.md", &readme),
        ] {
            if !text.contains(&format!("icvt {s}")) {
                found.push(format!("subcommand `icvt {s}` is not named in {doc}"));
            }
        }
    }
    for (doc, text) in [
        ("docs/ARCHITECTURE.md", &architecture),
        ("README.md", &readme),
    ] {
        for name in words_after(text, "`icvt ") {
            if !subcommands.contains(&name) {
                found.push(format!(
                    "{doc} names `icvt {name}`, which is not a subcommand"
                ));
            }
        }
    }

    // Flags of icvt command lines in the README.
    let declared = declared_flags(root);
    for line in readme.lines() {
        let t = line.trim_start();
        let icvt_line = t.starts_with("icvt ") || t.contains("`icvt ") || t.starts_with("- `--");
        let cargo_line = t.contains("cargo ");
        if !(icvt_line || cargo_line && t.contains(" -- ")) {
            continue;
        }
        // On a cargo line only what follows ` -- ` goes to icvt.
        let part = if cargo_line {
            t.split_once(" -- ").map_or("", |x| x.1)
        } else {
            t
        };
        for flag in flags_in(part) {
            if !declared.contains(&flag) {
                found.push(format!(
                    "README.md names `--{flag}`, which no argument declares"
                ));
            }
        }
    }

    // Error variants named in ARCHITECTURE.md.
    let sources = rust_sources(root);
    for (ty, variant) in error_variants(&architecture) {
        let declared = sources.iter().any(|s| declares_variant(s, &variant));
        if !declared {
            found.push(format!(
                "docs/ARCHITECTURE.md names `{ty}::{variant}`, which no enum declares"
            ));
        }
    }

    // Benches.
    for (name, path) in &crates {
        let toml = std::fs::read_to_string(path.join("Cargo.toml")).unwrap_or_default();
        for bench in bench_names(&toml) {
            let named = [&architecture, &benchmarks].iter().any(|d| {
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

    // Workspace dependencies.
    let workspace = read("Cargo.toml");
    let mut members: Vec<String> = crates
        .iter()
        .map(|(_, p)| std::fs::read_to_string(p.join("Cargo.toml")).unwrap_or_default())
        .collect();
    members.push(read("xtask/Cargo.toml"));
    for dep in workspace_dependencies(&workspace) {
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

    // Absolute paths of one machine.
    let markers = machine_path_markers();
    for file in text_files(root) {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if let Some(m) = markers.iter().find(|m| line.contains(m.as_str())) {
                let rel = file.strip_prefix(root).unwrap_or(&file);
                found.push(format!(
                    "{}:{}: names an absolute path of one machine (`{m}…`)",
                    rel.display(),
                    i + 1
                ));
            }
        }
    }
    Ok(found)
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
            "`crates/alpha` returns `Error::NoSites`. `crates/cvt-cli` runs `icvt info` and \
             `icvt remesh`. Bench: `cargo bench -p alpha --bench speed`.\n",
        );
        w(
            "README.md",
            "```text\nicvt remesh MESH --max-iter K --sites-out F --help\n```\n\
             `icvt info` prints a report.\n",
        );
        w("docs/BENCHMARKS.md", "figures\n");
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
        let cases: [(&str, &str, &str, &str); 9] = [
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
    }
}
