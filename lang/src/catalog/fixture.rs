//! Skills for `lang`'s own tests and program generators: the checker is tested against a
//! catalogue it is given, as `arbor check` gives it the registered skills of the `skills`
//! crate. These are test doubles shaped like robot skills (and like some that are only
//! designed), frozen here so that `lang` depends on no skill; they are not the reference —
//! each real skill declares itself beside its code.

use super::{Field, NodeSpec, PortSpec, PortType, Range};

pub const SKILLS: &[&NodeSpec] = &[
    // motion
    &NAVIGATE,
    &APPROACH,
    &FOLLOW,
    &TURN_TO,
    &STOP,
    &GO_HOME,
    &COMFORT_DISTANCE,
    &WAIT_FOR_PERSON,
    &GUIDE,
    // faces
    &DETECT_FACE,
    &IDENTIFY_FACE,
    &ENROL,
    // dialogue
    &LISTEN,
    &SAY,
    &ASK,
    &CLASSIFY_INTENT,
    // intention
    &PREDICT_INTENTION,
    &ESTIMATE_GOAL,
    &DETECT_MOOD,
    &RESHAPE_INTENTION,
    // contact
    &ANTICIPATE_CONTACT,
    &DETECT_PERTURBATION,
    &RETRACT_ARM,
];

pub const PERSON_FIELDS: &[Field] = &[
    ("id", PortType::String, "-"),
    ("name", PortType::String, "-"),
    ("known", PortType::Bool, "-"),
    ("similarity", PortType::Float, "-"),
    ("identified_at", PortType::Float, "-"),
    ("distance", PortType::Distance, "-"),
    ("bearing", PortType::Angle, "-"),
    ("position", PortType::List, "-"),
    ("heading", PortType::Angle, "-"),
    ("velocity", PortType::List, "-"),
];

pub const FACE_FIELDS: &[Field] = &[
    ("present", PortType::Bool, "-"),
    ("known", PortType::Bool, "-"),
    ("name", PortType::String, "-"),
    ("confidence", PortType::Float, "-"),
    ("distance", PortType::Distance, "-"),
    ("bearing", PortType::Angle, "-"),
    ("person", PortType::Person, "-"),
];

pub const IDENTITY_FIELDS: &[Field] =
    &[("known", PortType::Bool, "-"), ("name", PortType::String, "-"), ("similarity", PortType::Float, "-")];

pub const UTTERANCE_FIELDS: &[Field] = &[("text", PortType::String, "-"), ("speaker", PortType::Person, "-")];

pub const INTENT_FIELDS: &[Field] = &[
    (
        "label",
        PortType::String,
        "greeting, goodbye, bathroom, tour, time, add_to_db, or unknown below the confidence threshold",
    ),
    ("confidence", PortType::Float, "-"),
];

pub const INTENTION_FIELDS: &[Field] = &[
    (
        "label",
        PortType::String,
        "crossing_left, crossing_right, meeting, leaving, avoiding_left, avoiding_right, towards_left, towards_right or standing",
    ),
    ("confidence", PortType::Float, "-"),
    ("person", PortType::Person, "-"),
];

pub const GOAL_FIELDS: &[Field] =
    &[("place", PortType::String, "-"), ("probability", PortType::Float, "-"), ("person", PortType::Person, "-")];

pub const MOOD_FIELDS: &[Field] =
    &[("label", PortType::String, "-"), ("confidence", PortType::Float, "-"), ("person", PortType::Person, "-")];

pub const RISK_FIELDS: &[Field] = &[
    ("max", PortType::Float, "-"),
    ("at", PortType::Duration, "-"),
    ("part", PortType::String, "-"),
    ("steps", PortType::List, "-"),
];

pub const PERTURBATION_FIELDS: &[Field] = &[
    ("detected", PortType::Bool, "-"),
    ("score", PortType::Float, "-"),
    ("uncertainty", PortType::Float, "-"),
    ("torque", PortType::Float, "-"),
];

