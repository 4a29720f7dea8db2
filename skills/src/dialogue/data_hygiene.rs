//! Held-out sentences that a model has, in effect, already seen: a validation or test
//! sentence equal to a training sentence, contained in one word for word, its words in
//! another order, or a few letters or one word from one, once both are [`normalise`]d. Such a sentence measures memory, not
//! generalisation; `arbor data check` and the data's tests look for them.

use super::intent_data::{normalise, Example};

/// Two sentences at most this many characters apart (normalised) are near: a typo, a
/// spelling ("recognise", "recognize"), a contraction ("what's", "what is") — one
/// character in a sentence shorter than [`LONG_LETTERS`], where two are a word ("who
/// made you", "who are you").
pub const NEAR_LETTERS: usize = 2;
pub const LONG_LETTERS: usize = 15;
/// Two sentences of at least [`TEMPLATE_WORDS`] words, one word apart (swapped, added or
/// dropped), are near too: the same template with one word changed ("can you take me
/// around the station", "can you show me around the station"). Shorter, one word is
/// the sentence ("where can I smoke", "where can I eat"). Both numbers were chosen by
/// judging the pairs they flag in the validation files, and reported on the test files
/// (docs/SKILLS.md).
pub const NEAR_WORDS: usize = 1;
pub const TEMPLATE_WORDS: usize = 5;

/// How a held-out sentence leaks from a training one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LeakKind {
    /// The same once normalised.
    Equal,
    /// The held-out sentence is a run of whole words of the training one.
    Contained,
    /// The same words in another order, or one of them said twice ("add my face please",
    /// "please add my face"; "bye bye robot", "bye robot").
    Reordered,
    /// [`NEAR_LETTERS`] characters apart, or the same template with one word changed.
    Near { letters: usize, words: usize },
}

impl LeakKind {
    pub fn describe(&self) -> String {
        match self {
            LeakKind::Equal => "equals".to_owned(),
            LeakKind::Contained => "is contained in".to_owned(),
            LeakKind::Reordered => "has the words of".to_owned(),
            LeakKind::Near { letters, words } if *letters <= NEAR_LETTERS => {
                format!("is {letters} letter{} from", if *letters == 1 { "" } else { "s" })
            }
            LeakKind::Near { words, .. } => format!("is {words} word{} from", if *words == 1 { "" } else { "s" }),
        }
    }
}

/// A sentence and the file it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sourced {
    pub origin: String,
    pub example: Example,
}

/// A held-out sentence that leaks, and the training sentence it leaks from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Leak {
    pub held_out: Sourced,
    pub training: Sourced,
    pub kind: LeakKind,
}

impl Leak {
    /// `validation: "good bye" is 1 letter from extra_train: "goodbye"`.
    pub fn line(&self) -> String {
        format!(
            "{}: \"{}\" {} {}: \"{}\"",
            self.held_out.origin,
            self.held_out.example.text,
            self.kind.describe(),
            self.training.origin,
            self.training.example.text
        )
    }
}

/// How `held` leaks from `training`, if it does; `held` and `training` normalised.
pub fn leak_kind(held: &str, training: &str) -> Option<LeakKind> {
    if held.is_empty() || training.is_empty() {
        return None;
    }
    if held == training {
        return Some(LeakKind::Equal);
    }
    if format!(" {training} ").contains(&format!(" {held} ")) {
        return Some(LeakKind::Contained);
    }
    let words_of = |s| -> std::collections::BTreeSet<&str> { str::split(s, ' ').collect() };
    if words_of(held) == words_of(training) {
        return Some(LeakKind::Reordered);
    }
    // the length difference alone is a lower bound on the distance
    let letters = if held.chars().count().abs_diff(training.chars().count()) <= NEAR_LETTERS {
        strsim::levenshtein(held, training)
    } else {
        usize::MAX
    };
    let (a, b): (Vec<&str>, Vec<&str>) = (held.split(' ').collect(), training.split(' ').collect());
    let words = if a.len().min(b.len()) >= TEMPLATE_WORDS && a.len().abs_diff(b.len()) <= NEAR_WORDS {
        strsim::generic_levenshtein(&a, &b)
    } else {
        usize::MAX
    };
    let allowed = if held.chars().count().min(training.chars().count()) >= LONG_LETTERS { NEAR_LETTERS } else { 1 };
    (letters <= allowed || words <= NEAR_WORDS).then_some(LeakKind::Near { letters, words })
}

