//! The rules over a crate's references: A (no cycle of files), B (the child subtrees of
//! every module are acyclic), C (declared layers, no upward import) and D (no module
//! names the crate root). Rule E is found while the references are read
//! ([`super::refs`]).

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use super::model::{Edge, Finding, Layers, ROOT, Rule, Tree};
use super::refs::Refs;

/// Node → successor → the references that make the arrow.
type Adjacency<'e> = BTreeMap<usize, BTreeMap<usize, Vec<&'e Edge>>>;

/// The findings of rules A–D (unsorted).
pub(crate) fn check(tree: &Tree, refs: &Refs, layers: Option<&Layers>) -> Vec<Finding> {
    let mut findings = file_cycles(tree, &refs.edges);
    findings.extend(sibling_cycles(tree, &refs.edges));
    if let Some(layers) = layers {
        findings.extend(layer_order(tree, &refs.edges, layers));
    }
    let root = &tree.files[ROOT].display;
    findings.extend(refs.to_root.iter().map(|e| Finding {
        rule: Rule::D,
        file: tree.files[e.from].display.clone(),
        line: e.line,
        message: format!(
            "{} {} the crate root ({root}); name the module that defines it",
            e.names_list(),
            if e.names.len() == 1 { "names" } else { "name" },
        ),
    }));
    findings
}

/// Rule A: one finding per strongly connected component of the file graph.
fn file_cycles(tree: &Tree, edges: &[Edge]) -> Vec<Finding> {
    let mut adj = Adjacency::new();
    for e in edges {
        adj.entry(e.from)
            .or_default()
            .entry(e.to)
            .or_default()
            .push(e);
    }
    let display = |f: usize| tree.files[f].display.clone();
    components(&adj, &display)
        .into_iter()
        .map(|comp| {
            let cycle = shortest_cycle(&adj, &comp, comp[0]);
            let (file, line) = first_site(tree, &adj, &cycle);
            let members: Vec<String> = comp.iter().map(|&f| tree.file_module_path(f)).collect();
            let path: Vec<String> = cycle.iter().map(|&f| display(f)).collect();
            let arrows = arrows(tree, &adj, &cycle, false);
            Finding {
                rule: Rule::A,
                file,
                line,
                message: format!(
                    "{} files import each other in a cycle ({}): {}; {arrows}",
                    comp.len(),
                    members.join(", "),
                    path.join(" -> "),
                ),
            }
        })
        .collect()
}

/// Rule B: for every file, its child subtrees (each collapsed into one node) must not
/// import each other in a cycle.
fn sibling_cycles(tree: &Tree, edges: &[Edge]) -> Vec<Finding> {
    let mut findings = Vec::new();
    for parent in 0..tree.files.len() {
        let mut adj = Adjacency::new();
        for e in edges {
            let (Some(a), Some(b)) = (
                tree.child_towards(parent, e.from),
                tree.child_towards(parent, e.to),
            ) else {
                continue;
            };
            if a != b {
                adj.entry(a).or_default().entry(b).or_default().push(e);
            }
        }
        if adj.is_empty() {
            continue;
        }
        let name = |f: usize| tree.modules[tree.files[f].module].name.clone();
        for comp in components(&adj, &name) {
            let cycle = shortest_cycle(&adj, &comp, comp[0]);
            let (file, line) = first_site(tree, &adj, &cycle);
            let members: Vec<String> = comp.iter().map(|&f| name(f)).collect();
            let path: Vec<String> = cycle.iter().map(|&f| name(f)).collect();
            let arrows = arrows(tree, &adj, &cycle, true);
            findings.push(Finding {
                rule: Rule::B,
                file,
                line,
                message: format!(
                    "{} child modules of `{}` ({}) import each other in a cycle ({}): {}; \
                     {arrows}",
                    comp.len(),
                    tree.file_module_path(parent),
                    tree.files[parent].display,
                    members.join(", "),
                    path.join(" -> "),
                ),
            });
        }
    }
    findings
}

/// Rule C: every top-level module in exactly one layer, and no edge from a lower layer's
/// subtree into a higher one's.
fn layer_order(tree: &Tree, edges: &[Edge], layers: &Layers) -> Vec<Finding> {
    let mut findings = Vec::new();
    let at_manifest = |message: String| Finding {
        rule: Rule::C,
        file: layers.manifest.clone(),
        line: layers.line,
        message,
    };
    let tops: BTreeMap<&str, usize> = tree.modules[ROOT]
        .children
        .iter()
        .filter(|&(_, &m)| tree.modules[m].file != ROOT)
        .map(|(name, &m)| (name.as_str(), m))
        .collect();
    let mut layer_of: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, layer) in layers.order.iter().enumerate() {
        if layer.is_empty() {
            findings.push(at_manifest(format!(
                "layer {} of [package.metadata.layers] order is empty",
                i + 1
            )));
        }
        for name in layer {
            if let Some(prev) = layer_of.insert(name, i) {
                findings.push(at_manifest(if prev == i {
                    format!("module `{name}` is named twice in {}", layers.label(i))
                } else {
                    format!(
                        "module `{name}` is in {} and in {}; a module belongs to one layer",
                        layers.label(prev),
                        layers.label(i)
                    )
                }));
            }
            if !tops.contains_key(name.as_str()) {
                let have: Vec<&str> = tops.keys().copied().collect();
                findings.push(at_manifest(format!(
                    "{} names `{name}`, which is no top-level module of {} (there are: {})",
                    layers.label(i),
                    tree.files[ROOT].display,
                    have.join(", ")
                )));
            }
        }
    }
    for (&name, &m) in &tops {
        if !layer_of.contains_key(name) {
            let file = &tree.files[tree.modules[m].file];
            findings.push(Finding {
                rule: Rule::C,
                file: tree.files[ROOT].display.clone(),
                line: file.decl_line,
                message: format!(
                    "top-level module `{name}` ({}) is in no layer of {} \
                     [package.metadata.layers] order; add it to the layer it belongs to",
                    file.display, layers.manifest
                ),
            });
        }
    }
    for e in edges {
        let (Some(a), Some(b)) = (tree.top_level(e.from), tree.top_level(e.to)) else {
            continue;
        };
        let (name_a, name_b) = (&tree.modules[a].name, &tree.modules[b].name);
        let (Some(&la), Some(&lb)) = (layer_of.get(name_a.as_str()), layer_of.get(name_b.as_str()))
        else {
            continue;
        };
        if lb > la {
            findings.push(Finding {
                rule: Rule::C,
                file: tree.files[e.from].display.clone(),
                line: e.line,
                message: format!(
                    "upward import {} (into {}): `{name_a}` in {} takes from `{name_b}` in {}; \
                     a module imports only from its own layer and the ones below it",
                    e.names_list(),
                    tree.files[e.to].display,
                    layers.label(la),
                    layers.label(lb),
                ),
            });
        }
    }
    findings
}

