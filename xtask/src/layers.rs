//! `cargo xtask layers [--crate NAME ..] [--graph]`: check that every workspace crate's
//! modules form layers with one direction, so that a file's `use` header tells a reader
//! everything it depends on (the layering rule of `docs/ARCHITECTURE.md`, in the spirit
//! of rust-analyzer's tidy tests).
//!
//! The crates are the workspace packages of `cargo metadata --no-deps`; each lib target
//! and each bin target is one crate root, checked on its own (tests, benches and
//! examples are not). From the root file the module tree is parsed with `syn`
//! ([`tree`]): `mod x;` leads to `x.rs` or `x/mod.rs` by the 2018 rules, `#[path]` is
//! honoured, and an inline `mod x { .. }` is part of the file that holds it.
//!
//! **Test code is excluded entirely**: every item that carries `#[cfg(test)]` (a
//! `#[cfg(test)] mod tests;` and the whole file subtree behind it, an inline
//! `#[cfg(test)] mod tests { .. }`, a `#[cfg(test)] use` or `fn`, test-only impl items,
//! statements, fields and variants) is removed before anything is read, and the files of
//! test modules are never opened.
//!
//! The references are file → file within the crate ([`refs`]): the leaves of `use`
//! trees, the paths in every other item's tokens (bodies, types, impl headers, macro
//! invocations) and the function paths in serde attribute strings, when they start with
//! `crate::`, `super::`, `self::` or a child module of the module they are written in.
//! Each resolves to the deepest module file it names. The rules ([`rules`]):
//!
//! - **A, no cycle of files**: the file graph has no cycle. Each strongly connected
//!   component is reported once, with one concrete cycle and the line and names of each
//!   arrow.
//! - **B, sibling subtrees are acyclic**: for every module, its child subtrees (each
//!   collapsed into one node) do not import each other in a cycle. A module may import
//!   from its ancestors and its descendants; at the crate root this is the graph of the
//!   top-level modules.
//! - **C, layers** (crates that declare them): every top-level module file is in exactly
//!   one layer, each layer names only existing modules, and no file under a module of
//!   layer `i` imports from a file under a module of a layer above `i`. The root file is
//!   above all layers.
//! - **D, no module names the crate root**: a path from another file that resolves to the
//!   root file (`crate::Item` of a root `pub use`, `super::*` from a top-level module);
//!   name the module that defines it instead.
//! - **E, no inline paths**: a `crate::`, `super::` or `self::` path outside the `use`
//!   items of a module (in a body, a type, a macro's tokens, a serde attribute string, or
//!   a `use` inside a body); move it into the file's `use` header. A bare child-module
//!   path in code (`jerk::MAX_JERK` after `mod jerk;`) is a reference but no finding.
//!
//! Layers are declared in the crate's `Cargo.toml`, bottom to top; each entry is a
//! top-level module's name or an array of names that share a layer:
//!
//! ```toml
//! [package.metadata.layers]
//! # bottom to top: a module may import only from its own layer or the ones before it
//! order = ["base", "model", ["check", "retime"], "search", "plan"]
//! ```
//!
//! The declaration applies to the package's lib target, or to its only bin target when
//! it has no lib. Every finding is one line `crate: rule: file:line: message` (paths
//! relative to the workspace root), sorted; any finding makes the task exit non-zero.
//! `--graph` also prints each crate's top-level module graph with the names each arrow
//! takes.
//!
//! **Architecture Invariant:** the stages depend one way, `model` ← `tree` ← `refs` ←
//! `rules` ← this module, through their `use` headers (`cargo xtask layers --crate
//! xtask` reports nothing under `xtask/src/layers`).

mod model;
mod refs;
mod rules;
mod tree;

#[cfg(test)]
mod tests;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use model::{Finding, Layers, ROOT, Rule, Tree};
use refs::Refs;

/// The command line of `cargo xtask layers`.
#[derive(Debug)]
pub(crate) struct Options {
    /// Check only these crates (package or target names); all when empty.
    pub(crate) crates: Vec<String>,
    /// Print each crate's top-level module graph.
    pub(crate) graph: bool,
}

/// The result of checking one crate root.
#[derive(Debug)]
pub(crate) struct Report {
    /// The findings, sorted by rule, file and line.
    pub(crate) findings: Vec<Finding>,
    /// Files in the module tree (test files excluded).
    pub(crate) files: usize,
    /// References checked (distinct file → file per line, the root as target included).
    pub(crate) edges: usize,
    /// The top-level module graph, one line per arrow (see [`top_level_graph`]).
    pub(crate) graph: Vec<String>,
}