/// Every held-out sentence that leaks from a training one: each with the closest training
/// sentence it leaks from, equal before contained before near. An equal sentence leaks
/// whatever its label (or contradicts it); a contained or near one only from a sentence
/// of its own label — "where is the exit" (none of the intents) near "where is the
/// toilet" is the near miss it is there to test, not a leak.
pub fn find_leaks(held_out: &[Sourced], training: &[Sourced]) -> Vec<Leak> {
    let trained: Vec<(String, &Sourced)> = training.iter().map(|s| (normalise(&s.example.text), s)).collect();
    let mut leaks = Vec::new();
    for held in held_out {
        let text = normalise(&held.example.text);
        let found = trained
            .iter()
            .filter_map(|(t, source)| leak_kind(&text, t).map(|kind| (kind, *source)))
            .filter(|(kind, source)| *kind == LeakKind::Equal || source.example.label == held.example.label)
            .min_by_key(|(kind, _)| match kind {
                LeakKind::Equal => 0,
                LeakKind::Contained | LeakKind::Reordered => 1,
                LeakKind::Near { letters, .. } => 1 + (*letters).min(NEAR_LETTERS + 1),
            });
        if let Some((kind, source)) = found {
            leaks.push(Leak { held_out: held.clone(), training: source.clone(), kind });
        }
    }
    leaks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sourced(origin: &str, text: &str) -> Sourced {
        Sourced { origin: origin.to_owned(), example: Example { text: text.to_owned(), label: "greeting".to_owned() } }
    }

    #[test]
    fn equal_contained_and_near_are_found_and_the_rest_is_not() {
        assert_eq!(leak_kind("hello robot", "hello robot"), Some(LeakKind::Equal));
        assert_eq!(leak_kind("take me on a tour", "please take me on a tour now"), Some(LeakKind::Contained));
        assert_eq!(leak_kind("please add my face", "add my face please"), Some(LeakKind::Reordered));
        assert_eq!(leak_kind("bye bye robot", "bye robot"), Some(LeakKind::Reordered));
        assert_eq!(leak_kind("is it late", "it is late now"), None);
        // whole words only
        assert_eq!(leak_kind("to", "tour please"), None);
        assert!(matches!(leak_kind("good bye", "goodbye"), Some(LeakKind::Near { letters: 1, .. })));
        assert!(matches!(
            leak_kind("can you take me around the station", "can you show me around the station"),
            Some(LeakKind::Near { words: 1, .. })
        ));
        // short sentences one word apart are different sentences
        assert_eq!(leak_kind("who made you", "who are you"), None);
        assert_eq!(leak_kind("where can i smoke", "where can i eat"), None);
        assert_eq!(leak_kind("hi", "hey"), None);
        assert_eq!(leak_kind("where is the toilet", "where is the ticket office"), None);
    }

    #[test]
    fn each_leak_names_both_files_and_the_closest_training_sentence() {
        let held = [sourced("validation", "Good bye!"), sourced("validation", "what a lovely station")];
        let training = [sourced("train", "goodbyes"), sourced("extra_train", "good-bye")];
        let leaks = find_leaks(&held, &training);
        assert_eq!(leaks.len(), 1, "{leaks:?}");
        // contained in a sentence of another label is no leak
        let mut other = sourced("train", "good bye and see you, robot");
        other.example.label = "unknown".to_owned();
        assert!(find_leaks(&[sourced("test", "good bye")], &[other]).is_empty());
        assert_eq!(leaks[0].kind, LeakKind::Equal);
        assert_eq!(leaks[0].line(), "validation: \"Good bye!\" equals extra_train: \"good-bye\"");
    }
}
