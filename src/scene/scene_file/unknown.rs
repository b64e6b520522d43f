//! Every unknown key of a scene file, each with a "did you mean" suggestion.
//!
//! serde's `deny_unknown_fields` stops at the first unknown key. To list them all, the
//! document is parsed once into toml's spanned tree and deserialised again and again: each
//! "unknown field" error names a key and points at it, that key is removed from the tree and
//! the next attempt finds the next one (any other error removes the entry it points at, so
//! the search goes on past it). serde's message lists the keys the section expects,
//! and the closest of them (by Damerau–Levenshtein distance) is the suggestion.

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};

use super::span::{backticked_after, line_col};
use crate::scene::error::UnknownKeyInfo;

/// Most unknown keys reported for one file (the search stops there).
const MAX_UNKNOWN_KEYS: usize = 64;

/// Most deserialisation attempts for one file.
const MAX_ATTEMPTS: usize = 256;

/// Every key of `text` that `T`'s schema does not know, in file order, each with the
/// closest key its section expects. Empty when the text is not TOML or has no unknown key.
pub(super) fn unknown_keys<T: DeserializeOwned>(text: &str) -> Vec<UnknownKeyInfo> {
    let Ok(mut doc) = DeTable::parse(text) else { return Vec::new() };
    let mut found = Vec::new();
    for _ in 0..MAX_ATTEMPTS {
        if found.len() >= MAX_UNKNOWN_KEYS {
            break;
        }
        let Err(e) = T::deserialize(toml::de::Deserializer::from(doc.clone())) else { break };
        let msg = e.message().replace('\n', " ");
        let Some(span) = e.span() else { break };
        // Any other error (a bad value, a missing key) removes what it is about, so the
        // search goes on past it.
        if !remove_at(doc.get_mut(), span.start) {
            break;
        }
        if let Some(key) = backticked_after(&msg, "unknown field ") {
            let (line, column) = line_col(text, span.start).unwrap_or((0, 0));
            found.push(UnknownKeyInfo {
                key: key.to_string(),
                line,
                column,
                suggestion: suggest(key, &expected_keys(&msg)),
            });
        }
    }
    found.sort_by_key(|k| (k.line, k.column));
    found
}

/// The keys serde says it expected: the backticked words after "expected".
fn expected_keys(msg: &str) -> Vec<&str> {
    let Some((_, rest)) = msg.split_once("expected") else { return Vec::new() };
    rest.split('`').skip(1).step_by(2).collect()
}

/// The expected key closest to `key`, when it is close enough to be a likely typo: at most
/// two edits, or a third of the key's length for longer keys, and fewer edits than the key
/// has characters.
pub(crate) fn suggest(key: &str, expected: &[&str]) -> Option<String> {
    let limit = (key.chars().count() / 3).max(2);
    expected
        .iter()
        .map(|&k| (strsim::damerau_levenshtein(key, k), k))
        .filter(|&(d, _)| d <= limit && d < key.chars().count())
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k.to_string())
}

/// Remove the innermost entry (or array element) of the tree that holds byte `pos`: the
/// entry whose key is there, else the deepest one whose value is; false if none holds it.
/// Every nested value is searched, because a `[table]`'s span covers only its header.
fn remove_at(t: &mut DeTable<'_>, pos: usize) -> bool {
    if let Some(k) = t.iter().find(|(k, _)| k.span().contains(&pos)).map(|(k, _)| k.clone()) {
        t.remove(&k);
        return true;
    }
    if t.iter_mut().any(|(_, v)| remove_in_value(v.get_mut(), pos)) {
        return true;
    }
    if let Some(k) = t.iter().find(|(_, v)| v.span().contains(&pos)).map(|(k, _)| k.clone()) {
        t.remove(&k);
        return true;
    }
    false
}

fn remove_in_value(v: &mut DeValue<'_>, pos: usize) -> bool {
    match v {
        DeValue::Table(t) => remove_at(t, pos),
        DeValue::Array(a) => {
            if (**a).iter_mut().any(|x| remove_in_value(x.get_mut(), pos)) {
                return true;
            }
            let Some(i) = a.iter().position(|x| x.span().contains(&pos)) else { return false };
            *a = a.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, x)| x.clone()).collect();
            true
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_are_close_keys_only() {
        let keys = ["width", "height", "spp", "max_depth", "turbidity", "sigma_s"];
        assert_eq!(suggest("sppp", &keys).as_deref(), Some("spp"));
        assert_eq!(suggest("widht", &keys).as_deref(), Some("width"), "transposition");
        assert_eq!(suggest("turbidty", &keys).as_deref(), Some("turbidity"));
        assert_eq!(suggest("sigma", &keys).as_deref(), Some("sigma_s"));
        assert_eq!(suggest("zoom", &keys), None, "nothing close");
        assert_eq!(suggest("ab", &["spp"]), None, "short keys need a real match");
    }

    #[test]
    fn expected_keys_from_serde_message() {
        let m = "unknown field `sppp`, expected one of `width`, `height`, `spp`";
        assert_eq!(expected_keys(m), vec!["width", "height", "spp"]);
        assert_eq!(expected_keys("unknown field `x`, expected `y`"), vec!["y"]);
        assert!(expected_keys("unknown field `x`, there are no fields").is_empty());
    }
}
