//! Buffer loading (GLB BIN chunk, base64 data URIs, external files) and the URI helpers.

use crate::scene::error::SceneErrorKind as K;
use std::path::Path;

/// Shortens data URIs for messages.
pub(super) fn short_uri(uri: &str) -> String {
    if uri.starts_with("data:") {
        let end = uri.find(',').unwrap_or(uri.len()).min(40);
        format!("{}...", uri.get(..end).unwrap_or("data:"))
    } else {
        uri.to_string()
    }
}

/// Reads every buffer: the GLB BIN chunk, a base64 data URI or an external file.
pub(super) fn load_buffers(
    doc: &gltf::Document,
    dir: &Path,
    blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, K> {
    let mut blob = blob;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let index = b.index();
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| K::MissingBuffer { index, uri: "<GLB BIN chunk>".into() })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    decode_data_uri(rest).ok_or_else(|| {
                        K::Gltf(format!("buffer {index}: malformed data URI {}", short_uri(uri)))
                    })?
                } else {
                    std::fs::read(dir.join(percent_decode(uri)))
                        .map_err(|_| K::MissingBuffer { index, uri: uri.to_string() })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(K::Gltf(format!(
                "buffer {index}: {} bytes available but byteLength is {} (truncated file?)",
                data.len(),
                b.length()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// Decodes the part of a data URI after `data:` (`[mediatype][;base64],payload`).
/// Only base64 payloads are accepted (glTF writes nothing else).
pub(super) fn decode_data_uri(rest: &str) -> Option<Vec<u8>> {
    let (meta, payload) = rest.split_once(',')?;
    if !meta.ends_with(";base64") {
        return None;
    }
    base64_decode(payload)
}

/// Standard-alphabet base64 (RFC 4648 §4), padding optional, whitespace ignored.
pub(crate) fn base64_decode(s: &str) -> Option<Vec<u8>> {
    fn val(c: u8) -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    }
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    for &c in s.as_bytes() {
        if c == b'=' {
            break;
        }
        if c.is_ascii_whitespace() {
            continue;
        }
        acc = (acc << 6) | val(c)?;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// URI percent-decoding (`%20` → space); invalid escapes are kept literally.
pub(super) fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |k: usize| b.get(k).and_then(|&c| (c as char).to_digit(16));
        match (b.get(i), hex(i + 1), hex(i + 2)) {
            (Some(b'%'), Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (Some(&c), _, _) => {
                out.push(c);
                i += 1;
            }
            (None, _, _) => break,
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip() {
        assert_eq!(base64_decode("TWFu").as_deref(), Some(&b"Man"[..]), "no padding");
        assert_eq!(base64_decode("TWE=").as_deref(), Some(&b"Ma"[..]), "one pad");
        assert_eq!(base64_decode("TQ==").as_deref(), Some(&b"M"[..]), "two pads");
        assert_eq!(base64_decode("T*Q="), None, "bad char");
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("Normal%20Map.png"), "Normal Map.png", "space");
        assert_eq!(percent_decode("a%2"), "a%2", "truncated escape kept");
        assert_eq!(percent_decode("100%zz"), "100%zz", "invalid escape kept");
    }
}
