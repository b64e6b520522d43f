//! A minimal JSON reader for the embedded sky data files (no external dependency).
//!
//! It accepts standard JSON (RFC 8259): objects, arrays, strings (with escapes), numbers,
//! `true`, `false` and `null`. It is only run once per data file inside a `LazyLock`, on
//! text compiled into the binary, so it favours simplicity over speed. Every failure is an
//! `Option::None` (never a panic); the unit tests in `data.rs` check that every embedded file
//! parses and has the expected shape.

/// A parsed JSON value. Objects keep their key order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Json {
    /// `null`.
    Null,
    /// `true` / `false`.
    Bool(bool),
    /// Any number (parsed as f64).
    Num(f64),
    /// A string with escapes resolved.
    Str(String),
    /// An array.
    Arr(Vec<Json>),
    /// An object as (key, value) pairs in file order.
    Obj(Vec<(String, Json)>),
}

/// Maximum nesting depth accepted (the data files nest at most 6 levels).
const MAX_DEPTH: usize = 64;

impl Json {
    /// Parse a complete JSON document; `None` if it is malformed or has trailing garbage.
    pub(crate) fn parse(text: &str) -> Option<Json> {
        let mut p = Parser { s: text.as_bytes(), i: 0 };
        let v = p.value(0)?;
        p.ws();
        (p.i == p.s.len()).then_some(v)
    }

    /// Member `key` of an object.
    pub(crate) fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// Follow a path of object keys.
    pub(crate) fn path(&self, keys: &[&str]) -> Option<&Json> {
        keys.iter().try_fold(self, |v, k| v.get(k))
    }

    /// All numbers of a (nested) array in depth-first order; `None` if a leaf is not a number.
    pub(crate) fn flat_numbers(&self) -> Option<Vec<f64>> {
        fn rec(v: &Json, out: &mut Vec<f64>) -> bool {
            match v {
                Json::Num(x) => {
                    out.push(*x);
                    true
                }
                Json::Arr(a) => a.iter().all(|e| rec(e, out)),
                _ => false,
            }
        }
        let mut out = Vec::new();
        rec(self, &mut out).then_some(out)
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\t' | b'\n' | b'\r') {
            self.i += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn eat(&mut self, lit: &[u8]) -> Option<()> {
        if self.s.get(self.i..self.i + lit.len())? == lit {
            self.i += lit.len();
            Some(())
        } else {
            None
        }
    }

    fn value(&mut self, depth: usize) -> Option<Json> {
        if depth > MAX_DEPTH {
            return None;
        }
        self.ws();
        match self.peek()? {
            b'{' => {
                self.i += 1;
                let mut members = Vec::new();
                self.ws();
                if self.peek()? == b'}' {
                    self.i += 1;
                    return Some(Json::Obj(members));
                }
                loop {
                    self.ws();
                    let k = self.string()?;
                    self.ws();
                    self.eat(b":")?;
                    let v = self.value(depth + 1)?;
                    members.push((k, v));
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        b'}' => {
                            self.i += 1;
                            return Some(Json::Obj(members));
                        }
                        _ => return None,
                    }
                }
            }
            b'[' => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.peek()? == b']' {
                    self.i += 1;
                    return Some(Json::Arr(items));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    self.ws();
                    match self.peek()? {
                        b',' => self.i += 1,
                        b']' => {
                            self.i += 1;
                            return Some(Json::Arr(items));
                        }
                        _ => return None,
                    }
                }
            }
            b'"' => self.string().map(Json::Str),
            b't' => self.eat(b"true").map(|_| Json::Bool(true)),
            b'f' => self.eat(b"false").map(|_| Json::Bool(false)),
            b'n' => self.eat(b"null").map(|_| Json::Null),
            _ => self.number(),
        }
    }

    fn number(&mut self) -> Option<Json> {
        let start = self.i;
        while self.i < self.s.len()
            && matches!(self.s[self.i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
        {
            self.i += 1;
        }
        let text = std::str::from_utf8(&self.s[start..self.i]).ok()?;
        let x: f64 = text.parse().ok()?;
        x.is_finite().then_some(Json::Num(x))
    }

    fn string(&mut self) -> Option<String> {
        self.eat(b"\"")?;
        let mut out = Vec::new();
        loop {
            let c = self.peek()?;
            self.i += 1;
            match c {
                b'"' => return String::from_utf8(out).ok(),
                b'\\' => {
                    let e = self.peek()?;
                    self.i += 1;
                    match e {
                        b'"' => out.push(b'"'),
                        b'\\' => out.push(b'\\'),
                        b'/' => out.push(b'/'),
                        b'b' => out.push(8),
                        b'f' => out.push(12),
                        b'n' => out.push(b'\n'),
                        b'r' => out.push(b'\r'),
                        b't' => out.push(b'\t'),
                        b'u' => {
                            let hex = std::str::from_utf8(self.s.get(self.i..self.i + 4)?).ok()?;
                            self.i += 4;
                            let code = u32::from_str_radix(hex, 16).ok()?;
                            // Surrogate pairs are not needed by the data files: replace them.
                            let ch = char::from_u32(code).unwrap_or('\u{fffd}');
                            let mut buf = [0u8; 4];
                            out.extend_from_slice(ch.encode_utf8(&mut buf).as_bytes());
                        }
                        _ => return None,
                    }
                }
                _ => out.push(c),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_nested_values_and_rejects_garbage() {
        let v =
            Json::parse(r#" {"a": [1, 2.5e1, -3], "b": {"c": "x\"\u00e9"}, "d": [true, null]} "#);
        let v = v.expect("valid JSON must parse");
        assert_eq!(
            v.get("a").and_then(Json::flat_numbers),
            Some(vec![1.0, 25.0, -3.0]),
            "numbers of 'a'"
        );
        assert_eq!(v.path(&["b", "c"]), Some(&Json::Str("x\"é".into())), "escaped string");
        assert!(v.get("d").and_then(Json::flat_numbers).is_none(), "non-numeric leaves");
        for bad in ["", "[1,", "{\"a\" 1}", "[1] x", "[1e999]", "\"abc"] {
            assert!(Json::parse(bad).is_none(), "malformed input {bad:?} must be rejected");
        }
    }
}
