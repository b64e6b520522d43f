//! [`name_table!`]: the `ALL` / `name` / `from_name` table of a closed enum of named
//! choices (sky models, medium kinds, phase functions, light samplers, sweep keys), written
//! once per enum instead of three hand-kept lists that can drift apart.
//!
//! A leaf: it imports nothing, and every layer may use it.

/// Implements, for a field-less enum, the name table every syntax reads it through:
///
/// - `pub const ALL: [Self; N]`: every variant, in the order listed (documentation order);
/// - `pub fn name(self) -> &'static str`: the canonical name (the first one listed);
/// - `pub fn from_name(s: &str) -> Option<Self>`: the variant whose name or alias is `s`
///   (`None` when unknown). With `fold = f`, `s` is first passed through `f: fn(&str) ->
///   String` (e.g. lowercase it), and the names and aliases must be written folded.
///
/// ```text
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// enum Shape { Ball, Cube }
/// name_table!(Shape { Ball => "ball" | "sphere", Cube => "cube" });
/// assert_eq!(Shape::ALL, [Shape::Ball, Shape::Cube]);
/// assert_eq!(Shape::from_name("sphere"), Some(Shape::Ball));
/// assert_eq!(Shape::Cube.name(), "cube");
/// assert_eq!(Shape::from_name("Cube"), None);
/// ```
///
/// (The unit test below runs this example.)
macro_rules! name_table {
    ($ty:ident { $($variant:ident => $name:literal $(| $alias:literal)*),+ $(,)? }
     $(, fold = $fold:expr)? $(, deserialize = $what:literal)?) => {
        impl $ty {
            /// Every variant, in documentation order.
            pub const ALL: [$ty; [$(stringify!($variant)),+].len()] = [$($ty::$variant),+];

            /// The canonical name (what messages and `--help` print).
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }

            /// The variant named `s` (its name or an alias); `None` when unknown.
            pub fn from_name(s: &str) -> Option<Self> {
                $(let folded: String = ($fold)(s); let s: &str = &folded;)?
                match s {
                    $($name $(| $alias)* => Some($ty::$variant),)+
                    _ => None,
                }
            }
        }

        $(impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = <String as serde::Deserialize>::deserialize(d)?;
                $ty::from_name(&s).ok_or_else(|| {
                    let names = $ty::ALL.map($ty::name).join(", ");
                    serde::de::Error::custom(format!(
                        "unknown {} \"{s}\" (expected {names})",
                        $what
                    ))
                })
            }
        })?
    };
}

pub(crate) use name_table;

#[cfg(test)]
mod tests {
    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Pick {
        One,
        Two,
    }
    name_table!(Pick { One => "one" | "1", Two => "two" }, fold = |s: &str| s.to_lowercase());

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Shape {
        Ball,
        Cube,
    }
    name_table!(Shape { Ball => "ball" | "sphere", Cube => "cube" }, deserialize = "shape");

    #[test]
    fn doc_example() {
        assert_eq!(Shape::ALL, [Shape::Ball, Shape::Cube]);
        assert_eq!(Shape::from_name("sphere"), Some(Shape::Ball));
        assert_eq!(Shape::Cube.name(), "cube");
        assert_eq!(Shape::from_name("Cube"), None, "no fold: exact");
    }

    #[test]
    fn deserialises_through_the_table() {
        let ok: Result<Shape, _> = serde_json::from_str("\"sphere\"");
        assert_eq!(ok.ok(), Some(Shape::Ball), "alias");
        let bad = serde_json::from_str::<Shape>("\"cone\"").err().map(|e| e.to_string());
        assert!(
            bad.as_deref()
                .is_some_and(|m| m.starts_with("unknown shape \"cone\" (expected ball, cube)")),
            "message lists the names: {bad:?}"
        );
    }

    #[test]
    fn names_round_trip_and_fold() {
        assert_eq!(Pick::ALL, [Pick::One, Pick::Two], "order as listed");
        for p in Pick::ALL {
            assert_eq!(Pick::from_name(p.name()), Some(p), "round trip {p:?}");
        }
        assert_eq!(Pick::from_name("1"), Some(Pick::One), "alias");
        assert_eq!(Pick::from_name("TWO"), Some(Pick::Two), "folded");
        assert_eq!(Pick::from_name("three"), None, "unknown");
    }
}
