//! The shipped intent sentences and the TSV reader: counts, no repeats, header variants,
//! and a located message for every kind of bad file.

use std::collections::HashMap;

use arbor_skills::dialogue::intent_data::{
    builtin_split, normalise, read_extra_file, read_file, read_tsv, DataError, Example, INTENTS, SPLITS, UNKNOWN,
};

fn split(name: &str) -> Vec<Example> {
    builtin_split(name).unwrap_or_else(|e| panic!("{e}"))
}

fn counts(examples: &[Example]) -> HashMap<&str, usize> {
    let mut counts = HashMap::new();
    for e in examples {
        *counts.entry(e.label.as_str()).or_default() += 1;
    }
    counts
}

/// The whole message of a file that must fail.
fn error(text: &str) -> String {
    match read_tsv(text, "x.tsv") {
        Ok(examples) => panic!("expected an error, read {examples:?}"),
        Err(e) => e.to_string(),
    }
}

fn ex(text: &str, label: &str) -> Example {
    Example { text: text.to_string(), label: label.to_string() }
}

#[test]
fn intents_are_in_the_fixed_order() {
    assert_eq!(INTENTS, ["greeting", "goodbye", "bathroom", "tour", "time", "add_to_db"]);
    assert_eq!(UNKNOWN, "unknown");
}

#[test]
fn each_intent_has_25_train_and_10_validation_sentences() {
    for (name, per_intent) in [("train", 25), ("validation", 10)] {
        let examples = split(name);
        let counts = counts(&examples);
        for intent in INTENTS {
            assert_eq!(counts.get(intent), Some(&per_intent), "{intent} in {name}");
        }
        assert_eq!(counts.len(), INTENTS.len(), "only the six intents in {name}");
        assert_eq!(examples.len(), per_intent * INTENTS.len());
    }
}

#[test]
fn the_test_file_keeps_what_the_hygiene_check_left() {
    // 10 an intent, less the 23 sentences moved to `moved_from_held_out.tsv` because a
    // training sentence held them (the test file is spent: nothing is added to it)
    let examples = split("test");
    let counts = counts(&examples);
    let expected = [("greeting", 4), ("goodbye", 7), ("bathroom", 8), ("tour", 9), ("time", 4), ("add_to_db", 5)];
    for (intent, n) in expected {
        assert_eq!(counts.get(intent), Some(&n), "{intent} in test");
    }
    assert_eq!(examples.len(), 37);
}

#[test]
fn the_extra_training_sentences_cover_every_intent_and_unknown() {
    let extra = split("extra_train");
    let counts = counts(&extra);
    for label in INTENTS.iter().chain([&UNKNOWN]) {
        assert!(counts.get(label).is_some_and(|&n| n >= 50), "{label}: {:?} in extra_train", counts.get(label));
    }
    assert_eq!(counts.len(), INTENTS.len() + 1);
}

#[test]
fn out_of_scope_has_40_validation_and_47_test_sentences() {
    let validation = split("out_of_scope_validation");
    let test = split("out_of_scope_test");
    assert_eq!(validation.len(), 40);
    assert_eq!(test.len(), 47, "51 less the 4 moved to moved_from_held_out.tsv");
    for e in validation.iter().chain(&test) {
        assert_eq!(e.label, UNKNOWN, "{:?}", e.text);
    }
}

#[test]
fn no_sentence_appears_twice_across_all_files() {
    let mut seen: HashMap<String, (&str, String)> = HashMap::new();
    for name in SPLITS {
        for e in split(name) {
            let key = normalise(&e.text);
            assert!(!key.is_empty(), "{:?} in {name} normalises to nothing", e.text);
            if let Some((first, text)) = seen.insert(key, (name, e.text.clone())) {
                panic!("{:?} in {name} repeats {text:?} in {first}", e.text);
            }
        }
    }
    assert!(seen.len() >= 6 * 40 + 80);
}

#[test]
fn the_shipped_files_have_no_tabs_in_text_and_no_stray_whitespace() {
    for name in SPLITS {
        for e in split(name) {
            assert_eq!(e.text.trim(), e.text);
            assert!(!e.text.contains('\t') && !e.text.contains('\r'));
        }
    }
}

#[test]
fn an_unknown_split_name_is_an_error_with_a_hint() {
    let e = builtin_split("trian").err().map(|e| e.to_string());
    assert_eq!(e.as_deref(), Some("skills/data/intents: no split `trian` (did you mean `train`?)"));
}

