//! What the specs let the checker reject before a run: literal arguments out of a port's
//! range, fields a record does not have (in values, expressions and interpolations), and
//! operators whose operands' types cannot agree.

use arbor_lang::catalog::{fixture, nodes, Catalog, Range};
use arbor_lang::{check, sort_diagnostics, CheckOptions, Diagnostic, MemoryLoader, Project};

/// `line:col code message | hints` for every diagnostic of checking `text` as one file.
fn diagnostics(text: &str) -> Vec<String> {
    let loader = MemoryLoader::new([("main.tree", text)]);
    let mut project = Project::new("");
    let id = project.load_entry(&loader, "main.tree").expect("the entry file exists");
    let mut diags: Vec<Diagnostic> = project.diagnostics.clone();
    diags.extend(check(&project, id, fixture(), &CheckOptions::default()));
    sort_diagnostics(&project, &mut diags);
    diags
        .iter()
        .map(|d| {
            let (line, col) = project.sources.line_col(d.file, d.span.start);
            format!("{line}:{col} {} {} | {}", d.code, d.message, d.hints.join("; "))
        })
        .collect()
}

/// Only the diagnostics with `code`.
fn with_code(text: &str, code: &str) -> Vec<String> {
    diagnostics(text).into_iter().filter(|d| d.split(' ').nth(1) == Some(code)).collect()
}

#[test]
fn durations_and_distances_are_never_negative_by_their_type() {
    let wait = nodes::WAIT.input("duration").expect("wait has a duration");
    assert_eq!(wait.range, None, "the rule of the type, not written on the port");
    assert_eq!(wait.range(), Some(Range::NonNegative));
    let navigate = fixture().lookup("navigate").expect("navigate");
    assert_eq!(navigate.input("tolerance").and_then(|p| p.range()), Some(Range::NonNegative));
    assert_eq!(nodes::RETRY.input("attempts").and_then(|p| p.range()), Some(Range::Count));
    assert_eq!(nodes::REPEAT.input("times").and_then(|p| p.range()), Some(Range::Count));
    assert_eq!(nodes::RATE.input("hz").and_then(|p| p.range()), Some(Range::Positive));
    let detect = fixture().lookup("detect_face").expect("detect_face");
    assert_eq!(detect.input("min_confidence").and_then(|p| p.range()), Some(Range::Fraction));
    let enrol = fixture().lookup("enrol").expect("enrol");
    assert_eq!(enrol.input("frames").and_then(|p| p.range()), Some(Range::AtLeastOne));
    assert_eq!(enrol.input("countdown").and_then(|p| p.range()), Some(Range::NonNegative));
    // negative thresholds count from the end: no range fits every number of children
    assert_eq!(nodes::PARALLEL.input("success").and_then(|p| p.range()), None);
    assert_eq!(nodes::PARALLEL.input("failure").and_then(|p| p.range()), None);
}

#[test]
fn every_default_is_in_its_range() {
    for spec in fixture().specs() {
        for port in spec.inputs {
            let (Some(default), Some(range)) = (port.default, port.range()) else { continue };
            let number: f64 = default
                .trim_end_matches(|c: char| c.is_ascii_alphabetic())
                .parse()
                .unwrap_or_else(|_| panic!("{}.{}: default `{default}` is not a number", spec.name, port.name));
            assert!(
                range.contains(number),
                "{}.{}: default {default} is not {}",
                spec.name,
                port.name,
                range.describe()
            );
        }
    }
}

#[test]
fn literals_out_of_range_are_rejected_with_the_range() {
    let text = "tree main {\n  wait(-5s)\n  repeat(-3) { succeed }\n  retry(0) { succeed }\n  rate(0.0) { succeed }\n  \
                detect_face(min_confidence: 1.5)\n  enrol(name: \"Ada\", frames: 0, countdown: -1)\n  navigate(to: \"cafe\", tolerance: -10cm)\n}\n";
    assert_eq!(
        with_code(text, "out-of-range"),
        [
            "2:8 out-of-range argument `duration` of `wait` is -5s, out of range | `duration` takes 0 or more",
            "3:10 out-of-range argument `times` of `repeat` is -3, out of range | `times` takes 1 or more, or -1 (no limit)",
            "4:9 out-of-range argument `attempts` of `retry` is 0, out of range | `attempts` takes 1 or more, or -1 (no limit)",
            "5:8 out-of-range argument `hz` of `rate` is 0, out of range | `hz` takes more than 0",
            "6:31 out-of-range argument `min_confidence` of `detect_face` is 1.5, out of range | `min_confidence` takes 0 to 1",
            "7:30 out-of-range argument `frames` of `enrol` is 0, out of range | `frames` takes 1 or more",
            "7:44 out-of-range argument `countdown` of `enrol` is -1, out of range | `countdown` takes 0 or more",
            "8:35 out-of-range argument `tolerance` of `navigate` is -10cm, out of range | `tolerance` takes 0 or more",
        ]
    );
}