// ---------------------------------------------------------------------------------------
// Motion
// ---------------------------------------------------------------------------------------

pub const NAVIGATE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("to", PortType::Place, "-"),
        PortSpec::optional("tolerance", PortType::Distance, "0.25m", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"navigate(to: "cafe", tolerance: 0.5m)"#,
    ..NodeSpec::skill("navigate")
};

pub const APPROACH: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "-"),
        PortSpec::optional("distance", PortType::Distance, "0m", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"approach(person: "Alice", distance: 1.2m)"#,
    ..NodeSpec::skill("approach")
};

pub const FOLLOW: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "-"),
        PortSpec::optional("distance", PortType::Distance, "1.0m", "-"),
        PortSpec::optional("lost_after", PortType::Duration, "3s", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"timeout(30s) { follow(person: "Alice", distance: 1.5m) }"#,
    ..NodeSpec::skill("follow")
};

pub const TURN_TO: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("target", PortType::Any, "-"),
        PortSpec::optional("tolerance", PortType::Angle, "5deg", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"turn_to(target: "entrance")"#,
    ..NodeSpec::skill("turn_to")
};

pub const STOP: NodeSpec =
    NodeSpec { description: "A test double of a robot skill.", example: "stop()", ..NodeSpec::skill("stop") };

pub const GO_HOME: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("tolerance", PortType::Distance, "0.1m", "-")],
    description: "A test double of a robot skill.",
    example: "go_home()",
    ..NodeSpec::skill("go_home")
};

pub const COMFORT_DISTANCE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("person", PortType::Person, r#""""#, "-"),
        PortSpec::optional("angle", PortType::Angle, "0deg", "-"),
    ],
    output: Some(PortType::Distance),
    description: "A test double of a robot skill.",
    example: r#"comfort_distance(person: "Alice", angle: 30deg) -> comfort"#,
    ..NodeSpec::skill("comfort_distance")
};

pub const WAIT_FOR_PERSON: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "30s", "-"),
        PortSpec::optional("within", PortType::Distance, "2.0m", "-"),
    ],
    output: Some(PortType::Person),
    output_fields: PERSON_FIELDS,
    description: "A test double of a robot skill.",
    example: "wait_for_person(timeout: 30s) -> visitor",
    ..NodeSpec::skill("wait_for_person")
};

pub const GUIDE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("to", PortType::Place, "-"),
        PortSpec::required("who", PortType::Person, "-"),
        PortSpec::optional("max_gap", PortType::Distance, "2.0m", "-"),
        PortSpec::optional("lost_after", PortType::Duration, "20s", "-"),
        PortSpec::optional("tolerance", PortType::Distance, "0.5m", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"guide(to: "toilets", who: "Alice")"#,
    ..NodeSpec::skill("guide")
};

// ---------------------------------------------------------------------------------------
// Faces
// ---------------------------------------------------------------------------------------

pub const DETECT_FACE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("min_confidence", PortType::Float, "0.5", "-").within(Range::Fraction),
        PortSpec::optional("max_distance", PortType::Distance, "5.0m", "-"),
    ],
    output: Some(PortType::Record("face")),
    output_fields: FACE_FIELDS,
    description: "A test double of a robot skill.",
    example: "detect_face() -> face",
    ..NodeSpec::skill("detect_face")
};

pub const IDENTIFY_FACE: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("face", PortType::Record("face"), "-")],
    output: Some(PortType::Record("identity")),
    output_fields: IDENTITY_FIELDS,
    description: "A test double of a robot skill.",
    example: "sequence { detect_face() -> face  identify_face(face: face) -> identity }",
    ..NodeSpec::skill("identify_face")
};

pub const ENROL: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("name", PortType::String, "-"),
        PortSpec::optional("frames", PortType::Int, "5", "-").within(Range::AtLeastOne),
        PortSpec::optional("countdown", PortType::Int, "3", "-").within(Range::NonNegative),
    ],
    description: "A test double of a robot skill.",
    example: r#"enrol(name: "Alice")"#,
    ..NodeSpec::skill("enrol")
};

