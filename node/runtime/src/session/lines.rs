//! Where a key is set in a session file's text: for the errors found after
//! deserialisation, which carry no span (a range check, a law on the wrong axis).

/// The 1-based line where `key` is set inside table `table` ("" = top level; dotted tables
/// and inline keys `table.key = ...` are recognised), 0 if not found. For errors found
/// after deserialisation, which carry no span.
pub fn line_of_key(text: &str, table: &str, key: &str) -> usize {
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            current = line.trim_start_matches('[').trim_end_matches(']').trim().to_string();
            if current == format!("{table}.{key}") || (table.is_empty() && current == key) {
                return i + 1;
            }
            continue;
        }
        let Some((lhs, _)) = line.split_once('=') else { continue };
        let lhs = lhs.trim().trim_matches('"');
        let full = if current.is_empty() { lhs.to_string() } else { format!("{current}.{lhs}") };
        let want = if table.is_empty() { key.to_string() } else { format!("{table}.{key}") };
        if full == want || (full.starts_with(&want) && full[want.len()..].starts_with('.')) {
            return i + 1;
        }
    }
    0
}