#[test]
fn normalise_lower_cases_strips_punctuation_and_collapses_spaces() {
    assert_eq!(normalise("  What's   the TIME?! "), "whats the time");
    assert_eq!(normalise("um, hi robot"), "um hi robot");
    assert_eq!(normalise("is the 9:15 train delayed"), "is the 9 15 train delayed");
    assert_eq!(normalise("self-service, please…"), "self service please");
    assert_eq!(normalise("Don\u{2019}t forget me"), "dont forget me");
    assert_eq!(normalise("Größe ÉTÉ"), "größe été");
    assert_eq!(normalise("?!"), "");
}

#[test]
fn a_file_from_elsewhere_loses_its_repeats_and_keeps_its_line_numbers() {
    let dir = std::env::temp_dir().join(format!("arbor-intent-extra-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("extra.tsv");
    // the text is the second column: a repeated label is no repeat
    std::fs::write(&path, "label\ttext\ntime\twhat time is it\ntime\tWhat time is it?\ntime\tthe time\n").unwrap();
    let read = read_extra_file(&path).map_err(|e| e.to_string());
    assert_eq!(read, Ok((vec![ex("what time is it", "time"), ex("the time", "time")], 1)));
    std::fs::write(&path, "text\tlabel\nhi\tgreeting\nhi!\tgreeting\nbye\tgodbye\n").unwrap();
    let e = read_extra_file(&path).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains(":4: unknown label `godbye`"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn header_may_name_intent_instead_of_label() {
    let read = read_tsv("text\tintent\nhello\tgreeting\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("hello", "greeting")]));
}

#[test]
fn header_columns_may_come_in_any_order() {
    let read = read_tsv("label\ttext\ngoodbye\tsee you\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("see you", "goodbye")]));
}

#[test]
fn other_columns_are_ignored() {
    let read = read_tsv("id\tintent\tsource\ttext\n1\ttime\tme\twhat time is it\n2\tunknown\tme\tadd sugar\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("what time is it", "time"), ex("add sugar", "unknown")]));
}

#[test]
fn header_names_are_case_insensitive_and_trimmed() {
    let read = read_tsv("Text \t LABEL\nhello\tgreeting\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("hello", "greeting")]));
}

#[test]
fn crlf_line_ends_are_tolerated() {
    let read = read_tsv("text\tlabel\r\nhello\tgreeting\r\nbye\tgoodbye\r\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("hello", "greeting"), ex("bye", "goodbye")]));
}

#[test]
fn a_byte_order_mark_is_tolerated() {
    let read = read_tsv("\u{feff}text\tlabel\nhello\tgreeting\n", "x.tsv");
    assert_eq!(read, Ok(vec![ex("hello", "greeting")]));
}

#[test]
fn blank_lines_and_a_missing_final_newline_are_fine() {
    let read = read_tsv("\ntext\tlabel\n\nhello\tgreeting\n  \nbye\tgoodbye", "x.tsv");
    assert_eq!(read, Ok(vec![ex("hello", "greeting"), ex("bye", "goodbye")]));
}

#[test]
fn a_header_alone_is_an_empty_file() {
    assert_eq!(read_tsv("text\tlabel\n", "x.tsv"), Ok(vec![]));
}

#[test]
fn an_empty_file_has_no_header() {
    assert_eq!(error(""), "x.tsv:1: no header line (the first line names the columns: `text<TAB>label`)");
}

#[test]
fn a_missing_text_column_is_located_at_the_header() {
    assert_eq!(
        error("\nsentence\tlabel\nhello\tgreeting\n"),
        "x.tsv:2: the header has no column `text` (the header is `text<TAB>label` (or `intent` for `label`), \
         columns in any order)"
    );
}

#[test]
fn a_missing_label_column_is_located_at_the_header() {
    assert_eq!(
        error("text\tclass\nhello\tgreeting\n"),
        "x.tsv:1: the header has no column `intent` or `label` (the header is `text<TAB>label` (or `intent` for \
         `label`), columns in any order)"
    );
}

#[test]
fn a_header_without_tabs_names_neither_column() {
    assert_eq!(
        error("text,label\nhello,greeting\n"),
        "x.tsv:1: the header has no columns `text` and `intent` or `label` (the header is `text<TAB>label` (or \
         `intent` for `label`), columns in any order)"
    );
}

#[test]
fn both_intent_and_label_columns_are_ambiguous() {
    assert_eq!(
        error("text\tintent\tlabel\nhello\tgreeting\tgreeting\n"),
        "x.tsv:1: the header names both `intent` and `label` (keep one of them: it is the column of labels)"
    );
}

#[test]
fn a_column_named_twice_is_an_error() {
    assert_eq!(error("text\ttext\tlabel\n"), "x.tsv:1: the header names the column `text` twice");
}

#[test]
fn a_row_with_too_few_fields_is_located() {
    assert_eq!(
        error("text\tlabel\nhello\tgreeting\nhello there greeting\n"),
        "x.tsv:3: 1 field(s), the header names 2 (fields are separated by tabs)"
    );
}

#[test]
fn an_empty_text_is_located() {
    assert_eq!(error("text\tlabel\nhello\tgreeting\n  \tgoodbye\n"), "x.tsv:3: empty text");
}

#[test]
fn an_empty_label_is_located() {
    assert_eq!(error("text\tlabel\nhello\t \n"), "x.tsv:2: empty label");
}

#[test]
fn an_unknown_label_suggests_the_nearest() {
    assert_eq!(error("text\tlabel\nhello\tgreting\n"), "x.tsv:2: unknown label `greting` (did you mean `greeting`?)");
    assert_eq!(
        error("label\ttext\nadd_to_bd\tremember me\n"),
        "x.tsv:2: unknown label `add_to_bd` (did you mean `add_to_db`?)"
    );
}

#[test]
fn a_label_far_from_any_lists_them_all() {
    assert_eq!(
        error("text\tlabel\nwhere is platform 3\tplatform\n"),
        "x.tsv:2: unknown label `platform` (the labels are `greeting`, `goodbye`, `bathroom`, `tour`, `time`, \
         `add_to_db`, `unknown`)"
    );
}

#[test]
fn a_repeated_sentence_is_located_with_its_first_line() {
    assert_eq!(
        error("text\tlabel\nWhat's the time?\ttime\nhello\tgreeting\nwhats the time\ttime\n"),
        "x.tsv:4: the sentence `whats the time` is already on line 2"
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = "text\tlabel\nhello\tgreeting\n\tgoodbye\nbye\tgoodbey\nonly one field\nhello!\tgreeting\n";
    let Err(DataError { origin, problems }) = read_tsv(text, "x.tsv") else {
        panic!("expected an error");
    };
    assert_eq!(origin, "x.tsv");
    assert_eq!(problems.iter().map(|p| p.line).collect::<Vec<_>>(), [3, 4, 5, 6]);
    assert_eq!(
        read_tsv(text, "x.tsv").err().map(|e| e.to_string()).as_deref(),
        Some(
            "x.tsv:3: empty text\n\
             x.tsv:4: unknown label `goodbey` (did you mean `goodbye`?)\n\
             x.tsv:5: 1 field(s), the header names 2 (fields are separated by tabs)\n\
             x.tsv:6: the sentence `hello!` is already on line 2"
        )
    );
}

#[test]
fn line_numbers_count_crlf_lines_and_a_bom() {
    assert_eq!(error("\u{feff}text\tlabel\r\nhello\tgreeting\r\nhi\thi\r\n"), "x.tsv:3: unknown label `hi` (the labels are `greeting`, `goodbye`, `bathroom`, `tour`, `time`, `add_to_db`, `unknown`)");
}

#[test]
fn read_file_reads_a_file_and_names_it_in_errors() {
    let dir = std::env::temp_dir().join(format!("arbor-intent-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.tsv");
    std::fs::write(&good, "text\tintent\nhello\tgreeting\n").unwrap();
    assert_eq!(read_file(&good), Ok(vec![ex("hello", "greeting")]));

    let bad = dir.join("bad.tsv");
    std::fs::write(&bad, "text\tintent\nhello\tgreetings\n").unwrap();
    assert_eq!(
        read_file(&bad).err().map(|e| e.to_string()),
        Some(format!("{}:2: unknown label `greetings` (did you mean `greeting`?)", bad.display()))
    );

    let latin1 = dir.join("latin1.tsv");
    std::fs::write(&latin1, b"text\tintent\nhello\tgreeting\ncaf\xe9\tunknown\n").unwrap();
    assert_eq!(
        read_file(&latin1).err().map(|e| e.to_string()),
        Some(format!("{}:3: not UTF-8 text (save the file as UTF-8)", latin1.display()))
    );

    let missing = dir.join("missing.tsv");
    assert_eq!(
        read_file(&missing).err().map(|e| e.to_string()),
        Some(format!("{}: cannot read the file: no such file or folder", missing.display()))
    );
    assert_eq!(
        read_file(&dir).err().map(|e| e.to_string()),
        Some(format!("{}: cannot read the file: it is a folder", dir.display()))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_shipped_files_read_from_disk_as_they_are_embedded() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/intents");
    for name in SPLITS {
        assert_eq!(read_file(dir.join(format!("{name}.tsv"))), builtin_split(name), "{name}");
    }
}
