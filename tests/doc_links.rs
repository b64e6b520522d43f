//! The user documentation holds together (issue #13, item 9).
//!
//! - Every relative link and image in `README.md` and `docs/*.md` names a file that exists,
//!   and a `#fragment` names a heading of that file (GitHub's anchor rule). Links inside
//!   code (fenced blocks, inline spans) are not links; `http(s):` and `mailto:` targets are
//!   not checked (no network in tests).
//! - `docs/SUMMARY.md`, the guide's table of contents, lists every page of `docs/`.
//! - The README's test command is what CI runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `text` without its inline code spans (`` `…` ``), so link syntax inside them is ignored.
fn strip_code_spans(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_code = false;
    for c in text.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// The lines of a Markdown file outside fenced code blocks, with their 1-based numbers.
fn prose_lines(md: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in md.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// GitHub's anchor for a heading: lower case, every character that is not a letter, digit,
/// `_`, `-` or space dropped, spaces turned into `-`; a repeated anchor gets `-1`, `-2`, ….
fn anchors(md: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for (_, line) in prose_lines(md) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let text = &line[hashes + 1..];
        // A link in a heading anchors on its text only.
        let mut plain = String::new();
        let mut rest = text;
        while let Some(open) = rest.find("](") {
            plain.push_str(&rest[..open]);
            rest = rest[open + 2..].split_once(')').map_or("", |(_, after)| after);
        }
        plain.push_str(rest);
        let slug: String = plain
            .trim()
            .to_lowercase()
            .chars()
            .filter(|&c| c.is_alphanumeric() || c == '_' || c == '-' || c == ' ')
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let mut unique = slug.clone();
        let mut n = 0;
        while seen.contains(&unique) {
            n += 1;
            unique = format!("{slug}-{n}");
        }
        seen.insert(unique);
    }
    seen
}

/// Every link target `(…)` after a `]` in the file's prose, with its line number.
fn link_targets(md: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (line_no, line) in prose_lines(md) {
        let line = strip_code_spans(line);
        let mut rest = line.as_str();
        while let Some(open) = rest.find("](") {
            let after = &rest[open + 2..];
            match after.find(')') {
                Some(close) => {
                    out.push((line_no, after[..close].trim().to_string()));
                    rest = &after[close + 1..];
                }
                None => break,
            }
        }
    }
    out
}

fn doc_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("readable docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    files.extend(pages);
    files
}

#[test]
fn relative_links_and_anchors_resolve() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in doc_files() {
        let md = std::fs::read_to_string(&file).unwrap();
        let name = file.strip_prefix(root()).unwrap().display().to_string();
        for (line, target) in link_targets(&md) {
            if target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            checked += 1;
            let (path, fragment) = match target.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (target.as_str(), None),
            };
            let resolved =
                if path.is_empty() { file.clone() } else { file.parent().unwrap().join(path) };
            if !resolved.exists() {
                broken.push(format!("{name}:{line}: `{target}`: no file {}", resolved.display()));
                continue;
            }
            if let Some(fragment) = fragment {
                let text = std::fs::read_to_string(&resolved).unwrap_or_default();
                if !anchors(&text).contains(fragment) {
                    broken.push(format!("{name}:{line}: `{target}`: no heading `#{fragment}`"));
                }
            }
        }
    }
    // The README and the guide link to each other and to images; finding none means the
    // scanner is broken, not that the links are fine.
    assert!(checked > 50, "only {checked} relative links found: is the link scanner broken?");
    assert!(broken.is_empty(), "{} broken link(s):\n{}", broken.len(), broken.join("\n"));
}

#[test]
fn anchor_rule_matches_github() {
    // The `memory-…` and `glass-…` anchors are ones the README linked to before the split;
    // the others follow GitHub's rule: punctuation dropped, each space a hyphen, repeats
    // numbered.
    let md = "# Blender → brume\n## Media in scene files: `[[medium]]`\n\
              ## Fog on the command line: `--fog`\n### Memory: a 1 M-triangle glTF\n\
              ## Glass: KHR_materials_transmission, ior and volume\n## Tests\n## Tests\n\
              ```\n# not a heading\n```\n";
    let a = anchors(md);
    for want in [
        "blender--brume",
        "media-in-scene-files-medium",
        "fog-on-the-command-line---fog",
        "memory-a-1-m-triangle-gltf",
        "glass-khr_materials_transmission-ior-and-volume",
        "tests",
        "tests-1",
    ] {
        assert!(a.contains(want), "no anchor `{want}` in {a:?}");
    }
    assert!(!a.contains("not-a-heading"), "a fenced line became a heading: {a:?}");
}

#[test]
fn both_tables_of_contents_list_every_page() {
    let pages: Vec<String> = doc_files()
        .iter()
        .filter(|p| p.parent() == Some(root().join("docs").as_path()))
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // docs/README.md is the guide's front page on GitHub, SUMMARY.md the same list for mdBook.
    for (index, itself) in [("docs/SUMMARY.md", "SUMMARY.md"), ("docs/README.md", "README.md")] {
        let text = std::fs::read_to_string(root().join(index)).unwrap();
        let listed: BTreeSet<String> = link_targets(&text).into_iter().map(|(_, t)| t).collect();
        let missing: Vec<&String> =
            pages.iter().filter(|n| *n != itself && !listed.contains(*n)).collect();
        assert!(missing.is_empty(), "{index} does not list {missing:?}");
    }
}

#[test]
fn readme_test_command_is_what_ci_runs() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    assert!(
        readme.lines().any(|l| l.trim_start().starts_with("cargo test --release ")
            || l.trim() == "cargo test --release"),
        "README.md no longer shows `cargo test --release`"
    );
    assert!(
        ci.lines().any(|l| l.trim() == "cargo test --release"),
        ".ci/run no longer runs exactly `cargo test --release`"
    );
}
