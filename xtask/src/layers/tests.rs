//! The check on fixture mini-crates written into a temporary directory (no cargo
//! metadata): a clean layered crate passes, and each rule fails on a fixture that breaks
//! it once, at the file and line asserted.

use super::model::{Layers, Rule};
use super::{Package, Report, check_crate, read_layers};

/// Write `files` (paths under the fixture root) and check `src/lib.rs`.
fn check(files: &[(&str, &str)], layers: Option<&Layers>) -> Report {
    let dir = tempfile::tempdir().unwrap();
    for (path, text) in files {
        let path = dir.path().join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    check_crate(&dir.path().join("src/lib.rs"), dir.path(), layers).unwrap()
}

/// Layers bottom to top, declared at `Cargo.toml:7`.
fn layers(order: &[&[&str]]) -> Layers {
    Layers {
        order: order
            .iter()
            .map(|l| l.iter().map(|s| (*s).to_owned()).collect())
            .collect(),
        manifest: "Cargo.toml".to_owned(),
        line: 7,
    }
}

/// (rule, file, line) of each finding.
fn sites(report: &Report) -> Vec<(Rule, &str, usize)> {
    report
        .findings
        .iter()
        .map(|f| (f.rule, f.file.as_str(), f.line))
        .collect()
}

/// Two top-level modules, `low` below `high`; `low.rs` is the caller's.
fn low_high(low: &str) -> Report {
    let lib = "mod high;\nmod low;\n";
    let high = "pub(crate) fn g() -> u32 { 1 }\npub(crate) fn f() {}\n";
    check(
        &[
            ("src/lib.rs", lib),
            ("src/high.rs", high),
            ("src/low.rs", low),
        ],
        Some(&layers(&[&["low"], &["high"]])),
    )
}

#[test]
fn a_clean_layered_crate_passes() {
    let lib = "mod base;\nmod model;\n#[path = \"planning.rs\"]\nmod plan;\n\npub use plan::run;\n";
    let base = "pub(crate) fn unit() -> f64 { 1.0 }\n";
    let model = "mod jerk;\n\nuse crate::base::unit;\npub(crate) use jerk::Max;\n\n\
                 pub(crate) fn m() -> f64 { unit() * jerk::MAX }\n\
                 macro_rules! one { () => { $crate::base::unit() }; }\n";
    let jerk = "use super::super::base::unit;\n\npub(crate) const MAX: f64 = 2.0;\n\
                pub(crate) struct Max;\nfn f() -> f64 { unit() }\n";
    let plan = "mod inner;\n\nuse crate::model::m;\n\n\
                pub fn run() -> f64 { format!(\"{}\", m()).len() as f64 + inner::ONE }\n";
    let inner = "pub(super) const ONE: f64 = 1.0;\n";
    let report = check(
        &[
            ("src/lib.rs", lib),
            ("src/base.rs", base),
            ("src/model.rs", model),
            ("src/model/jerk.rs", jerk),
            ("src/planning.rs", plan),
            ("src/inner.rs", inner),
        ],
        Some(&layers(&[&["base"], &["model"], &["plan"]])),
    );
    assert_eq!(sites(&report), []);
    assert_eq!(report.files, 6);
    // lib -> plan, model -> base (use + `$crate` in the macro, no rule E), model -> jerk
    // (use + bare child path in code, no rule E), jerk -> base, plan -> model, plan ->
    // inner (the `#[path]` file declares its children next to itself).
    assert_eq!(report.edges, 8);
    assert_eq!(
        report.graph,
        [
            "model -> base: 3 (crate::base::unit, super::super::base::unit)",
            "plan -> model: 1 (crate::model::m)",
        ]
    );
}

#[test]
fn an_upward_use_is_rule_c() {
    let report = low_high("use crate::high::g;\n\npub(crate) fn f() -> u32 { g() }\n");
    assert_eq!(sites(&report), [(Rule::C, "src/low.rs", 1)]);
    let message = &report.findings[0].message;
    assert!(message.contains("`crate::high::g`"), "{message}");
    assert!(message.contains("`low` in layer 1 (`low`)"), "{message}");
    assert!(message.contains("`high` in layer 2 (`high`)"), "{message}");
}

#[test]
fn an_upward_inline_path_in_a_body_is_rules_c_and_e() {
    let report = low_high("pub(crate) fn f() -> u32 {\n    crate::high::g() + 1\n}\n");
    assert_eq!(
        sites(&report),
        [(Rule::C, "src/low.rs", 2), (Rule::E, "src/low.rs", 2)]
    );
    assert!(report.findings[1].message.contains("`crate::high::g`"));
}

#[test]
fn an_upward_path_inside_format_is_seen() {
    let low = "pub(crate) fn f() -> String {\n    format!(\"{}\", crate::high::g())\n}\n";
    let report = low_high(low);
    assert_eq!(
        sites(&report),
        [(Rule::C, "src/low.rs", 2), (Rule::E, "src/low.rs", 2)]
    );
}

#[test]
fn an_upward_serde_function_string_is_seen() {
    let low = "use serde::Deserialize;\n\n#[derive(Deserialize)]\nstruct S {\n    \
               #[serde(default, deserialize_with = \"crate::high::f\")]\n    x: u32,\n}\n";
    let report = low_high(low);
    assert_eq!(
        sites(&report),
        [(Rule::C, "src/low.rs", 5), (Rule::E, "src/low.rs", 5)]
    );
    assert!(report.findings[1].message.contains("serde attribute"));
}

#[test]
fn two_top_level_siblings_importing_each_other_are_rules_a_and_b() {
    let report = check(
        &[
            ("src/lib.rs", "mod a;\nmod b;\n"),
            ("src/a.rs", "use crate::b::Y;\npub(crate) struct X;\n"),
            ("src/b.rs", "pub(crate) struct Y;\n\nuse crate::a::X;\n"),
        ],
        None,
    );
    assert_eq!(
        sites(&report),
        [(Rule::A, "src/a.rs", 1), (Rule::B, "src/a.rs", 1)]
    );
    let a = &report.findings[0].message;
    assert!(a.contains("src/a.rs -> src/b.rs -> src/a.rs"), "{a}");
    assert!(a.contains("src/b.rs:3 takes `crate::a::X`"), "{a}");
    let b = &report.findings[1].message;
    assert!(
        b.contains("child modules of `crate`") && b.contains("a -> b -> a"),
        "{b}"
    );
}

#[test]
fn sibling_subtrees_in_a_cycle_without_a_file_cycle_are_rule_b() {
    let report = check(
        &[
            ("src/lib.rs", "mod m;\n"),
            ("src/m.rs", "mod a;\nmod b;\n"),
            (
                "src/m/a.rs",
                "use super::b::inner::X;\npub(crate) struct Y;\n",
            ),
            ("src/m/b.rs", "mod inner;\n\nuse super::a::Y;\n"),
            ("src/m/b/inner.rs", "pub(crate) struct X;\n"),
        ],
        None,
    );
    assert_eq!(sites(&report), [(Rule::B, "src/m/a.rs", 1)]);
    let message = &report.findings[0].message;
    assert!(
        message.contains("child modules of `m` (src/m.rs)"),
        "{message}"
    );
    assert!(message.contains("(in src/m/b/inner.rs)"), "{message}");
    assert!(
        message.contains("src/m/b.rs:3 takes `super::a::Y`"),
        "{message}"
    );
}

#[test]
fn a_glob_of_the_parent_and_its_re_export_of_the_child_are_a_file_cycle() {
    let report = check(
        &[
            ("src/lib.rs", "mod a;\n"),
            (
                "src/a.rs",
                "mod child;\npub use child::X;\npub(crate) struct Y;\n",
            ),
            ("src/a/child.rs", "use super::*;\n\npub struct X(Y);\n"),
        ],
        None,
    );
    assert_eq!(sites(&report), [(Rule::A, "src/a.rs", 2)]);
    let message = &report.findings[0].message;
    assert!(
        message.contains("src/a.rs -> src/a/child.rs -> src/a.rs"),
        "{message}"
    );
    assert!(message.contains("src/a.rs:2 takes `child::X`"), "{message}");
    assert!(
        message.contains("src/a/child.rs:1 takes `super::*`"),
        "{message}"
    );
}

#[test]
fn naming_a_root_re_export_is_rule_d() {
    let report = check(
        &[
            ("src/lib.rs", "mod a;\nmod b;\n\npub use b::Reexported;\n"),
            ("src/a.rs", "\nuse crate::Reexported;\n"),
            ("src/b.rs", "pub struct Reexported;\n"),
        ],
        None,
    );
    assert_eq!(sites(&report), [(Rule::D, "src/a.rs", 2)]);
    let message = &report.findings[0].message;
    assert!(message.contains("`crate::Reexported` names the crate root (src/lib.rs)"));
    assert!(
        message.contains("name the module that defines it"),
        "{message}"
    );
}

#[test]
fn an_inline_crate_path_is_rule_e() {
    let report = check(
        &[
            ("src/lib.rs", "mod a;\nmod b;\n"),
            (
                "src/a.rs",
                "pub(crate) fn f() -> u32 {\n    1\n        + crate::b::g()\n}\n",
            ),
            ("src/b.rs", "pub(crate) fn g() -> u32 { 1 }\n"),
        ],
        None,
    );
    assert_eq!(sites(&report), [(Rule::E, "src/a.rs", 3)]);
    assert!(report.findings[0].message.contains("`crate::b::g`"));
}

#[test]
fn a_use_inside_a_body_is_rule_e() {
    let report = check(
        &[
            ("src/lib.rs", "mod a;\nmod b;\n"),
            (
                "src/a.rs",
                "fn f() -> u32 {\n    use crate::b::g;\n    g()\n}\n",
            ),
            ("src/b.rs", "pub(crate) fn g() -> u32 { 1 }\n"),
        ],
        None,
    );
    assert_eq!(sites(&report), [(Rule::E, "src/a.rs", 2)]);
    let message = &report.findings[0].message;
    assert!(
        message.contains("`use crate::b::g` (inside a body)"),
        "{message}"
    );
    assert_eq!(report.edges, 1);
}

#[test]
fn a_module_in_no_layer_and_a_missing_or_doubled_one_are_rule_c() {
    let files = [
        ("src/lib.rs", "mod high;\nmod low;\n\nmod extra;\n"),
        ("src/high.rs", ""),
        ("src/low.rs", ""),
        ("src/extra.rs", ""),
    ];
    let report = check(&files, Some(&layers(&[&["low"], &["high"]])));
    assert_eq!(sites(&report), [(Rule::C, "src/lib.rs", 4)]);
    assert!(
        report.findings[0]
            .message
            .contains("`extra` (src/extra.rs) is in no layer")
    );

    let report = check(
        &files,
        Some(&layers(&[&["low", "extra"], &["high", "low", "ghost"]])),
    );
    assert_eq!(
        sites(&report),
        [(Rule::C, "Cargo.toml", 7), (Rule::C, "Cargo.toml", 7)]
    );
    let messages: Vec<&str> = report.findings.iter().map(|f| f.message.as_str()).collect();
    assert!(messages[0].contains("layer 2 (`high`, `low`, `ghost`) names `ghost`"));
    assert!(messages[1].contains("`low` is in layer 1 (`low`, `extra`) and in layer 2"));
}

#[test]
fn test_code_is_ignored() {
    let low = "pub(crate) fn f() {}\n\n#[cfg(test)]\nuse crate::high::g;\n\n\
               #[cfg(test)]\nfn helper() -> u32 {\n    crate::high::g()\n}\n\n\
               #[cfg(test)]\nmod tests {\n    use crate::high::g;\n    \
               fn t() { super::super::high::f() }\n}\n\n\
               #[cfg(all(test, unix))]\nmod absent;\n";
    let lib = "mod high;\nmod low;\n\n#[cfg(test)]\nmod tests;\n";
    let tests = "use crate::low::f;\nuse crate::high::g;\nmod missing_too;\n";
    let report = check(
        &[
            ("src/lib.rs", lib),
            (
                "src/high.rs",
                "pub(crate) fn g() -> u32 { 1 }\npub(crate) fn f() {}\n",
            ),
            ("src/low.rs", low),
            ("src/tests.rs", tests),
        ],
        Some(&layers(&[&["low"], &["high"]])),
    );
    assert_eq!(sites(&report), []);
    assert_eq!(
        report.files, 3,
        "tests.rs and low/absent.rs are not part of the tree"
    );
    assert_eq!(report.edges, 0);
}

#[test]
fn visibility_restrictions_are_not_paths() {
    let inner = "pub(in crate::low) fn f() {}\npub(crate) struct S;\npub(super) fn g() {}\n\
                 pub(self) fn h() {}\n";
    let report = check(
        &[
            ("src/lib.rs", "mod low;\n"),
            ("src/low.rs", "mod inner;\n"),
            ("src/low/inner.rs", inner),
        ],
        None,
    );
    assert_eq!(sites(&report), []);
    assert_eq!(report.edges, 0);
}

#[test]
fn the_layer_declaration_is_read_from_package_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = dir.path().join("crates/x/Cargo.toml");
    std::fs::create_dir_all(manifest.parent().unwrap()).unwrap();
    let toml = "[package]\nname = \"x\"\n\n[package.metadata.layers]\norder = [\"base\", \
                [\"check\", \"retime\"], \"plan\"]\n";
    std::fs::write(&manifest, toml).unwrap();
    let package = |layers: serde_json::Value| Package {
        name: "x".to_owned(),
        manifest_path: manifest.clone(),
        targets: Vec::new(),
        metadata: Some(serde_json::json!({ "layers": layers })),
    };
    let read = read_layers(
        &package(serde_json::json!({"order": ["base", ["check", "retime"], "plan"]})),
        dir.path(),
    )
    .unwrap()
    .unwrap();
    assert_eq!(read, {
        let mut l = layers(&[&["base"], &["check", "retime"], &["plan"]]);
        l.manifest = "crates/x/Cargo.toml".to_owned();
        l.line = 4;
        l
    });
    let err = read_layers(&package(serde_json::json!({"oder": ["base"]})), dir.path()).unwrap_err();
    assert!(
        format!("{err:#}").contains("crates/x/Cargo.toml: [package.metadata.layers]"),
        "{err:#}"
    );
}

