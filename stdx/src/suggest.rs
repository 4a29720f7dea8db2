//! Words for messages: the name a typo probably meant, and singular or plural.

/// The closest of `candidates` to `name`, if one is close enough to be a typo.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(f64, &str)> = None;
    for candidate in candidates {
        let score = strsim::jaro_winkler(name, candidate);
        // Jaro's match window is zero for three letters, so `sya` is far from `say` by it;
        // one edit or one swapped pair is a typo at any length
        let one_slip = name.len() >= 3 && strsim::osa_distance(name, candidate) <= 1;
        let close =
            score > 0.85 || one_slip || strsim::levenshtein(name, candidate) <= name.len().min(candidate.len()) / 3;
        let score = if one_slip { score + 1.0 } else { score };
        if close && best.is_none_or(|(s, _)| score > s) {
            best = Some((score, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// `one` when `n` is 1, else `many`: `plural(n, "person", "people")`.
pub fn plural<'a>(n: usize, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 {
        one
    } else {
        many
    }
}

#[cfg(test)]
mod tests {
    use super::{did_you_mean, plural};

    #[test]
    fn a_swapped_pair_or_one_slip_is_a_typo_and_a_stranger_is_not() {
        let names = ["say", "stop", "sequence", "navigate", "wait_for_person"];
        assert_eq!(did_you_mean("sya", names), Some("say"));
        assert_eq!(did_you_mean("sequnce", names), Some("sequence"));
        assert_eq!(did_you_mean("naviagte", names), Some("navigate"));
        assert_eq!(did_you_mean("wait_for_preson", names), Some("wait_for_person"));
        assert_eq!(did_you_mean("listen", names), None);
        assert_eq!(did_you_mean("xy", names), None);
        assert_eq!(did_you_mean("say", []), None);
    }

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        assert_eq!(plural(1, "person", "people"), "person");
        assert_eq!(plural(0, "person", "people"), "people");
        assert_eq!(plural(2, "file", "files"), "files");
    }
}