/// The strongly connected components of more than one node (Tarjan), each sorted by
/// `key`, the components in the order of their first node's key.
fn components(adj: &Adjacency<'_>, key: &dyn Fn(usize) -> String) -> Vec<Vec<usize>> {
    struct Tarjan<'a, 'e> {
        adj: &'a Adjacency<'e>,
        index: BTreeMap<usize, usize>,
        low: BTreeMap<usize, usize>,
        stack: Vec<usize>,
        on_stack: BTreeSet<usize>,
        out: Vec<Vec<usize>>,
    }
    impl Tarjan<'_, '_> {
        fn visit(&mut self, v: usize) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on_stack.insert(v);
            let succ: Vec<usize> = self
                .adj
                .get(&v)
                .map(|s| s.keys().copied().collect())
                .unwrap_or_default();
            for w in succ {
                if !self.index.contains_key(&w) {
                    self.visit(w);
                    let lw = self.low[&w];
                    let lv = self.low.get_mut(&v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if self.on_stack.contains(&w) {
                    let iw = self.index[&w];
                    let lv = self.low.get_mut(&v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[&v] == self.index[&v] {
                let mut comp = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on_stack.remove(&w);
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = Tarjan {
        adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    let nodes: Vec<usize> = adj.keys().copied().collect();
    for v in nodes {
        if !t.index.contains_key(&v) {
            t.visit(v);
        }
    }
    let mut out = t.out;
    for comp in &mut out {
        comp.sort_by_key(|&n| key(n));
    }
    out.sort_by_key(|comp| key(comp[0]));
    out
}

/// The shortest cycle through `start` inside `comp` (breadth first, successors in index
/// order), as `[start, .., start]`.
fn shortest_cycle(adj: &Adjacency<'_>, comp: &[usize], start: usize) -> Vec<usize> {
    let inside: BTreeSet<usize> = comp.iter().copied().collect();
    let mut prev: BTreeMap<usize, usize> = BTreeMap::new();
    let mut queue = VecDeque::from([start]);
    while let Some(u) = queue.pop_front() {
        for &v in adj.get(&u).into_iter().flat_map(BTreeMap::keys) {
            if v == start {
                let mut path = vec![start, u];
                let mut at = u;
                while at != start {
                    at = prev[&at];
                    path.push(at);
                }
                path.reverse();
                return path;
            }
            if inside.contains(&v) && !prev.contains_key(&v) {
                prev.insert(v, u);
                queue.push_back(v);
            }
        }
    }
    unreachable!("a strongly connected component has a cycle through each node")
}

/// The references of arrow `u -> v`, by file and line.
fn arrow_edges<'e>(tree: &Tree, adj: &Adjacency<'e>, u: usize, v: usize) -> Vec<&'e Edge> {
    let mut edges = adj[&u][&v].clone();
    edges.sort_by(|a, b| {
        (&tree.files[a.from].display, a.line).cmp(&(&tree.files[b.from].display, b.line))
    });
    edges
}

/// File and line of the first reference along `cycle`.
fn first_site(tree: &Tree, adj: &Adjacency<'_>, cycle: &[usize]) -> (String, usize) {
    let e = arrow_edges(tree, adj, cycle[0], cycle[1])[0];
    (tree.files[e.from].display.clone(), e.line)
}

/// `file:line takes `names`` for each arrow of `cycle`; `into`: also name the file each
/// first reference resolves to (rule B, where arrows join subtrees).
fn arrows(tree: &Tree, adj: &Adjacency<'_>, cycle: &[usize], into: bool) -> String {
    let parts: Vec<String> = cycle
        .windows(2)
        .map(|w| {
            let edges = arrow_edges(tree, adj, w[0], w[1]);
            let first = edges[0];
            let mut s = format!(
                "{}:{} takes {}",
                tree.files[first.from].display,
                first.line,
                first.names_list()
            );
            if into {
                s.push_str(&format!(" (in {})", tree.files[first.to].display));
                match edges.len() {
                    1 => {}
                    2 => s.push_str(" and 1 more reference"),
                    n => s.push_str(&format!(" and {} more references", n - 1)),
                }
            } else if edges.len() > 1 {
                let lines: Vec<String> = edges[1..].iter().map(|e| e.line.to_string()).collect();
                s.push_str(&format!(" (also lines {})", lines.join(", ")));
            }
            s
        })
        .collect();
    parts.join("; ")
}
