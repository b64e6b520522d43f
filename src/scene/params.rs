//! What the sky, sun and medium validators share: their error ([`ParamError`], which names
//! the key as the user spelt it), and the reader of glTF `extras` values ([`Extras`]) that
//! the scene-extras sky/sun and node-extras medium readers fill their parameters with.

/// A parameter error: the key (as spelt in the syntax at hand — TOML key, glTF extras key
/// or command-line flag — without the caller's prefix) and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The offending key, e.g. `turbidity`, `sun_elevation_deg`, `hg_g`, `--sun-elevation`.
    pub key: String,
    /// What is wrong, including the bad value.
    pub message: String,
}

impl ParamError {
    /// Builds an error for `key`.
    pub fn new(key: &str, message: impl Into<String>) -> Self {
        Self { key: key.to_string(), message: message.into() }
    }
}

/// A glTF `extras` object (Blender Custom Properties), read one typed key at a time. Each
/// getter is `Ok(None)` when the key is absent and an error naming the key when its value
/// has the wrong type.
#[derive(Clone, Copy, Debug)]
pub struct Extras<'a>(pub &'a serde_json::Map<String, serde_json::Value>);

impl<'a> Extras<'a> {
    /// The extras as an object (`None` when they are not one).
    pub fn of(extras: &'a serde_json::Value) -> Option<Self> {
        extras.as_object().map(Extras)
    }

    /// The raw value of `key`.
    pub fn get(&self, key: &str) -> Option<&'a serde_json::Value> {
        self.0.get(key)
    }

    /// A number.
    pub fn num(&self, key: &str) -> Result<Option<f64>, ParamError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| ParamError::new(key, format!("expected a number, got {v}"))),
        }
    }

    /// A number, as `f32`.
    pub fn num32(&self, key: &str) -> Result<Option<f32>, ParamError> {
        self.num(key).map(|v| v.map(|x| x as f32))
    }

    /// A non-negative integer that fits a `u32`.
    pub fn uint(&self, key: &str) -> Result<Option<u32>, ParamError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(v) => v.as_u64().and_then(|x| u32::try_from(x).ok()).map(Some).ok_or_else(|| {
                ParamError::new(key, format!("expected a non-negative integer, got {v}"))
            }),
        }
    }

    /// A string; `what` says what it should be in the error (`"a string"`, `"a file name
    /// string"`, `"a string (preetham, perez, ...)"`).
    pub fn text(&self, key: &str, what: &str) -> Result<Option<&'a str>, ParamError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_str()
                .map(Some)
                .ok_or_else(|| ParamError::new(key, format!("expected {what}, got {v}"))),
        }
    }

    /// Three numbers, `[x, y, z]`.
    pub fn vec3(&self, key: &str) -> Result<Option<[f32; 3]>, ParamError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(v) => match v.as_array().map(Vec::as_slice) {
                Some([x, y, z]) => match (x.as_f64(), y.as_f64(), z.as_f64()) {
                    (Some(x), Some(y), Some(z)) => Ok(Some([x as f32, y as f32, z as f32])),
                    _ => Err(ParamError::new(key, format!("expected 3 numbers, got {v}"))),
                },
                _ => Err(ParamError::new(key, format!("expected an array of 3 numbers, got {v}"))),
            },
        }
    }

    /// A boolean: `true`/`false`, or `1`/`0` (older Blender versions write boolean Custom
    /// Properties as integers).
    pub fn flag(&self, key: &str) -> Result<Option<bool>, ParamError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(serde_json::Value::Bool(b)) => Ok(Some(*b)),
            Some(v) if v.as_f64() == Some(0.0) => Ok(Some(false)),
            Some(v) if v.as_f64() == Some(1.0) => Ok(Some(true)),
            Some(v) => Err(ParamError::new(key, format!("expected true/false (or 1/0), got {v}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_getters_name_the_key() {
        let v = serde_json::json!({
            "n": 2.5, "i": 7, "s": "x", "v": [1, 2, 3], "b": true, "z": 0, "bad": "2"
        });
        let e = Extras::of(&v).expect("an object");
        assert_eq!(e.num("n"), Ok(Some(2.5)), "number");
        assert_eq!(e.num32("absent"), Ok(None), "absent");
        assert_eq!(e.uint("i"), Ok(Some(7)), "integer");
        assert_eq!(e.uint("n").map_err(|e| e.key), Err("n".into()), "fraction is no integer");
        assert_eq!(e.text("s", "a string"), Ok(Some("x")), "text");
        assert_eq!(e.vec3("v"), Ok(Some([1.0, 2.0, 3.0])), "vec3");
        assert_eq!(e.vec3("n").map_err(|e| e.key), Err("n".into()), "not an array");
        assert_eq!(e.flag("b"), Ok(Some(true)), "bool");
        assert_eq!(e.flag("z"), Ok(Some(false)), "0 = false");
        let bad = e.num("bad").err();
        assert!(
            bad.as_ref().is_some_and(|b| b.key == "bad" && b.message.contains("\"2\"")),
            "a string where a number belongs: {bad:?}"
        );
        assert!(Extras::of(&serde_json::json!([1])).is_none(), "not an object");
    }
}
