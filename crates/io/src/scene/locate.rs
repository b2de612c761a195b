//! Locating errors in a scene's TOML text: the line of a byte offset, the line of a dotted key,
//! and the dotted key at a byte offset (`lattice.tau`, `bubble[1].radius`, the form
//! [`Scene::validate`](super::Scene::validate) uses).

use toml::de::{DeTable, DeValue};

/// 1-based line of a byte offset.
pub(super) fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Finds the line of a dotted key (`lattice.tau`, `bubble[1].radius`) in the TOML text, by
/// walking the parsed, span-carrying document.
pub(super) fn key_line(text: &str, key: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut last_span = None;
    let parts: Vec<&str> = key.split('.').collect();
    for (n, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let (k, v) = table.get_key_value(name)?;
        last_span = Some(k.span());
        let mut value = v.get_ref();
        if let Some(i) = index {
            let DeValue::Array(items) = value else {
                break;
            };
            let item = items.get(i)?;
            last_span = Some(item.span());
            value = item.get_ref();
        }
        match value {
            DeValue::Table(t) if n + 1 < parts.len() => table = t,
            _ => break,
        }
    }
    last_span.map(|s| line_of(text, s.start))
}

/// The dotted key a deserialisation error of `text` is about (empty when none is found).
///
/// `missing field` errors point at the table that lacks the field, so the field is appended;
/// `duplicate key` errors come from a document that does not parse, so the key is read from
/// the text around the error instead of the document.
pub(super) fn error_key(text: &str, error: &toml::de::Error) -> String {
    let Some(span) = error.span() else {
        return String::new();
    };
    let message = error.message();
    if message.starts_with("duplicate key") {
        return line_key(text, span.start);
    }
    let key = if span.is_empty() {
        String::new()
    } else {
        key_at(text, span.start)
    };
    match message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next())
    {
        Some(field) if key.is_empty() => field.to_string(),
        Some(field) => format!("{key}.{field}"),
        None => key,
    }
}

/// The innermost key of the document whose key span or value span contains `offset`.
fn key_at(text: &str, offset: usize) -> String {
    let Ok(doc) = DeTable::parse(text) else {
        return String::new();
    };
    let mut found = String::new();
    find_in_table(doc.get_ref(), "", offset, &mut found);
    found
}

fn find_in_table(table: &DeTable<'_>, prefix: &str, offset: usize, found: &mut String) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        if k.span().contains(&offset) || v.span().contains(&offset) {
            found.clone_from(&path);
        }
        find_in_value(v.get_ref(), &path, offset, found);
    }
}

fn find_in_value(value: &DeValue<'_>, path: &str, offset: usize, found: &mut String) {
    match value {
        DeValue::Table(t) => find_in_table(t, path, offset, found),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let path = format!("{path}[{i}]");
                if item.span().contains(&offset) {
                    found.clone_from(&path);
                }
                find_in_value(item.get_ref(), &path, offset, found);
            }
        }
        _ => {}
    }
}

/// The key of the line holding `offset`, read from the text alone (for a document that does
/// not parse): the `[table]` or `[[array]]` header on that line, or the key before its `=`
/// under the last header above it (`bubble[1].x` for the second `[[bubble]]`).
pub(super) fn line_key(text: &str, offset: usize) -> String {
    let line = line_of(text, offset) - 1;
    let lines: Vec<&str> = text.lines().collect();
    let header_index = |n: usize| {
        let (path, array) = header(lines[n])?;
        if !array {
            return Some(path);
        }
        let count = lines[..n]
            .iter()
            .filter(|l| header(l) == Some((path.clone(), true)))
            .count();
        Some(format!("{path}[{count}]"))
    };
    let Some(current) = lines.get(line) else {
        return String::new();
    };
    if header(current).is_some() {
        return header_index(line).unwrap_or_default();
    }
    let key = match current.split_once('=') {
        Some((key, _)) => dotted(key),
        None => return String::new(),
    };
    match (0..line).rev().find_map(header_index) {
        Some(table) => format!("{table}.{key}"),
        None => key,
    }
}

/// The dotted path of a `[table]` (false) or `[[array]]` (true) header line.
fn header(line: &str) -> Option<(String, bool)> {
    let line = line.split('#').next()?.trim();
    let (inner, array) = match line.strip_prefix("[[") {
        Some(rest) => (rest.strip_suffix("]]")?, true),
        None => (line.strip_prefix('[')?.strip_suffix(']')?, false),
    };
    let key_like = |c: char| c.is_alphanumeric() || "_-.\"' ".contains(c);
    (!inner.trim().is_empty() && inner.chars().all(key_like)).then(|| (dotted(inner), array))
}

/// A key as written (`a . b`) in the dotted form (`a.b`).
fn dotted(key: &str) -> String {
    key.split('.').map(str::trim).collect::<Vec<_>>().join(".")
}