/// Check the crate whose root file is `root`, against `layers` if it declares them;
/// `repo` is the directory findings show paths relative to.
///
/// # Errors
/// A file that cannot be read or parsed, or a `mod` declaration without its file.
pub(crate) fn check_crate(root: &Path, repo: &Path, layers: Option<&Layers>) -> Result<Report> {
    let tree = tree::load(root, repo)?;
    let refs = refs::collect(&tree);
    let mut findings = rules::check(&tree, &refs, layers);
    findings.extend(refs.inline.iter().cloned());
    findings.sort();
    Ok(Report {
        findings,
        files: tree.files.len(),
        edges: refs.edges.len() + refs.to_root.len(),
        graph: top_level_graph(&tree, &refs),
    })
}

/// `a -> b: N (names)` for each pair of top-level modules with references from a's
/// subtree into b's (`N` distinct lines), and `a -> crate root` for rule D's; sorted.
fn top_level_graph(tree: &Tree, refs: &Refs) -> Vec<String> {
    let mut arrows: BTreeMap<(String, String), (usize, BTreeSet<&str>)> = BTreeMap::new();
    let name = |f| tree.top_level(f).map(|m| tree.modules[m].name.clone());
    for e in refs.edges.iter().chain(&refs.to_root) {
        let Some(from) = name(e.from) else { continue };
        let to = if e.to == ROOT {
            "crate root".to_owned()
        } else {
            match name(e.to) {
                Some(to) if to != from => to,
                _ => continue,
            }
        };
        let arrow = arrows.entry((from, to)).or_default();
        arrow.0 += 1;
        arrow.1.extend(e.names.iter().map(String::as_str));
    }
    arrows
        .into_iter()
        .map(|((from, to), (count, names))| {
            let names: Vec<&str> = names.into_iter().collect();
            format!("{from} -> {to}: {count} ({})", names.join(", "))
        })
        .collect()
}

/// `cargo metadata` output, the fields the check reads.
#[derive(Debug, Deserialize)]
struct Metadata {
    packages: Vec<Package>,
    workspace_root: PathBuf,
}

/// A workspace package.
#[derive(Debug, Deserialize)]
struct Package {
    name: String,
    manifest_path: PathBuf,
    targets: Vec<Target>,
    #[serde(default)]
    metadata: Option<serde_json::Value>,
}

/// A build target of a package.
#[derive(Debug, Deserialize)]
struct Target {
    name: String,
    kind: Vec<String>,
    src_path: PathBuf,
}

/// `[package.metadata.layers]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayersSpec {
    order: Vec<LayerEntry>,
}

/// One entry of `order`: a module or modules sharing a layer.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum LayerEntry {
    One(String),
    Many(Vec<String>),
}

/// One crate root to check.
#[derive(Debug)]
struct CrateRoot {
    /// What findings are prefixed with: the target's name (`(bin)` added when a bin
    /// shares its name with the package's lib).
    label: String,
    /// The package's name.
    package: String,
    /// The target's root file.
    root: PathBuf,
    /// The declared layers, for the target they apply to.
    layers: Option<Layers>,
}