// ---------------------------------------------------------------------------------------
// Dialogue
// ---------------------------------------------------------------------------------------

pub const LISTEN: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "10s", "-"),
        PortSpec::optional("from", PortType::Person, r#""""#, "-"),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "A test double of a robot skill.",
    example: "listen(timeout: 5s) -> utterance",
    ..NodeSpec::skill("listen")
};

pub const SAY: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("text", PortType::String, "-"),
        PortSpec::optional("blocking", PortType::Bool, "true", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"say(text: "Hello! How can I help?")"#,
    ..NodeSpec::skill("say")
};

pub const ASK: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("question", PortType::String, "-"),
        PortSpec::optional("timeout", PortType::Duration, "10s", "-"),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "A test double of a robot skill.",
    example: r#"ask(question: "What is your name?", timeout: 10s) -> answer"#,
    ..NodeSpec::skill("ask")
};

pub const CLASSIFY_INTENT: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("text", PortType::String, "-")],
    output: Some(PortType::Record("intent")),
    output_fields: INTENT_FIELDS,
    description: "A test double of a robot skill.",
    example: r#"classify_intent(text: "where are the toilets?") -> intent"#,
    ..NodeSpec::skill("classify_intent")
};

// ---------------------------------------------------------------------------------------
// Intention
// ---------------------------------------------------------------------------------------

pub const PREDICT_INTENTION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("person", PortType::Person, r#""""#, "-")],
    output: Some(PortType::Record("intention")),
    output_fields: INTENTION_FIELDS,
    description: "A test double of a robot skill.",
    example: "predict_intention() -> intention",
    ..NodeSpec::skill("predict_intention")
};

pub const ESTIMATE_GOAL: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("person", PortType::Person, r#""""#, "-"),
        PortSpec::optional("goals", PortType::List, "[]", "-"),
    ],
    output: Some(PortType::Record("goal")),
    output_fields: GOAL_FIELDS,
    description: "A test double of a robot skill.",
    example: r#"estimate_goal(goals: ["coffee table", "bookshelf"]) -> goal"#,
    ..NodeSpec::skill("estimate_goal")
};

pub const DETECT_MOOD: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("person", PortType::Person, r#""""#, "-")],
    output: Some(PortType::Record("mood")),
    output_fields: MOOD_FIELDS,
    description: "A test double of a robot skill.",
    example: "detect_mood() -> mood",
    ..NodeSpec::skill("detect_mood")
};

pub const RESHAPE_INTENTION: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("toward", PortType::Place, "-"),
        PortSpec::optional("person", PortType::Person, r#""""#, "-"),
        PortSpec::optional("timeout", PortType::Duration, "30s", "-"),
    ],
    description: "A test double of a robot skill.",
    example: r#"reshape_intention(toward: "ticket office")"#,
    ..NodeSpec::skill("reshape_intention")
};

// ---------------------------------------------------------------------------------------
// Contact
// ---------------------------------------------------------------------------------------

pub const ANTICIPATE_CONTACT: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("horizon", PortType::Duration, "2s", "-")],
    output: Some(PortType::Record("risk")),
    output_fields: RISK_FIELDS,
    description: "A test double of a robot skill.",
    example: "anticipate_contact(horizon: 2s) -> risk",
    ..NodeSpec::skill("anticipate_contact")
};

pub const DETECT_PERTURBATION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("samples", PortType::Int, "20", "-")],
    output: Some(PortType::Record("perturbation")),
    output_fields: PERTURBATION_FIELDS,
    description: "A test double of a robot skill.",
    example: "detect_perturbation() -> perturbation",
    ..NodeSpec::skill("detect_perturbation")
};

pub const RETRACT_ARM: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("to", PortType::Angle, "0deg", "-")],
    description: "A test double of a robot skill.",
    example: "retract_arm()",
    ..NodeSpec::skill("retract_arm")
};
