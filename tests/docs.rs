//! Docs that cannot drift: every section reference into `docs/design.md` names a section that
//! exists, every relative link of the Markdown pages points at a file (and an anchor at a
//! heading) that exists, the module lists of the crates' docs name exactly their public
//! modules, and the figures quoted in more than one place agree.

use std::{
    collections::BTreeSet,
    fs,
    path::{Path, PathBuf},
};

/// The repository's root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Reads a file of the repository, by its path from the root.
fn read(path: &str) -> String {
    fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Directories never scanned: build output, virtual environments, fuzzing inputs, version
/// control.
fn skipped(relative: &Path) -> bool {
    let text = relative.to_string_lossy().replace('\\', "/");
    text == "fuzz/corpus"
        || text == "fuzz/artifacts"
        || relative.file_name().is_some_and(|name| {
            let name = name.to_string_lossy();
            name == "target" || name.starts_with('.') || name == "__pycache__"
        })
}

/// Every file under `dir` (relative to the root) whose extension is one of `extensions`.
fn files(dir: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(root().join(dir)) else {
        return;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        let relative = path.strip_prefix(root()).unwrap().to_path_buf();
        if skipped(&relative) {
            continue;
        }
        if path.is_dir() {
            files(&relative, extensions, out);
        } else if path
            .extension()
            .is_some_and(|e| extensions.contains(&e.to_string_lossy().as_ref()))
        {
            out.push(relative);
        }
    }
}

/// The numbers of the sections of `docs/design.md`: `N` for a heading `## N. …`, `N.M` for
/// `### N.M …`.
fn design_sections() -> BTreeSet<String> {
    let mut sections = BTreeSet::new();
    for (level, title) in headings(&read("docs/design.md")) {
        if !(2..=3).contains(&level) {
            continue;
        }
        let number = title.split_whitespace().next().unwrap_or("");
        let number = number.strip_suffix('.').unwrap_or(number);
        if !number.is_empty() && number.split('.').all(|p| p.parse::<u32>().is_ok()) {
            sections.insert(number.to_string());
        }
    }
    sections
}

/// Documents other than `docs/design.md` that the sources cite by section; a `§` after one of
/// them on the same line is theirs.
const OTHER_DOCUMENTS: &[&str] = &["RM0090"];

/// The section numbers cited on `line` as `§N` or `§N.M` (a sentence's full stop after the
/// number is not part of it), except those citing another document.
fn section_references(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (at, _) in line.match_indices('§') {
        let before = &line[..at];
        if OTHER_DOCUMENTS.iter().any(|d| before.contains(d)) {
            continue;
        }
        let number: String = line[at + '§'.len_utf8()..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        let number = number.trim_end_matches('.');
        if !number.is_empty() {
            found.push(number.to_string());
        }
    }
    found
}

#[test]
fn every_section_reference_names_a_section_of_the_design_notes() {
    let sections = design_sections();
    assert!(
        sections.contains("1") && sections.contains("3.8"),
        "{sections:?}"
    );
    let mut scanned = Vec::new();
    files(
        Path::new(""),
        &["rs", "md", "py", "pyi", "toml"],
        &mut scanned,
    );
    let mut checked = 0;
    let mut wrong = Vec::new();
    for path in &scanned {
        let Ok(text) = fs::read_to_string(root().join(path)) else {
            continue;
        };
        for (k, line) in text.lines().enumerate() {
            for number in section_references(line) {
                checked += 1;
                if !sections.contains(&number) {
                    wrong.push(format!("{}:{}: §{number}", path.display(), k + 1));
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} references found: is the scan right?"
    );
    assert!(
        wrong.is_empty(),
        "references to sections docs/design.md does not have (it has {sections:?}):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn a_section_reference_is_read_up_to_its_number() {
    assert_eq!(section_references("see §3.8."), ["3.8"]);
    assert_eq!(
        section_references("(§5), and §15.2, §1"),
        ["5", "15.2", "1"]
    );
    assert_eq!(
        section_references("(RM0090, §18, §14)"),
        Vec::<String>::new()
    );
    assert_eq!(section_references("§N or §"), Vec::<String>::new());
}

/// The Markdown lines outside fenced code blocks, with their line numbers (from 1).
fn prose(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut lines = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            lines.push((k + 1, line));
        }
    }
    lines
}

/// The headings of a Markdown text outside code blocks: level and title.
fn headings(text: &str) -> Vec<(usize, String)> {
    prose(text)
        .into_iter()
        .filter_map(|(_, line)| {
            let level = line.chars().take_while(|c| *c == '#').count();
            let title = line[level..].strip_prefix(' ')?;
            (level > 0).then(|| (level, title.trim().to_string()))
        })
        .collect()
}

/// GitHub's anchor of a heading: lower case, punctuation dropped except `-` and `_`, spaces
/// as `-`.
fn slug(title: &str) -> String {
    title
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown text's headings, a repeated one numbered as GitHub does.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for (_, title) in headings(text) {
        let base = slug(&title);
        let mut anchor = base.clone();
        let mut n = 0;
        while seen.contains(&anchor) {
            n += 1;
            anchor = format!("{base}-{n}");
        }
        seen.insert(anchor);
    }
    seen
}

/// The targets of the inline links `[text](target)` on a line, outside inline code.
fn link_targets(line: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut in_code = false;
    let bytes = line.as_bytes();
    let mut k = 0;
    while k < bytes.len() {
        match bytes[k] {
            b'`' => in_code = !in_code,
            b']' if !in_code && bytes.get(k + 1) == Some(&b'(') => {
                if let Some(end) = line[k + 2..].find(')') {
                    let target = line[k + 2..k + 2 + end].split_whitespace().next();
                    targets.extend(target.map(String::from));
                    k += 2 + end;
                }
            }
            _ => {}
        }
        k += 1;
    }
    targets
}

#[test]
fn every_relative_link_of_the_pages_points_at_what_exists() {
    let mut pages = vec![PathBuf::from("README.md")];
    files(Path::new("docs"), &["md"], &mut pages);
    for dir in ["crates", "firmware"] {
        let mut all = Vec::new();
        files(Path::new(dir), &["md"], &mut all);
        pages.extend(all.into_iter().filter(|p| p.ends_with("README.md")));
    }
    let mut checked = 0;
    let mut wrong = Vec::new();
    for page in &pages {
        let text = read(&page.to_string_lossy());
        for (line_number, line) in prose(&text) {
            for target in link_targets(line) {
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (file, anchor) = match target.split_once('#') {
                    Some((file, anchor)) => (file, Some(anchor)),
                    None => (target.as_str(), None),
                };
                let here = format!("{}:{line_number}: ({target})", page.display());
                let resolved = if file.is_empty() {
                    page.clone()
                } else {
                    page.parent().unwrap_or(Path::new("")).join(file)
                };
                let path = root().join(&resolved);
                if !path.exists() {
                    wrong.push(format!("{here}: no file {}", resolved.display()));
                    continue;
                }
                if let Some(anchor) = anchor {
                    let text = fs::read_to_string(&path).unwrap_or_default();
                    if path.extension().is_some_and(|e| e == "md")
                        && !anchors(&text).contains(anchor)
                    {
                        wrong.push(format!("{here}: no heading with the anchor #{anchor}"));
                    }
                }
            }
        }
    }
    assert!(checked > 20, "only {checked} links found in {pages:?}");
    assert!(wrong.is_empty(), "broken links:\n{}", wrong.join("\n"));
}

#[test]
fn links_and_anchors_are_read_as_github_does() {
    assert_eq!(
        slug("5.1 The move protocol (`twinworm_control::sim::Move`)"),
        "51-the-move-protocol-twinworm_controlsimmove"
    );
    assert_eq!(slug("7. Budgets"), "7-budgets");
    assert_eq!(
        link_targets("a [b](c.md#d) `[e](f)` [g](h \"t\")"),
        ["c.md#d", "h"]
    );
    let text = "# A\n```sh\n# not a heading\n```\n## A\n";
    assert_eq!(
        anchors(text),
        BTreeSet::from(["a".to_string(), "a-1".to_string()])
    );
}

/// The modules a crate's doc lists: the name at the head of each bullet (`- [`x`]` or
/// `- `x``), and the other links in bullets that name a public module. Empty when the doc
/// lists no modules.
fn listed_modules(lib: &str, public: &BTreeSet<String>) -> BTreeSet<String> {
    let mut listed = BTreeSet::new();
    let mut in_bullet = false;
    for line in lib.lines() {
        let Some(doc) = line.strip_prefix("//!") else {
            continue;
        };
        let doc = doc.trim_start();
        if let Some(item) = doc.strip_prefix("- ") {
            in_bullet = true;
            let item = item.strip_prefix('[').unwrap_or(item);
            if let Some(name) = item
                .strip_prefix('`')
                .and_then(|rest| rest.split('`').next())
                .filter(|name| !name.contains("::"))
            {
                listed.insert(name.to_string());
            }
        } else if doc.is_empty() {
            in_bullet = false;
        }
        if in_bullet {
            for name in public {
                if doc.contains(&format!("[`{name}`]")) {
                    listed.insert(name.clone());
                }
            }
        }
    }
    listed
}

/// The names a crate root makes public as modules: `pub mod x;` and `pub use a as x;`.
fn public_modules(lib: &str) -> BTreeSet<String> {
    lib.lines()
        .filter_map(|line| {
            let line = line.trim();
            if let Some(name) = line.strip_prefix("pub mod ") {
                return name.strip_suffix(';').map(String::from);
            }
            let (_, alias) = line.strip_prefix("pub use ")?.split_once(" as ")?;
            alias.strip_suffix(';').map(String::from)
        })
        .collect()
}

#[test]
fn the_module_lists_of_the_crate_docs_name_exactly_their_public_modules() {
    // The crates whose docs list their modules; the others (fuzzy, fuzzy-io, plant, hil, mcap)
    // describe theirs in prose (their bullets list types or features), and `list_nothing` pins
    // that no bullet there names one of their modules.
    let listing = [
        "src/lib.rs",
        "crates/control/src/lib.rs",
        "crates/lab/src/lib.rs",
        "crates/link/src/lib.rs",
        "crates/pytwinworm/src/lib.rs",
    ];
    let mut wrong = Vec::new();
    for path in listing {
        let lib = read(path);
        let public = public_modules(&lib);
        let listed = listed_modules(&lib, &public);
        assert!(public.len() >= 2, "{path}: {public:?}");
        if listed != public {
            wrong.push(format!(
                "{path}: listed but not public: {:?}; public but not listed: {:?}",
                listed.difference(&public).collect::<Vec<_>>(),
                public.difference(&listed).collect::<Vec<_>>()
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    let list_nothing = [
        "crates/fuzzy/src/lib.rs",
        "crates/fuzzy-io/src/lib.rs",
        "crates/plant/src/lib.rs",
        "crates/hil/src/lib.rs",
        "crates/mcap/src/lib.rs",
    ];
    for path in list_nothing {
        let lib = read(path);
        let public = public_modules(&lib);
        let listed: Vec<_> = listed_modules(&lib, &public)
            .intersection(&public)
            .cloned()
            .collect();
        assert!(
            listed.is_empty(),
            "{path} now lists modules {listed:?}: add it to the checked crates"
        );
    }
}

/// The first fenced block of a Markdown text that opens with ```` ```rust ````, as its lines.
fn first_rust_block(markdown: &str) -> Option<Vec<String>> {
    let mut lines = markdown.lines();
    lines.by_ref().find(|l| l.trim() == "```rust")?;
    let block: Vec<String> = lines
        .take_while(|l| !l.trim_start().starts_with("```"))
        .map(String::from)
        .collect();
    Some(block)
}

/// The first doctest of a crate root's `//!` docs, without its hidden (`# `) lines.
fn first_doctest(lib: &str) -> Option<Vec<String>> {
    let docs: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .collect();
    // The first fenced block that rustdoc runs: opened by a bare fence or ```rust (a closing
    // fence of a ```text block is not an opening one).
    let mut open: Option<&str> = None;
    let mut start = None;
    for (i, l) in docs.iter().enumerate() {
        let t = l.trim();
        if let Some(fence) = t.strip_prefix("```") {
            match open {
                None if fence.is_empty() || fence == "rust" => {
                    start = Some(i);
                    break;
                }
                None => open = Some(fence),
                Some(_) => open = None,
            }
        }
    }
    let start = start?;
    let block = docs[start + 1..]
        .iter()
        .take_while(|l| !l.trim_start().starts_with("```"))
        .filter(|l| !(l.starts_with("# ") || **l == "#"))
        .map(|l| l.to_string())
        .collect();
    Some(block)
}

#[test]
fn the_rust_examples_of_the_readmes_are_the_crates_doctests() {
    // Each README's Rust example is compiled and run as the first doctest of its crate; the
    // fuzzy-io and link READMEs show commands and output as text instead.
    let pairs = [
        ("README.md", "src/lib.rs"),
        ("crates/fuzzy/README.md", "crates/fuzzy/src/lib.rs"),
        ("crates/plant/README.md", "crates/plant/src/lib.rs"),
        ("crates/profile/README.md", "crates/profile/src/lib.rs"),
        ("crates/control/README.md", "crates/control/src/lib.rs"),
        ("crates/hil/README.md", "crates/hil/src/lib.rs"),
        ("crates/mcap/README.md", "crates/mcap/src/lib.rs"),
        ("crates/lab/README.md", "crates/lab/src/lib.rs"),
    ];
    for (readme, lib) in pairs {
        let example = first_rust_block(&read(readme))
            .unwrap_or_else(|| panic!("{readme} has no ```rust example"));
        let doctest = first_doctest(&read(lib)).unwrap_or_else(|| panic!("{lib} has no doctest"));
        assert!(example.len() >= 5, "{readme}: {example:?}");
        assert_eq!(
            example, doctest,
            "{readme}'s example is not the first doctest of {lib} (its hidden lines aside)"
        );
    }
}

/// Figures quoted in more than one place, each with every file that quotes it. The first file
/// is where the figure is measured or derived; when it changes there, this test names every
/// other place to change with it.
const QUOTED_FIGURES: &[(&str, &[&str])] = &[
    // The firmware images (`scripts/firmware`, gated in firmware/budgets.toml).
    ("7,656", &["firmware/README.md", "docs/design.md"]),
    ("27,864", &["firmware/README.md", "docs/design.md"]),
    ("29,116", &["firmware/README.md", "docs/design.md"]),
    ("3,912", &["firmware/README.md", "docs/design.md"]),
    ("1,035", &["firmware/README.md", "docs/design.md"]),
    ("672", &["firmware/README.md", "docs/design.md"]),
    (
        "409",
        &[
            "firmware/README.md",
            "docs/design.md",
            "docs/reliability.md",
        ],
    ),
    ("2.4 µs", &["firmware/README.md", "docs/design.md"]),
    // The generated rule bases on the board (`[codegen]` of firmware/budgets.toml).
    (
        "7,335",
        &["firmware/README.md", "docs/design.md", "docs/benchmarks.md"],
    ),
    (
        "13,584",
        &["firmware/README.md", "docs/design.md", "docs/benchmarks.md"],
    ),
    // The gain bounds of the sampled loop (`twinworm_lab::stability`).
    (
        "49.2·Kp0",
        &["docs/design.md", "README.md", "docs/table1.md"],
    ),
    (
        "9.2·Kp0",
        &["docs/design.md", "README.md", "docs/table1.md"],
    ),
    ("24.6·Kp0", &["docs/design.md", "docs/table1.md"]),
    ("4.6·Kp0", &["docs/design.md", "docs/table1.md"]),
    // Identification of the inertia on the simulator.
    ("0.13 %", &["docs/design.md", "docs/table1.md"]),
    // The fault monitor's cross-check span, counts.
    ("34.5", &["docs/design.md", "docs/reliability.md"]),
];

#[test]
fn each_figure_quoted_in_several_places_reads_the_same_in_all() {
    let mut wrong = Vec::new();
    for (figure, places) in QUOTED_FIGURES {
        for place in *places {
            if !read(place).contains(figure) {
                wrong.push(format!(
                    "{place} does not quote {figure} (as {} does)",
                    places[0]
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
