//! `[x, y, z]` fields, read as exactly three numbers.
//!
//! serde's `[f64; 3]` takes the first three values of a TOML array and
//! drops the rest without a word, so `color = [0.5, 0.2, 0.1, 9.0]` was
//! read as a valid colour. Here a longer array is refused like a shorter
//! one: `must be an array of 3 numbers, not 4 values`.

use std::fmt;

use serde::Deserializer;
use serde::de::{Error, SeqAccess, Visitor};

/// Reads a field of three numbers (`#[serde(with = "three")]`).
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    d.deserialize_seq(Three)
}

/// An optional field of three numbers (`#[serde(default, with =
/// "three::option")]`): missing is `None`.
pub(crate) mod option {
    use serde::Deserializer;

    /// Reads a present field as [`super::deserialize`] does.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<[f64; 3]>, D::Error> {
        super::deserialize(d).map(Some)
    }
}

struct Three;

impl<'de> Visitor<'de> for Three {
    type Value = [f64; 3];

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        // serde's own wording for an array, which the scene file's error
        // messages turn into `an array of 3 numbers`.
        f.write_str("an array of length 3")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; 3], A::Error> {
        let mut v = [0.0; 3];
        let mut n = 0;
        while let Some(x) = seq.next_element::<f64>()? {
            if let Some(slot) = v.get_mut(n) {
                *slot = x;
            }
            n += 1;
        }
        if n == 3 {
            Ok(v)
        } else {
            Err(A::Error::invalid_length(n, &self))
        }
    }
}
