//! Finds the line and column of a field path in YAML text.
//!
//! serde_yaml keeps no positions once a value is deserialised, but it does put the position
//! of the node being read into any error raised while reading it. So to find
//! `people[2].start`, the text is read again by a `DeserializeSeed` that walks down that
//! path, skipping everything else, and raises an error of its own on reaching the node; the
//! error's location is the node's. When the path goes further than the text (a field left
//! out), the walk stops at the deepest node that exists, so the error points at the
//! mapping that lacks the field.

use serde::de::{self, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::Deserializer;
use std::fmt;

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(&'static str),
    Index(usize),
}

/// A field path like `people[2].behaviour.kind`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FieldPath(pub Vec<Seg>);

impl FieldPath {
    pub fn root() -> FieldPath {
        FieldPath(Vec::new())
    }

    /// This path, one field further.
    pub fn key(&self, key: &'static str) -> FieldPath {
        let mut segs = self.0.clone();
        segs.push(Seg::Key(key));
        FieldPath(segs)
    }

    /// This path, one list item further.
    pub fn index(&self, i: usize) -> FieldPath {
        let mut segs = self.0.clone();
        segs.push(Seg::Index(i));
        FieldPath(segs)
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Key(k) if i == 0 => f.write_str(k)?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// What the walk points at when it reaches the path's end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aim {
    /// The value of the last field (or the list item).
    Value,
    /// The last field's key, as for "this field does not belong here".
    Key,
}

/// The message of the walk's own error, told apart from real YAML errors by it.
const FOUND: &str = "arbor-sim: located";

/// The 1-based line and column of `path` in `text`, or of its deepest existing ancestor.
pub fn locate(text: &str, path: &FieldPath, aim: Aim) -> Option<(usize, usize)> {
    let walk = Walk { rest: &path.0, aim };
    match walk.deserialize(serde_yaml::Deserializer::from_str(text)) {
        Ok(()) => None,
        Err(e) if e.to_string().contains(FOUND) => e.location().map(|l| (l.line(), l.column())),
        Err(_) => None,
    }
}

/// Walks down `rest`; never returns `Ok` except for text that is not YAML-shaped like the path.
struct Walk<'p> {
    rest: &'p [Seg],
    aim: Aim,
}

fn found<E: de::Error>() -> E {
    E::custom(FOUND)
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any YAML node")
    }

    // Reaching a scalar ends the walk, whether or not the path goes on: it is the deepest
    // node there is.
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        Err(found())
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        Err(found())
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        Err(found())
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        Err(found())
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        Err(found())
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Err(found())
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        Err(found())
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let (Some(Seg::Index(want)), rest) = split(self.rest) else {
            return Err(found());
        };
        for _ in 0..*want {
            if seq.next_element::<IgnoredAny>()?.is_none() {
                return Err(found());
            }
        }
        match seq.next_element_seed(Walk { rest, aim: self.aim })? {
            Some(()) | None => Err(found()),
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let (Some(Seg::Key(want)), rest) = split(self.rest) else {
            return Err(found());
        };
        let at_key = rest.is_empty() && self.aim == Aim::Key;
        while let Some(matched) = map.next_key_seed(Key { want, at_key })? {
            if matched {
                return map.next_value_seed(Walk { rest, aim: self.aim });
            }
            map.next_value::<IgnoredAny>()?;
        }
        // The field is not there: point at the mapping that lacks it.
        Err(found())
    }
}

fn split(path: &[Seg]) -> (Option<&Seg>, &[Seg]) {
    match path.split_first() {
        Some((first, rest)) => (Some(first), rest),
        None => (None, path),
    }
}

/// Reads one key: `Ok(true)` if it is `want`, or the walk's error at the key itself when
/// the key is the target.
struct Key {
    want: &'static str,
    at_key: bool,
}

impl<'de> DeserializeSeed<'de> for Key {
    type Value = bool;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<bool, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Key {
    type Value = bool;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a key")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<bool, E> {
        match (v == self.want, self.at_key) {
            (true, true) => Err(found()),
            (matched, _) => Ok(matched),
        }
    }

    // Keys that are not strings never name one of our fields.
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<bool, E> {
        Ok(false)
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<bool, E> {
        Ok(false)
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<bool, E> {
        Ok(false)
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<bool, E> {
        Ok(false)
    }
    fn visit_unit<E: de::Error>(self) -> Result<bool, E> {
        Ok(false)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<bool, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(false)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<bool, A::Error> {
        while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(false)
    }
}
