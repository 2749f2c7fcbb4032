//! The documentation is tested: every `beltsim-rapier ...` command line in README.md and docs/
//! parses with the real argument parser, every file a link names exists, and the guide's key
//! table is the one the code prints (`beltsim-rapier config --keys`).

use clap::Parser;
use std::path::{Path, PathBuf};

/// README.md and every Markdown file under docs/.
fn doc_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let mut files = vec![PathBuf::from("README.md")];
    walk(Path::new("docs"), &mut files);
    files.sort();
    files
}

/// Splits a command line as a POSIX shell would split words (quotes, backslashes), stopping at
/// an unquoted comment, redirection, pipe or `&`: what the binary would receive as arguments.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut cur, mut has) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                has = true;
                for q in chars.by_ref() {
                    if q == '\'' {
                        break;
                    }
                    cur.push(q);
                }
            }
            '"' => {
                has = true;
                while let Some(q) = chars.next() {
                    match q {
                        '"' => break,
                        '\\' => cur.extend(chars.next()),
                        _ => cur.push(q),
                    }
                }
            }
            '\\' => {
                has = true;
                cur.extend(chars.next());
            }
            ' ' | '\t' => {
                if has {
                    words.push(std::mem::take(&mut cur));
                    has = false;
                }
            }
            '#' if !has => break,
            '>' | '<' | '|' | '&' | ';' => break,
            '2' if !has && chars.peek() == Some(&'>') => break,
            _ => {
                has = true;
                cur.push(c);
            }
        }
    }
    if has {
        words.push(cur);
    }
    words
}

/// The command lines of a Markdown text that run the binary: lines of code blocks (with `\`
/// continuations joined) and inline code spans, from the word `beltsim-rapier` on.
fn commands(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut in_block = false;
    let mut pending = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if in_block {
            let joined = pending.clone() + line.trim();
            if let Some(stripped) = joined.strip_suffix('\\') {
                pending = stripped.to_string() + " ";
                continue;
            }
            pending.clear();
            found.extend(invocation(&joined));
        } else {
            for (k, span) in line.split('`').enumerate() {
                if k % 2 == 1 {
                    found.extend(invocation(span));
                }
            }
        }
    }
    found
}

/// The part of a line from `beltsim-rapier` on, when it invokes the binary with a subcommand
/// (not a usage synopsis with `[OPTIONS]`-style placeholders).
fn invocation(line: &str) -> Option<String> {
    let at = line.find("beltsim-rapier ")?;
    if at > 0 && !line[..at].ends_with([' ', '(', '$']) {
        return None;
    }
    let cmd = &line[at..];
    let synopsis = cmd.contains("...") || cmd.contains(" [") || cmd.contains('|');
    (!synopsis && !cmd.contains("$(")).then(|| cmd.to_string())
}

#[test]
fn every_command_line_in_the_docs_parses() {
    let mut checked = 0;
    let mut failures = Vec::new();
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for cmd in commands(&text) {
            let words = shell_words(&cmd);
            if words.len() < 2 || words.iter().any(|w| w.starts_with('$')) {
                continue;
            }
            checked += 1;
            if let Err(e) = beltsim::cli::Cli::try_parse_from(&words) {
                let first = e.to_string().lines().next().unwrap_or("").to_string();
                failures.push(format!("{}: `{cmd}`: {first}", file.display()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The README alone shows one command per common task; the guide many more.
    assert!(checked >= 30, "only {checked} command lines found");
}

#[test]
fn every_linked_file_exists() {
    let mut missing = Vec::new();
    let mut links = 0;
    for file in doc_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        for part in text.split("](").skip(1) {
            let Some(end) = part.find(')') else { continue };
            let target = part[..end].split('#').next().unwrap().trim();
            let external = target.contains("://") || target.starts_with("mailto:");
            if target.is_empty() || external || target.contains(' ') {
                continue;
            }
            links += 1;
            if !dir.join(target).exists() {
                missing.push(format!("{}: {target}", file.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "links to no file:\n{}",
        missing.join("\n")
    );
    assert!(links >= 20, "only {links} links found");
}

#[test]
fn the_guides_key_table_is_the_one_the_code_prints() {
    let text = std::fs::read_to_string("docs/guide/configuration.md").unwrap();
    let begin = "<!-- keys:begin (generated by: beltsim-rapier config --keys) -->\n";
    let from = text.find(begin).expect("the begin marker") + begin.len();
    let to = text[from..]
        .find("<!-- keys:end -->")
        .expect("the end marker")
        + from;
    let table = &text[from..to];
    assert!(
        table == beltsim::scenario::keys::markdown(),
        "docs/guide/configuration.md's key table differs from `beltsim-rapier config --keys`: \
         regenerate it"
    );
}

#[test]
fn config_keys_prints_every_key_of_the_default() {
    let (ok, out, err) = crate::common::run_bin(&["config", "--keys"]);
    assert!(ok, "{err}");
    let rows = out.lines().filter(|l| l.starts_with("| `")).count();
    let keys = beltsim::scenario::keys::default_keys().len();
    assert_eq!(rows, keys, "one row per key of configs/paper.json");
    assert!(out.contains("| `belt.velocity` |") && out.contains("| sqrt(d g) | `1.0` |"));
}
