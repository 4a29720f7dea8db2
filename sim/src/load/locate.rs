//! Finds the lines and columns of field paths in YAML text, all in one reading.
//!
//! serde_yaml keeps no positions once a value is deserialised, but it puts the position
//! of the node being read into any error raised while reading it. So the text is read a
//! second time by a visitor that walks down the paths asked for and, at each node on
//! them, raises an error of its own on purpose: on a scalar (a value, or a key) by
//! failing its visit. The error carries the scalar's position; the enclosing list or
//! mapping visitor catches it and reads on. serde_yaml has consumed the scalar's event
//! before the visit fails, so reading on is sound. A list or mapping is never failed (its
//! closing event would be left unread): it takes the position of its first scalar, and
//! steps back from there over the brackets (`[`, `{`) or dashes that open it and the
//! lists and mappings between, so that it points where libyaml itself would: at its
//! bracket, its first dash, or (a block mapping) its first key.
//!
//! A path that goes further than the text (a field left out) gets the position of its
//! deepest node that exists: the mapping that lacks the field.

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

/// What to point at when the path's last node is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aim {
    /// The value of the last field (or the list item).
    Value,
    /// The last field's key, as for "this field does not belong here".
    Key,
}

/// The message of the walk's own errors, told apart from real YAML errors by it.
const FOUND: &str = "arbor-sim: located";

type Mark = (usize, usize);

/// The 1-based line and column of each target, or of its deepest ancestor in the text;
/// `None` when the text cannot be walked (it is not the YAML the paths describe).
pub fn locate_all(text: &str, targets: &[(&FieldPath, Aim)]) -> Vec<Option<Mark>> {
    let mut trie = vec![TrieNode::default()];
    for (path, _) in targets {
        insert(&mut trie, path);
    }
    let state = std::cell::RefCell::new(State { trie, pending: Vec::new(), open: Vec::new(), raised: None });
    let walked = Node { state: &state, trie: Some(0) }.deserialize(serde_yaml::Deserializer::from_str(text));
    let state = state.into_inner();
    if walked.is_err() {
        return vec![None; targets.len()];
    }
    let lines = LineStarts::new(text);
    let value = |node: &TrieNode| node.value.as_ref().map(|(mark, levels)| lines.opener(text, *mark, levels));
    let find = |id: usize, seg: &Seg| state.trie[id].children.iter().find(|(s, _)| s == seg).map(|&(_, c)| c);
    targets
        .iter()
        .map(|(path, aim)| {
            // The deepest node on the path that the text has.
            let mut best = value(&state.trie[0]);
            let mut id = 0;
            for (depth, seg) in path.0.iter().enumerate() {
                let Some(child) = find(id, seg) else { break };
                id = child;
                let node = &state.trie[id];
                let mark = if depth + 1 == path.0.len() && *aim == Aim::Key {
                    node.key.or(value(node))
                } else {
                    value(node).or(node.key)
                };
                best = mark.or(best);
            }
            best
        })
        .collect()
}

/// A list or a mapping.
#[derive(Clone, Copy, Debug)]
enum Kind {
    List,
    Mapping,
}

/// Byte offsets of line starts, to turn marks into offsets and back.
struct LineStarts(Vec<usize>);

impl LineStarts {
    fn new(text: &str) -> LineStarts {
        LineStarts(std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect())
    }

    /// Where a list or a mapping opens whose first scalar is at `mark`, inside `levels`
    /// (innermost first, the node itself last).
    ///
    /// Stepping back from the scalar over blanks, each `[` or `{`, or the `-` of a block
    /// list, opens one level; a block mapping has no opener and starts at its first key.
    fn opener(&self, text: &str, mark: Mark, levels: &[Kind]) -> Mark {
        let (line, column) = mark;
        let Some(&start) = self.0.get(line.wrapping_sub(1)) else { return mark };
        let Some(mut at) = text[start..].char_indices().nth(column.wrapping_sub(1)).map(|(i, _)| start + i) else {
            return mark;
        };
        for level in levels {
            let before = text[..at].trim_end_matches([' ', '\t', '\r', '\n']);
            match (before.as_bytes().last(), level) {
                (Some(b'['), Kind::List) | (Some(b'{'), Kind::Mapping) => at = before.len() - 1,
                (Some(b'-'), Kind::List) if before.len() < at => at = before.len() - 1,
                (Some(_) | None, Kind::List | Kind::Mapping) => {}
            }
        }
        self.mark(text, at)
    }

    fn mark(&self, text: &str, at: usize) -> Mark {
        let line = self.0.partition_point(|&s| s <= at);
        let start = self.0[line - 1];
        (line, text[start..at].chars().count() + 1)
    }
}

