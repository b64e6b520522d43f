//! Where in a scene file's text a parser message points: byte offsets to line and column,
//! and the key a serde message quotes. A leaf: the parser and the unknown-key pass both
//! use it.

/// 1-based (line, column) of byte `offset` in `text`; `None` past its end or inside a
/// multi-byte character.
pub(super) fn line_col(text: &str, offset: usize) -> Option<(usize, usize)> {
    let before = text.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|s| s.chars().count()).unwrap_or(0) + 1;
    Some((line, col))
}

/// The first `backticked` word after `prefix` in a serde message.
pub(super) fn backticked_after<'m>(msg: &'m str, prefix: &str) -> Option<&'m str> {
    let rest = msg.split_once(prefix)?.1;
    let rest = rest.strip_prefix('`')?;
    Some(rest.split_once('`')?.0)
}