/// The planner's declared layers, bottom to top, as `crates/planner/Cargo.toml` has them
/// (asserted against the file, so the test follows a change of the declaration).
fn planner_layers(repo: &std::path::Path) -> Layers {
    let order = ["base", "model", "check", "retime", "search", "plan"];
    let manifest = std::fs::read_to_string(repo.join("crates/planner/Cargo.toml")).unwrap();
    let declared = format!("order = [{}]", order.map(|l| format!("\"{l}\"")).join(", "));
    assert!(
        manifest.contains(&declared),
        "the planner declares {declared}"
    );
    let single: Vec<[&str; 1]> = order.iter().map(|l| [*l]).collect();
    let order: Vec<&[&str]> = single.iter().map(|l| &l[..]).collect();
    layers(&order)
}

/// Copy the directory tree `from` into `to`.
fn copy_tree(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

#[test]
fn the_planner_is_layered_and_one_upward_import_breaks_it() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let layers = planner_layers(&repo);
    let clean = check_crate(
        &repo.join("crates/planner/src/lib.rs"),
        &repo,
        Some(&layers),
    )
    .unwrap();
    assert_eq!(sites(&clean), [], "the planner as it is has no finding");
    assert!(
        clean.files > 40,
        "the whole crate was read: {} files",
        clean.files
    );
    // The same crate with one import from the bottom layer into the search layer.
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&repo.join("crates/planner/src"), &dir.path().join("src"));
    let penalty = dir.path().join("src/base/penalty.rs");
    let text = std::fs::read_to_string(&penalty).unwrap();
    let at = text.find("\nuse ").unwrap() + 1;
    let line = text[..at].lines().count() + 1;
    let broken = format!(
        "{}use crate::search::rounds::RoundsReport;\n{}",
        &text[..at],
        &text[at..]
    );
    std::fs::write(&penalty, broken).unwrap();
    let report = check_crate(&dir.path().join("src/lib.rs"), dir.path(), Some(&layers)).unwrap();
    let c: Vec<_> = sites(&report)
        .into_iter()
        .filter(|(rule, _, _)| *rule == Rule::C)
        .collect();
    assert_eq!(
        c,
        [(Rule::C, "src/base/penalty.rs", line)],
        "{:?}",
        report.findings
    );
    // It also closes a cycle (search imports from base): rule A names it too.
    assert!(sites(&report).iter().any(|(rule, _, _)| *rule == Rule::A));
}