/// One node of the paths asked for, with the marks found for it.
#[derive(Default)]
struct TrieNode {
    children: Vec<(Seg, usize)>,
    /// Where the node's value starts: for a scalar, its mark; for a list or a mapping,
    /// the mark of its first scalar and the lists and mappings it lies in, from the
    /// innermost out to the node itself, to find the node's own opening bracket from.
    value: Option<(Mark, Vec<Kind>)>,
    /// Where its key is, for a mapping's field.
    key: Option<Mark>,
}

fn insert(trie: &mut Vec<TrieNode>, path: &FieldPath) -> usize {
    let mut id = 0;
    for seg in &path.0 {
        id = match trie[id].children.iter().find(|(s, _)| s == seg) {
            Some(&(_, child)) => child,
            None => {
                let child = trie.len();
                trie.push(TrieNode::default());
                trie[id].children.push((seg.clone(), child));
                child
            }
        };
    }
    id
}

struct State {
    trie: Vec<TrieNode>,
    /// Lists and mappings on the paths whose first scalar has not been read yet, with
    /// their depth.
    pending: Vec<(usize, usize)>,
    /// The lists and mappings the walk is inside, outermost first.
    open: Vec<Kind>,
    /// Set by a scalar failing on purpose: the trie node it is the value of, and the one
    /// it is the key of.
    raised: Option<Raised>,
}

#[derive(Clone, Copy)]
struct Raised {
    value_of: Option<usize>,
    key_of: Option<usize>,
}

type Cell<'s> = &'s std::cell::RefCell<State>;

/// Fails a scalar on purpose, so that serde_yaml attaches its position.
fn raise<E: de::Error>(state: Cell, raised: Raised) -> E {
    state.borrow_mut().raised = Some(raised);
    E::custom(FOUND)
}

/// After an error from a child: records the mark if the error was ours, else passes it on.
fn caught<E: de::Error>(state: Cell, e: E) -> Result<Option<usize>, E> {
    let Some(raised) = state.borrow_mut().raised.take() else { return Err(e) };
    let mark = mark_of(&e.to_string());
    let mut st = state.borrow_mut();
    for (id, depth) in std::mem::take(&mut st.pending) {
        let levels: Vec<Kind> = st.open[depth - 1..].iter().rev().copied().collect();
        st.trie[id].value = Some((mark, levels));
    }
    if let Some(id) = raised.value_of {
        st.trie[id].value = Some((mark, Vec::new()));
    }
    if let Some(id) = raised.key_of {
        st.trie[id].key = Some(mark);
    }
    Ok(raised.key_of)
}

/// The position serde_yaml appends to a message: "… at line 3 column 5". It leaves it out
/// only for the very first character.
fn mark_of(message: &str) -> Mark {
    let parse = || -> Option<Mark> {
        let (_, place) = message.rsplit_once(" at line ")?;
        let (line, column) = place.split_once(" column ")?;
        Some((line.trim().parse().ok()?, column.trim().parse().ok()?))
    };
    parse().unwrap_or((1, 1))
}

/// A value on the walk: `trie` is its node when it lies on a path.
#[derive(Clone, Copy)]
struct Node<'s> {
    state: Cell<'s>,
    trie: Option<usize>,
}

impl Node<'_> {
    /// Whether this value need be read at all: it is on a path, or some list or mapping
    /// on a path still waits for its first scalar.
    fn wanted(&self) -> bool {
        self.trie.is_some() || !self.state.borrow().pending.is_empty()
    }

    fn scalar<E: de::Error>(self) -> Result<(), E> {
        if self.wanted() {
            Err(raise(self.state, Raised { value_of: self.trie, key_of: None }))
        } else {
            Ok(())
        }
    }

    fn child(&self, seg: &Seg) -> Option<usize> {
        let id = self.trie?;
        let st = self.state.borrow();
        st.trie[id].children.iter().find(|(s, _)| s == seg).map(|&(_, child)| child)
    }

    /// Starts a list or a mapping: it waits for its first scalar.
    fn open(&self, kind: Kind) {
        let mut st = self.state.borrow_mut();
        st.open.push(kind);
        if let Some(id) = self.trie {
            let depth = st.open.len();
            st.pending.push((id, depth));
        }
    }

    /// Ends a list or a mapping: an empty one stops waiting.
    fn close(&self) {
        let mut st = self.state.borrow_mut();
        st.open.pop();
        if let Some(id) = self.trie {
            st.pending.retain(|&(p, _)| p != id);
        }
    }
}

impl<'de> DeserializeSeed<'de> for Node<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        if self.wanted() {
            d.deserialize_any(self)
        } else {
            d.deserialize_ignored_any(IgnoredAny).map(|_| ())
        }
    }
}

