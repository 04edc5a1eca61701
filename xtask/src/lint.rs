//! `cargo xtask ci`'s readability guard: no function of the planner longer than
//! [`MAX_FN_LINES`] lines, counted from its `fn` line to its closing brace.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

/// The longest function allowed in `host-planner/src`.
pub const MAX_FN_LINES: usize = 200;

/// Fails naming every function of the `.rs` files under `root` longer than `max` lines.
pub fn long_functions(root: &Path, max: usize) -> Result<()> {
    let mut files = Vec::new();
    collect_rs(root, &mut files)?;
    files.sort();
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f)?;
        for (name, line, len) in functions(&text) {
            if len > max {
                long.push(format!("{}:{line}: fn {name} is {len} lines", f.display()));
            }
        }
    }
    if !long.is_empty() {
        bail!("functions over {max} lines:\n  {}", long.join("\n  "));
    }
    eprintln!("no function over {max} lines in {} files", files.len());
    Ok(())
}

fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_dir() {
            collect_rs(&p, out)?;
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    Ok(())
}

/// `(name, first line, length in lines)` of every function with a body. Braces inside string
/// and char literals and `//` comments are ignored.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(name) = fn_name(l) else { continue };
        let mut depth = 0i64;
        let mut started = false;
        for (j, l2) in lines.iter().enumerate().skip(i) {
            let code = strip_literals(l2);
            for c in code.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        started = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if started && depth <= 0 {
                out.push((name.clone(), i + 1, j - i + 1));
                break;
            }
            if !started && code.trim_end().ends_with(';') {
                break;
            }
        }
    }
    out
}

/// The name of the function a line declares, if it does.
fn fn_name(line: &str) -> Option<String> {
    let t = line.trim_start();
    if t.starts_with("//") {
        return None;
    }
    let mut words = t.split_whitespace().peekable();
    while let Some(w) = words.next() {
        match w {
            "fn" => {
                let rest = words.next()?;
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                return (!name.is_empty()).then_some(name);
            }
            "pub" | "const" | "async" | "unsafe" | "extern" => {}
            w if w.starts_with("pub(") => {}
            _ => return None,
        }
    }
    None
}

/// The line without string/char literal contents and without a trailing `//` comment.
fn strip_literals(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                while let Some(d) = chars.next() {
                    match d {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        _ => {}
                    }
                }
            }
            '\'' => {
                // A char literal ('x', '\n', '{'); a lifetime ('a) has no closing quote soon.
                let ahead: String = chars.clone().take(3).collect();
                if let Some(end) = ahead.find('\'') {
                    for _ in 0..=end {
                        chars.next();
                    }
                }
            }
            '/' if chars.peek() == Some(&'/') => break,
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_functions_and_ignores_braces_in_literals() {
        let src = "fn a() {\n    let s = \"{{\";\n    let c = '{';\n}\n\npub(crate) fn b(x: u8) -> u8 {\n    // }\n    x\n}\nfn c();\n";
        assert_eq!(
            functions(src),
            vec![("a".to_string(), 1, 4), ("b".to_string(), 6, 4)]
        );
    }
}
