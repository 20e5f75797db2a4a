//! Every `§` citation in the repository resolves to a heading of a document in `docs/`.
//!
//! The rule the sources follow (`docs/methods/README.md`, "Citations"): a citation names its
//! document, `docs/methods/glimpse.md` §14, and may be followed by more sections of the same
//! document (§3, §11; §1.2–§1.3). In a code comment the document is named on the same line or
//! earlier in the same comment block; in a Markdown file a bare § refers to the document last
//! named in the same paragraph, else to the file itself. `§` is used for nothing else (works
//! outside the repository are cited as "sect."). A numbered section resolves to a heading
//! that starts with that number (`## 5.4 MEM …`, `## 5. MRLens`), a word to a heading that
//! contains it (`§Masks`). Names of Markdown files in comments and docs must exist too.

use std::path::{Path, PathBuf};

/// Markdown files that wlmap writes (study and COSMOS reports, the masked-strip table): named
/// in the sources as outputs, not documents of the repository.
const OUTPUTS: [&str; 3] = ["report.md", "summary.md", "masks.md"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Files the rule covers: sources, scripts, configuration and documents, outside build
/// outputs and data.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let ci_script =
            name == "run" && p.parent().and_then(|d| d.file_name()) == Some(".ci".as_ref());
        if p.is_dir() {
            if !matches!(name.as_str(), "target" | ".git" | "results") {
                files(&p, out);
            }
        } else if [".rs", ".md", ".toml", ".sh"]
            .iter()
            .any(|ext| name.ends_with(ext))
            || ci_script
        {
            out.push(p);
        }
    }
}

/// The last `….md` path token in `text` (letters, digits, `_`, `-`, `.`, `/`).
fn last_md_token(text: &str) -> Option<String> {
    let is_tok = |c: char| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '/');
    let mut found = None;
    let mut i = 0;
    while let Some(pos) = text[i..].find(".md") {
        let end = i + pos + 3;
        let after_ok = text[end..]
            .chars()
            .next()
            .is_none_or(|c| !c.is_alphanumeric());
        let start = text[..i + pos]
            .char_indices()
            .rev()
            .take_while(|&(_, c)| is_tok(c))
            .last()
            .map_or(i + pos, |(k, _)| k);
        if after_ok && start < i + pos {
            found = Some(text[start..end].trim_start_matches("./").to_string());
        }
        i = end;
    }
    found
}

/// Where a document named `name` in `from` lies: relative to the repository root or to the
/// citing file's directory.
fn resolve_doc(name: &str, from: &Path) -> Option<PathBuf> {
    [root().join(name), from.parent().unwrap().join(name)]
        .into_iter()
        .find(|p| p.is_file())
        .map(|p| p.canonicalize().unwrap())
}

/// The labels of the headings of a Markdown file.
fn headings(doc: &Path) -> Vec<String> {
    std::fs::read_to_string(doc)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim().to_string())
        .collect()
}

fn section_exists(heads: &[String], label: &str) -> bool {
    if label.starts_with(|c: char| c.is_ascii_digit()) {
        heads.iter().any(|h| {
            h.strip_prefix(label)
                .is_some_and(|rest| rest.starts_with(['.', ' ']) || rest.is_empty())
        })
    } else {
        let l = label.to_lowercase();
        heads.iter().any(|h| h.to_lowercase().contains(&l))
    }
}

/// The section label after a `§` (`5.4`, `Masks`), if any.
fn label_after(text: &str) -> Option<String> {
    let t = text.trim_start();
    let label: String = if t.starts_with(|c: char| c.is_ascii_digit()) {
        t.chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect::<String>()
            .trim_end_matches('.')
            .to_string()
    } else {
        t.chars().take_while(|c| c.is_alphabetic()).collect()
    };
    (!label.is_empty()).then_some(label)
}

fn is_comment(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("//") || t.starts_with('#')
}