impl<'de> Visitor<'de> for Node<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any YAML node")
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        self.scalar()
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        self.scalar()
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.scalar()
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        self.scalar()
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        self.open(Kind::List);
        for i in 0.. {
            let item = Node { state: self.state, trie: self.child(&Seg::Index(i)) };
            match seq.next_element_seed(item) {
                Ok(Some(())) => {}
                Ok(None) => break,
                Err(e) => {
                    caught(self.state, e)?;
                }
            }
        }
        self.close();
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        self.open(Kind::Mapping);
        loop {
            let key = Key { node: self };
            let field = match map.next_key_seed(key) {
                Ok(Some(field)) => field,
                Ok(None) => break,
                Err(e) => caught(self.state, e)?,
            };
            let value = Node { state: self.state, trie: field };
            if let Err(e) = map.next_value_seed(value) {
                caught(self.state, e)?;
            }
        }
        self.close();
        Ok(())
    }
}

/// Reads a mapping's key; its value is the trie node of the field, when on a path.
struct Key<'s> {
    node: Node<'s>,
}

impl<'de> DeserializeSeed<'de> for Key<'_> {
    type Value = Option<usize>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Option<usize>, D::Error> {
        d.deserialize_any(self)
    }
}

impl Key<'_> {
    /// A key that is not text never names one of our fields, but may be a first scalar.
    fn other<E: de::Error>(self) -> Result<Option<usize>, E> {
        if self.node.state.borrow().pending.is_empty() {
            Ok(None)
        } else {
            Err(raise(self.node.state, Raised { value_of: None, key_of: None }))
        }
    }
}

impl<'de> Visitor<'de> for Key<'_> {
    type Value = Option<usize>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a key")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Option<usize>, E> {
        let field = self.node.trie.and_then(|id| {
            let st = self.node.state.borrow();
            st.trie[id].children.iter().find(|(s, _)| matches!(s, Seg::Key(k) if *k == v)).map(|&(_, c)| c)
        });
        if field.is_some() || !self.node.state.borrow().pending.is_empty() {
            Err(raise(self.node.state, Raised { value_of: None, key_of: field }))
        } else {
            Ok(None)
        }
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<Option<usize>, E> {
        self.other()
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<Option<usize>, E> {
        self.other()
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<Option<usize>, E> {
        self.other()
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<Option<usize>, E> {
        self.other()
    }
    fn visit_unit<E: de::Error>(self) -> Result<Option<usize>, E> {
        self.other()
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Option<usize>, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(None)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Option<usize>, A::Error> {
        while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, path: &[Seg], aim: Aim) -> Option<Mark> {
        let path = FieldPath(path.to_vec());
        locate_all(text, &[(&path, aim)])[0]
    }

    #[test]
    fn scalars_keys_and_openers() {
        let text = "a: 1\nb:\n  - [2, 3]\n  - {c: 4}\nd:\n  e: x\n";
        assert_eq!(at(text, &[Seg::Key("a")], Aim::Value), Some((1, 4)));
        assert_eq!(at(text, &[Seg::Key("a")], Aim::Key), Some((1, 1)));
        // A block list starts at its first dash, a flow one at its bracket.
        assert_eq!(at(text, &[Seg::Key("b")], Aim::Value), Some((3, 3)));
        assert_eq!(at(text, &[Seg::Key("b"), Seg::Index(0)], Aim::Value), Some((3, 5)));
        assert_eq!(at(text, &[Seg::Key("b"), Seg::Index(0), Seg::Index(1)], Aim::Value), Some((3, 9)));
        assert_eq!(at(text, &[Seg::Key("b"), Seg::Index(1)], Aim::Value), Some((4, 5)));
        assert_eq!(at(text, &[Seg::Key("b"), Seg::Index(1), Seg::Key("c")], Aim::Value), Some((4, 9)));
        // A block mapping starts at its first key.
        assert_eq!(at(text, &[Seg::Key("d")], Aim::Value), Some((6, 3)));
        assert_eq!(at(text, &[Seg::Key("d"), Seg::Key("e")], Aim::Value), Some((6, 6)));
        // What is not there points at its deepest ancestor that is.
        assert_eq!(at(text, &[Seg::Key("b"), Seg::Index(7)], Aim::Value), Some((3, 3)));
        assert_eq!(at(text, &[Seg::Key("zzz")], Aim::Value), Some((1, 1)));
    }

    #[test]
    fn many_targets_in_one_reading() {
        let text = "p:\n  - {n: a, s: -1}\n  - {n: b, s: -2}\n  - {n: c, s: -3}\n";
        let paths: Vec<FieldPath> =
            (0..3).map(|i| FieldPath(vec![Seg::Key("p"), Seg::Index(i), Seg::Key("s")])).collect();
        let targets: Vec<(&FieldPath, Aim)> = paths.iter().map(|p| (p, Aim::Value)).collect();
        assert_eq!(locate_all(text, &targets), [Some((2, 15)), Some((3, 15)), Some((4, 15))]);
    }
}
