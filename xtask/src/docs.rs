//! `cargo xtask docs`: the case-format reference, `docs/CASE_REFERENCE.md`, generated from
//! the doc comments and serde attributes of `crates/case/src/schema.rs`, so that the
//! reference cannot drift from the format: a test fails when the committed file differs
//! from what the schema gives.
//!
//! The parser reads the file as text: each `pub struct` / `pub enum` with its `///` lines,
//! each `pub` field or variant with its own, `#[serde(default)]` (the type's default) and
//! `#[serde(default = "f")]` (the body of `fn f`).

use std::collections::BTreeMap;

/// One field of a struct, or one variant of an enum.
struct Entry {
    name: String,
    ty: String,
    doc: String,
    default: Option<String>,
}

/// One struct or enum of the schema.
struct Item {
    name: String,
    is_enum: bool,
    doc: String,
    entries: Vec<Entry>,
}

fn doc_text(lines: &[String]) -> String {
    let t = lines
        .iter()
        .map(|l| l.trim_start_matches("///").trim())
        .collect::<Vec<_>>()
        .join(" ");
    // Rustdoc links "[`x`]" and "[`x`](…)" read as plain code here.
    let mut out = String::new();
    let mut rest = t.trim();
    while let Some(i) = rest.find("[`") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        match after.find("`]") {
            Some(j) => {
                out.push_str(&after[..j + 1]);
                rest = &after[j + 2..];
                if rest.starts_with('(')
                    && let Some(k) = rest.find(')')
                {
                    rest = &rest[k + 1..];
                }
            }
            None => {
                out.push('[');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The one-expression bodies of the schema's `fn name() -> T { value }` default functions.
fn default_fns(src: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let lines: Vec<&str> = src.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if let Some(rest) = l.strip_prefix("fn ")
            && let Some((name, _)) = rest.split_once("()")
            && let Some(body) = lines.get(i + 1)
            && lines.get(i + 2).is_some_and(|c| c.trim() == "}")
        {
            m.insert(name.to_string(), body.trim().to_string());
        }
    }
    m
}

/// The default a `#[serde(default)]` field takes, from its type.
fn type_default(ty: &str, enum_defaults: &BTreeMap<String, String>) -> String {
    if ty.starts_with("Option<") {
        "None".into()
    } else if ty.starts_with("Vec<") {
        "[]".into()
    } else if ty.starts_with("BTreeMap<") {
        "{}".into()
    } else if ty == "bool" {
        "false".into()
    } else if ty == "f64" {
        "0.0".into()
    } else if ty == "String" {
        "\"\"".into()
    } else if let Some(v) = enum_defaults.get(ty) {
        v.clone()
    } else {
        format!("see `{ty}`")
    }
}

/// The `#[default]` variant of each enum.
fn enum_defaults(src: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut current = None;
    let mut marked = false;
    for l in src.lines() {
        if let Some(r) = l.strip_prefix("pub enum ") {
            current = Some(r.trim_end_matches('{').trim().to_string());
        } else if l.trim() == "#[default]" {
            marked = true;
        } else if marked && !l.trim().starts_with("///") && !l.trim().starts_with("#[") {
            if let Some(e) = &current {
                let v: String = l
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                m.insert(e.clone(), v);
            }
            marked = false;
        }
    }
    m
}

fn parse(src: &str) -> Vec<Item> {
    let fns = default_fns(src);
    let lines: Vec<String> = src.lines().map(String::from).collect();
    let mut items = Vec::new();
    let enum_defaults = enum_defaults(src);
    let mut i = 0;
    let mut doc: Vec<String> = Vec::new();
    while i < lines.len() {
        let l = lines[i].trim_end();
        if l.starts_with("///") {
            doc.push(l.to_string());
            i += 1;
            continue;
        }
        let head = l
            .strip_prefix("pub struct ")
            .map(|r| (false, r))
            .or_else(|| l.strip_prefix("pub enum ").map(|r| (true, r)));
        let Some((is_enum, rest)) = head.filter(|(_, r)| r.ends_with('{')) else {
            if !l.starts_with("#[") {
                doc.clear();
            }
            i += 1;
            continue;
        };
        let name = rest.trim_end_matches('{').trim().to_string();
        let item_doc = doc_text(&doc);
        doc.clear();
        let mut entries = Vec::new();
        let mut edoc: Vec<String> = Vec::new();
        let mut attrs: Vec<String> = Vec::new();
        i += 1;
        let mut depth = 1;
        while i < lines.len() && depth > 0 {
            let t = lines[i].trim();
            let indent = lines[i].len() - lines[i].trim_start().len();
            if t == "}" && indent == 0 {
                depth = 0;
            } else if indent == 4 {
                if t.starts_with("///") {
                    edoc.push(t.to_string());
                } else if t.starts_with("#[") {
                    attrs.push(t.to_string());
                } else if !is_enum && let Some(f) = t.strip_prefix("pub ") {
                    let (fname, ty) = f.split_once(':').unwrap_or((f, ""));
                    let ty = ty.trim().trim_end_matches(',').to_string();
                    let default = attrs.iter().find_map(|a| {
                        if a == "#[serde(default)]" {
                            Some(type_default(&ty, &enum_defaults))
                        } else {
                            a.strip_prefix("#[serde(default = \"")
                                .and_then(|r| r.split_once('"'))
                                .map(|(f, _)| {
                                    fns.get(f).cloned().unwrap_or_else(|| format!("`{f}()`"))
                                })
                        }
                    });
                    entries.push(Entry {
                        name: fname.trim().to_string(),
                        ty,
                        doc: doc_text(&edoc),
                        default,
                    });
                    edoc.clear();
                    attrs.clear();
                } else if is_enum && !t.starts_with('}') && !t.is_empty() {
                    let vname: String = t
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    let mut shape = t[vname.len()..].trim_end_matches(',').trim().to_string();
                    if shape == "{" {
                        // A struct variant: its fields, on the lines up to its `}`.
                        let mut fields = Vec::new();
                        let mut j = i + 1;
                        while j < lines.len() && lines[j].trim() != "}," && lines[j].trim() != "}" {
                            let f = lines[j].trim();
                            if !f.starts_with("///") && !f.starts_with("#[") && f.contains(':') {
                                fields.push(f.trim_end_matches(',').to_string());
                            }
                            j += 1;
                        }
                        shape = format!("{{ {} }}", fields.join(", "));
                        i = j;
                    }
                    entries.push(Entry {
                        name: vname,
                        ty: shape,
                        doc: doc_text(&edoc),
                        default: None,
                    });
                    edoc.clear();
                    attrs.clear();
                }
            }
            i += 1;
        }
        items.push(Item {
            name,
            is_enum,
            doc: item_doc,
            entries,
        });
    }
    items
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The reference, as Markdown.
pub fn case_reference(schema_src: &str) -> String {
    let items = parse(schema_src);
    let mut out = String::from(
        "# Case format reference\n\n\
         Generated by `cargo xtask docs` from `crates/case/src/schema.rs` (do not edit: a \
         test compares this file with the schema). Units are SI and stated in each entry; a \
         field without a default is required; unknown fields are refused. The user guide \
         (USER_GUIDE.md) shows annotated examples.\n",
    );
    for it in &items {
        out.push_str(&format!("\n## `{}`\n\n", it.name));
        if !it.doc.is_empty() {
            out.push_str(&format!("{}\n\n", it.doc));
        }
        if it.is_enum {
            out.push_str("| variant | fields | meaning |\n|---|---|---|\n");
            for e in &it.entries {
                out.push_str(&format!(
                    "| `{}` | {} | {} |\n",
                    e.name,
                    if e.ty.is_empty() {
                        String::new()
                    } else {
                        format!("`{}`", cell(&e.ty))
                    },
                    cell(&e.doc)
                ));
            }
        } else {
            out.push_str("| field | type | default | meaning |\n|---|---|---|---|\n");
            for e in &it.entries {
                if e.name == "origin" {
                    continue; // not part of the file
                }
                out.push_str(&format!(
                    "| `{}` | `{}` | {} | {} |\n",
                    e.name,
                    cell(&e.ty),
                    match &e.default {
                        None => "required".to_string(),
                        Some(d) if d.starts_with("see ") => cell(d),
                        Some(d) => format!("`{}`", cell(d)),
                    },
                    cell(&e.doc)
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed reference is what the schema gives (run `cargo xtask docs` after a
    /// change of the case format).
    #[test]
    fn the_case_reference_is_up_to_date() {
        let root = crate::sim::workspace_root();
        let src = std::fs::read_to_string(root.join("crates/case/src/schema.rs")).unwrap();
        let want = case_reference(&src);
        let have = std::fs::read_to_string(root.join("docs/CASE_REFERENCE.md")).unwrap_or_default();
        assert!(
            want == have,
            "docs/CASE_REFERENCE.md is out of date: run `cargo xtask docs`"
        );
        // It lists the fields of the main sections, with defaults.
        for s in [
            "## `Case`",
            "## `Numerics`",
            "| `h_over_dx` |",
            "| `checkpoint` |",
            "`0.3`",
        ] {
            assert!(want.contains(s), "{s} missing");
        }
    }
}