/// Run the check over the selected crates; exit 1 with the findings printed if any.
///
/// # Errors
/// `cargo metadata` failing, a malformed layer declaration, an unknown `--crate`, or a
/// file that cannot be read or parsed.
pub(crate) fn run(options: &Options) -> Result<ExitCode> {
    let (repo, mut roots) = crate_roots()?;
    if !options.crates.is_empty() {
        for wanted in &options.crates {
            if !roots
                .iter()
                .any(|r| &r.label == wanted || &r.package == wanted)
            {
                let have: BTreeSet<&str> = roots
                    .iter()
                    .flat_map(|r| [r.label.as_str(), r.package.as_str()])
                    .collect();
                let have: Vec<&str> = have.into_iter().collect();
                bail!(
                    "--crate {wanted}: no workspace crate of that package or target name \
                     (there are: {})",
                    have.join(", ")
                );
            }
        }
        roots.retain(|r| options.crates.contains(&r.label) || options.crates.contains(&r.package));
    }
    let (mut files, mut edges) = (0, 0);
    let mut counts: Vec<(String, BTreeMap<Rule, usize>)> = Vec::new();
    for r in &roots {
        let report = check_crate(&r.root, &repo, r.layers.as_ref())
            .with_context(|| format!("crate {}", r.label))?;
        files += report.files;
        edges += report.edges;
        if options.graph {
            println!(
                "{}: top-level module graph ({} arrows)",
                r.label,
                report.graph.len()
            );
            for line in &report.graph {
                println!("  {line}");
            }
        }
        let mut per_rule = BTreeMap::new();
        for f in &report.findings {
            println!(
                "{}: {}: {}:{}: {}",
                r.label, f.rule, f.file, f.line, f.message
            );
            *per_rule.entry(f.rule).or_insert(0) += 1;
        }
        if !per_rule.is_empty() {
            counts.push((r.label.clone(), per_rule));
        }
    }
    let checked = format!(
        "{} crates, {files} files, {edges} references checked",
        roots.len()
    );
    if counts.is_empty() {
        println!("layers: {checked}; no findings");
        return Ok(ExitCode::SUCCESS);
    }
    let total: usize = counts.iter().flat_map(|(_, c)| c.values()).sum();
    let per_crate: Vec<String> = counts
        .iter()
        .map(|(label, c)| {
            let rules: Vec<String> = c.iter().map(|(rule, n)| format!("{rule} {n}")).collect();
            format!("{label}: {}", rules.join(", "))
        })
        .collect();
    println!(
        "layers: {checked}; {total} findings in {} crates ({})",
        counts.len(),
        per_crate.join("; ")
    );
    Ok(ExitCode::FAILURE)
}

/// The workspace root and every lib and bin root of its packages, sorted by label.
fn crate_roots() -> Result<(PathBuf, Vec<CrateRoot>)> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--manifest-path",
        ])
        .arg(&manifest)
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let meta: Metadata =
        serde_json::from_slice(&out.stdout).context("reading cargo metadata's output")?;
    let repo = meta.workspace_root;
    let mut roots = Vec::new();
    for p in &meta.packages {
        let is_lib = |t: &Target| {
            t.kind.iter().any(|k| {
                matches!(
                    k.as_str(),
                    "lib" | "rlib" | "dylib" | "cdylib" | "staticlib" | "proc-macro"
                )
            })
        };
        let is_bin = |t: &Target| t.kind.iter().any(|k| k == "bin");
        let libs: Vec<&Target> = p.targets.iter().filter(|t| is_lib(t)).collect();
        let bins: Vec<&Target> = p.targets.iter().filter(|t| is_bin(t)).collect();
        let layers = read_layers(p, &repo)?;
        let layered = libs
            .first()
            .or(if bins.len() == 1 { bins.first() } else { None })
            .map(|t| t.src_path.clone());
        for t in libs.iter().chain(&bins) {
            let clash = is_bin(t) && libs.iter().any(|l| l.name == t.name);
            roots.push(CrateRoot {
                label: if clash {
                    format!("{} (bin)", t.name)
                } else {
                    t.name.clone()
                },
                package: p.name.clone(),
                root: t.src_path.clone(),
                layers: (layered.as_ref() == Some(&t.src_path))
                    .then(|| layers.clone())
                    .flatten(),
            });
        }
    }
    roots.sort_by(|a, b| a.label.cmp(&b.label));
    Ok((repo, roots))
}

/// The package's `[package.metadata.layers]`, if it declares one.
fn read_layers(p: &Package, repo: &Path) -> Result<Option<Layers>> {
    let Some(value) = p.metadata.as_ref().and_then(|m| m.get("layers")) else {
        return Ok(None);
    };
    let manifest = p
        .manifest_path
        .strip_prefix(repo)
        .unwrap_or(&p.manifest_path)
        .display()
        .to_string();
    let spec: LayersSpec = serde_json::from_value(value.clone()).with_context(|| {
        format!(
            "{manifest}: [package.metadata.layers]: expected \
             `order = [\"module\", [\"module\", \"module\"], ..]`, bottom to top"
        )
    })?;
    let text =
        std::fs::read_to_string(&p.manifest_path).with_context(|| format!("reading {manifest}"))?;
    let line = text
        .lines()
        .position(|l| l.trim_start().starts_with("[package.metadata.layers]"))
        .map_or(1, |i| i + 1);
    let order = spec
        .order
        .into_iter()
        .map(|e| match e {
            LayerEntry::One(name) => vec![name],
            LayerEntry::Many(names) => names,
        })
        .collect();
    Ok(Some(Layers {
        order,
        manifest,
        line,
    }))
}