#[test]
fn values_in_range_and_computed_values_pass() {
    let text = "tree main(n: int = 0, d: duration = -1s) {\n  wait(0s)\n  repeat(-1) { succeed }\n  retry(1) { succeed }\n  \
                repeat { succeed }\n  retry(n) { succeed }\n  wait(d)\n  wait((0 - 2.0))\n  detect_face(min_confidence: 0)\n  \
                enrol(name: \"Ada\", frames: 1, countdown: 0)\n  parallel(success: -2, failure: 0) { succeed succeed }\n  \
                inner(times: -3)\n}\ntree inner(times: int) { repeat(2) { succeed } }\n";
    assert_eq!(diagnostics(text), Vec::<String>::new());
}

#[test]
fn a_wrong_type_is_reported_once_not_also_as_out_of_range() {
    assert_eq!(
        diagnostics("tree main { wait(-5) }"),
        ["1:18 type-mismatch argument `duration` of `wait` expects a duration, found an int | write a duration with its unit, e.g. `500ms`, `2s` or `1.5min`"]
    );
}

#[test]
fn unknown_fields_are_found_in_values_expressions_and_interpolations() {
    let text = "tree main {\n  wait_for_person() -> visitor\n  say(text: \"Hello {visitor.nam}\")\n  \
                check visitor.nam == \"\"\n  do { let n = visitor.nam; }\n  if visitor.nam == \"x\" { succeed }\n  \
                say(text: visitor.nam)\n  check visitor.name.len() > 0 && visitor[\"nam\"] == ()\n  \
                check \"visitor.nam\" == \"\" // visitor.nam\n}\n";
    assert_eq!(
        with_code(text, "unknown-field"),
        [
            "3:29 unknown-field `visitor` (a person) has no field `nam` | did you mean `name`?",
            "4:17 unknown-field `visitor` (a person) has no field `nam` | did you mean `name`?",
            "5:24 unknown-field `visitor` (a person) has no field `nam` | did you mean `name`?",
            "6:14 unknown-field `visitor` (a person) has no field `nam` | did you mean `name`?",
            "7:21 unknown-field `visitor` (a person) has no field `nam` | did you mean `name`?",
        ]
    );
}

#[test]
fn a_local_of_a_script_is_not_the_record_it_shadows() {
    let text = "tree main {\n  detect_face() -> face\n  do { let face = #{ nme: 1 }; let n = face.nme; n > \"x\" }\n  check face.known\n}\n";
    assert_eq!(diagnostics(text), Vec::<String>::new());
}

#[test]
fn operands_whose_types_cannot_agree_are_rejected() {
    let text = "tree main(limit: int = 3, label: string = \"x\") {\n  wait_for_person() -> visitor\n  \
                check visitor.distance > \"far\"\n  detect_face() -> face\n  check face.known == 3\n  \
                listen() -> u\n  classify_intent(text: u.text) -> intent\n  check intent.label > 0.5\n  \
                check limit != label\n  check face.confidence - \"x\" > 0\n  check face.confidence && face.known\n  \
                check !face.name\n  say(text: \"{face.known == 1}\")\n}\n";
    assert_eq!(
        with_code(text, "type-mismatch"),
        [
            "3:26 type-mismatch `>` compares a distance with a string | `visitor.distance` is a distance and `\"far\"` is a string",
            "5:20 type-mismatch `==` compares a bool with an int | `face.known` is a bool and `3` is an int",
            "8:22 type-mismatch `>` compares a string with a float | `intent.label` is a string and `0.5` is a float",
            "9:15 type-mismatch `!=` compares an int with a string | `limit` is an int and `label` is a string",
            "10:25 type-mismatch `-` cannot take a float and a string | `face.confidence` is a float and `\"x\"` is a string",
            "11:9 type-mismatch `&&` takes bools, found a float | `face.confidence` is a float: compare it to get a bool, e.g. `face.confidence == …`",
            "12:10 type-mismatch `!` takes bools, found a string | `face.name` is a string: compare it to get a bool, e.g. `face.name == …`",
            "13:26 type-mismatch `==` compares a bool with an int | `face.known` is a bool and `1` is an int",
        ]
    );
}

#[test]
fn operands_of_unknown_or_agreeing_types_pass() {
    let text = "tree main(n, limit: int = 3) {\n  detect_face() -> face\n  wait_for_person() -> visitor\n  \
                check face.confidence > 0.5 && face.known\n  check visitor.distance < 2 || n == \"x\"\n  \
                check global.count > \"x\"\n  check \"Hello \" + face.name + limit != \"\"\n  \
                check face.person == \"Ada\"\n  check face.name.len() > 2\n  check limit * 2.5 >= face.distance\n  \
                check !face.known\n  do { let x = \"a\"; x > 3; }\n}\n";
    assert_eq!(diagnostics(text), Vec::<String>::new());
}

#[test]
fn a_name_bound_with_two_types_is_not_known_for_sure() {
    let text = "tree main {\n  fallback {\n    detect_face() -> x\n    listen() -> x\n  }\n  check x.text == 3\n}\n";
    assert_eq!(with_code(text, "type-mismatch"), Vec::<String>::new());
}
