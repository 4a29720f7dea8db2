//! How long speaking takes: the one speech rate, used for the robot's `say` (where no
//! speaker reports when it is done) and for the simulated people's lines, so that a
//! robot and a person saying the same words take the same time.

/// Seconds per spoken word: 150 words a minute, an unhurried conversational rate.
pub const SECONDS_PER_WORD: f64 = 0.4;

/// How long `text` takes to say: its words at [`SECONDS_PER_WORD`], at least one word's
/// time (an empty line is still a turn taken).
pub fn speaking_time(text: &str) -> f64 {
    text.split_whitespace().count().max(1) as f64 * SECONDS_PER_WORD
}

#[cfg(test)]
mod tests {
    use super::speaking_time;

    #[test]
    fn a_word_takes_four_tenths_of_a_second_and_silence_one_word() {
        assert!((speaking_time("Hello!") - 0.4).abs() < 1e-9);
        assert!((speaking_time("The toilets are this way.") - 2.0).abs() < 1e-9);
        assert!((speaking_time("") - 0.4).abs() < 1e-9);
    }
}