/// One problem per unresolved citation or missing Markdown file, as `file:line: what`.
fn check_file(path: &Path, problems: &mut Vec<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let rel = path.strip_prefix(root()).unwrap().display().to_string();
    let markdown = rel.ends_with(".md");
    let lines: Vec<&str> = text.lines().collect();
    for (n, line) in lines.iter().enumerate() {
        let here = format!("{rel}:{}", n + 1);
        // Every Markdown file named on the line must exist (wlmap's own outputs aside).
        let mut rest = *line;
        while let Some(tok) = last_md_token(rest) {
            let cut = rest.rfind(&tok).unwrap();
            let output = OUTPUTS
                .iter()
                .any(|o| tok == *o || tok.ends_with(&format!("/{o}")));
            if resolve_doc(&tok, path).is_none() && !output && !tok.contains('<') {
                problems.push(format!("{here}: {tok} is not a file of the repository"));
            }
            rest = &rest[..cut];
        }
        for (at, _) in line.match_indices('§') {
            let Some(label) = label_after(&line[at + '§'.len_utf8()..]) else {
                problems.push(format!("{here}: § without a section"));
                continue;
            };
            // The document: named earlier on the line, else in the comment block (code) or
            // paragraph (Markdown) above, else (Markdown) the file itself.
            let mut doc = last_md_token(&line[..at]);
            let mut k = n;
            while doc.is_none() && k > 0 {
                k -= 1;
                let above = lines[k];
                let block_ends = if markdown {
                    above.trim().is_empty() || above.starts_with('#')
                } else {
                    !is_comment(above)
                };
                if block_ends {
                    break;
                }
                doc = last_md_token(above);
            }
            let target = match (doc, markdown) {
                (Some(d), _) => match resolve_doc(&d, path) {
                    Some(p) => p,
                    None => {
                        problems.push(format!("{here}: §{label} cites {d}, which does not exist"));
                        continue;
                    }
                },
                (None, true) => path.canonicalize().unwrap(),
                (None, false) => {
                    problems.push(format!("{here}: §{label} names no document"));
                    continue;
                }
            };
            let docs = root().join("docs").canonicalize().unwrap();
            let shown = target.strip_prefix(root().canonicalize().unwrap()).unwrap();
            if !target.starts_with(&docs) {
                problems.push(format!(
                    "{here}: §{label} cites {}, which is not in docs/",
                    shown.display()
                ));
            } else if !section_exists(&headings(&target), &label) {
                problems.push(format!(
                    "{here}: §{label} is not a heading of {}",
                    shown.display()
                ));
            }
        }
    }
}

#[test]
fn every_section_citation_resolves_to_a_heading_in_docs() {
    let mut all = Vec::new();
    for top in ["crates", "src", "tests", "xtask", "docs", "data", ".ci"] {
        files(&root().join(top), &mut all);
    }
    // This file describes the rule and its own test cases; it cites nothing.
    all.retain(|f| !f.ends_with("tests/doc_citations.rs"));
    all.push(root().join("README.md"));
    all.push(root().join("Cargo.toml"));
    let mut problems = Vec::new();
    let mut citations = 0;
    for f in &all {
        citations += std::fs::read_to_string(f).unwrap().matches('§').count();
        check_file(f, &mut problems);
    }
    assert!(
        citations > 100,
        "only {citations} citations found: is the walk right?"
    );
    assert!(
        problems.is_empty(),
        "{} unresolved citations:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_checker_resolves_and_rejects_what_it_should() {
    let heads = vec!["5. MRLens".to_string(), "5.4 MEM filtering".to_string()];
    assert!(section_exists(&heads, "5"));
    assert!(section_exists(&heads, "5.4"));
    assert!(!section_exists(&heads, "5.5"));
    assert!(!section_exists(&heads, "54"));
    assert!(section_exists(&heads, "mem"));
    assert_eq!(label_after(" 5.4."), Some("5.4".into()));
    assert_eq!(label_after("Masks)"), Some("Masks".into()));
    assert_eq!(
        last_md_token("see (`docs/methods/glimpse.md` §14"),
        Some("docs/methods/glimpse.md".into())
    );
    assert_eq!(last_md_token("a .mdx file"), None);
}
