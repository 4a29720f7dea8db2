//! Skills for `lang`'s own tests and program generators: the checker is tested against a
//! catalogue it is given, as `arbor check` gives it the registered skills of the `skills`
//! crate. These are test doubles shaped like robot skills (and like some that are only
//! designed), frozen here so that `lang` depends on no skill; they are not the reference —
//! each real skill declares itself beside its code.

use super::{Field, NodeSpec, PortSpec, PortType, Range};

/// Every fixture skill, by area.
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

/// The fields of a person record ([`PortType::Person`]), as `wait_for_person` binds it and
/// as `face.person` holds it.
pub const PERSON_FIELDS: &[Field] = &[
    ("id", PortType::String, "the people tracker's id, stable while the track lives, e.g. \"track_3\""),
    ("name", PortType::String, "the name face recognition gave this track, else \"\""),
    ("known", PortType::Bool, "true once detect_face, identify_face or enrol has recognised the track's face"),
    ("similarity", PortType::Float, "the recognition's cosine similarity, 0 until known"),
    ("identified_at", PortType::Float, "when the face was recognised, seconds on the robot's clock; () until known"),
    ("distance", PortType::Distance, "distance from the robot"),
    ("bearing", PortType::Angle, "direction from the robot's heading; positive = to its left"),
    ("position", PortType::List, "`[x, y]` in the world frame, metres"),
    ("heading", PortType::Angle, "the direction the person's body faces, world frame, as estimated"),
    ("velocity", PortType::List, "`[vx, vy]` in m/s, world frame, as the tracker estimates it"),
];

/// The fields of a face record, bound by `detect_face() -> face`.
pub const FACE_FIELDS: &[Field] = &[
    ("present", PortType::Bool, "true when a face was detected (always true on SUCCESS)"),
    ("known", PortType::Bool, "true when the face matches someone in the face database"),
    ("name", PortType::String, "the matched name, or \"\" when the face is unknown"),
    ("confidence", PortType::Float, "detection confidence, 0 to 1; falls with distance and angle"),
    ("distance", PortType::Distance, "distance from the camera to the face"),
    ("bearing", PortType::Angle, "direction from the robot's heading; positive = to its left"),
    ("person", PortType::Person, "the person the face belongs to"),
];

/// The fields of an identity record, bound by `identify_face(…) -> identity`.
pub const IDENTITY_FIELDS: &[Field] = &[
    ("known", PortType::Bool, "true when the best match is above the unknown threshold"),
    ("name", PortType::String, "the best match's name, or \"\" when unknown"),
    ("similarity", PortType::Float, "cosine similarity to the best match, -1 to 1"),
];

/// The fields of an utterance record, bound by `listen` and `ask`.
pub const UTTERANCE_FIELDS: &[Field] =
    &[("text", PortType::String, "what was said"), ("speaker", PortType::Person, "who said it")];

/// The fields of an intent record, bound by `classify_intent(…) -> intent`.
pub const INTENT_FIELDS: &[Field] = &[
    (
        "label",
        PortType::String,
        "greeting, goodbye, bathroom, tour, time, add_to_db, or unknown below the confidence threshold",
    ),
    ("confidence", PortType::Float, "the classifier's probability for the label, 0 to 1"),
];

/// The fields of an intention record, bound by `predict_intention() -> intention`.
pub const INTENTION_FIELDS: &[Field] = &[
    (
        "label",
        PortType::String,
        "crossing_left, crossing_right, meeting, leaving, avoiding_left, avoiding_right, towards_left, towards_right or standing",
    ),
    ("confidence", PortType::Float, "the model's probability for the label, 0 to 1"),
    ("person", PortType::Person, "whose intention it is"),
];

/// The fields of a goal record, bound by `estimate_goal() -> goal`.
pub const GOAL_FIELDS: &[Field] = &[
    ("place", PortType::String, "the most likely goal, a named place"),
    ("probability", PortType::Float, "its posterior probability, 0 to 1"),
    ("person", PortType::Person, "whose goal it is"),
];

/// The fields of a mood record, bound by `detect_mood() -> mood`.
pub const MOOD_FIELDS: &[Field] = &[
    ("label", PortType::String, "confident or suspicious"),
    ("confidence", PortType::Float, "probability of the label, 0 to 1"),
    ("person", PortType::Person, "whose mood it is"),
];

/// The fields of a contact-risk record, bound by `anticipate_contact() -> risk`.
pub const RISK_FIELDS: &[Field] = &[
    ("max", PortType::Float, "the highest probability of contact over the horizon, 0 to 1"),
    ("at", PortType::Duration, "how far ahead that highest probability lies"),
    ("part", PortType::String, "where contact is most likely: arm or body"),
    ("steps", PortType::List, "p(contact) for each control step of the horizon, in order"),
];

/// The fields of a perturbation record, bound by `detect_perturbation() -> perturbation`.
pub const PERTURBATION_FIELDS: &[Field] = &[
    ("detected", PortType::Bool, "true when the arm moves unlike the model predicts"),
    ("score", PortType::Float, "prediction error of the joint state, in units of the model's uncertainty"),
    ("uncertainty", PortType::Float, "spread of the MC-dropout predictions"),
    ("torque", PortType::Float, "measured joint torque, N·m"),
];

// ---------------------------------------------------------------------------------------
// Motion
// ---------------------------------------------------------------------------------------

/// Drives to a place among people (Nav2 `NavigateToPose`).
pub const NAVIGATE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required(
            "to",
            PortType::Place,
            "where to go: a named place, a point [x, y] or a pose {x, y, heading}",
        ),
        PortSpec::optional(
            "tolerance",
            PortType::Distance,
            "0.25m",
            "how close to the goal counts as arrived",
        ),
    ],
    description: "Drives to a place among people: A* on a costmap with social costs, then a dynamic-window local planner; replans when the path is blocked or the goal moves, and recovers when stuck (rotate, back up, wait).",
    example: r#"navigate(to: "cafe", tolerance: 0.5m)"#,
    ..NodeSpec::skill("navigate")
};

/// Drives up to a person and stops at a comfortable distance, facing them.
pub const APPROACH: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "whom to approach: a person record or a name"),
        PortSpec::optional(
            "distance",
            PortType::Distance,
            "0m",
            "where to stop; 0m = the person's comfortable distance (see comfort_distance)",
        ),
    ],
    description: "Drives up to a person, following them if they move, and stops at a comfortable distance facing them; by default Hall's personal-zone edge (1.2 m) adjusted by the approach angle.",
    example: r#"approach(person: "Alice", distance: 1.2m)"#,
    ..NodeSpec::skill("approach")
};

/// Follows a person at a distance until halted or until they are lost.
pub const FOLLOW: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("person", PortType::Person, "whom to follow: a person record or a name"),
        PortSpec::optional("distance", PortType::Distance, "1.0m", "how far behind to keep"),
        PortSpec::optional(
            "lost_after",
            PortType::Duration,
            "3s",
            "how long the person may be out of view before giving up",
        ),
    ],
    description: "Follows a person, keeping `distance` behind them; it never succeeds on its own (put it under timeout or a parallel).",
    example: r#"timeout(30s) { follow(person: "Alice", distance: 1.5m) }"#,
    ..NodeSpec::skill("follow")
};

/// Turns on the spot to face a person, a place or a heading.
pub const TURN_TO: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required(
            "target",
            PortType::Any,
            "what to face: a person record, a name (people first, then places), a point [x, y], a pose, or a heading angle in the world frame",
        ),
        PortSpec::optional("tolerance", PortType::Angle, "5deg", "how close counts as facing it"),
    ],
    description: "Turns on the spot to face a person, a place or a heading.",
    example: r#"turn_to(target: "entrance")"#,
    ..NodeSpec::skill("turn_to")
};

/// Brakes to a standstill.
pub const STOP: NodeSpec = NodeSpec {
    description: "Brakes to a standstill within the robot's acceleration limits.",
    example: "stop()",
    ..NodeSpec::skill("stop")
};

/// Drives back to the place named `home` (the robot's dock).
pub const GO_HOME: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "tolerance",
        PortType::Distance,
        "0.1m",
        "how close to home counts as arrived",
    )],
    description: "Drives back to the place named `home`, the robot's dock, and faces its heading; navigate(to: \"home\") with a tighter tolerance.\n\
        - RUNNING while driving\n\
        - SUCCESS at home\n\
        - FAILURE when the world has no `home` or it cannot be reached\n\
        - halted: the robot stops",
    example: "go_home()",
    ..NodeSpec::skill("go_home")
};

/// Estimates the distance at which a person is comfortable with the robot.
pub const COMFORT_DISTANCE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("person", PortType::Person, r#""""#, "whose comfort; \"\" = the nearest person in view"),
        PortSpec::optional(
            "angle",
            PortType::Angle,
            "0deg",
            "the approach direction relative to where the person faces; 0deg = from the front",
        ),
    ],
    output: Some(PortType::Distance),
    description: "Estimates how close the robot may come to a person: Hall's personal-zone edge (1.2 m) from the front, less from the side, 0.8 m from behind (a learned, per-person distance is planned, not built).",
    example: r#"comfort_distance(person: "Alice", angle: 30deg) -> comfort"#,
    ..NodeSpec::skill("comfort_distance")
};

/// Waits until a person comes up to the robot.
pub const WAIT_FOR_PERSON: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "30s", "how long to wait"),
        PortSpec::optional("within", PortType::Distance, "2.0m", "how close the person must come"),
    ],
    output: Some(PortType::Person),
    output_fields: PERSON_FIELDS,
    description: "Waits until a person comes within `within` of the robot, and binds them.",
    example: "wait_for_person(timeout: 30s) -> visitor",
    ..NodeSpec::skill("wait_for_person")
};

/// Leads a person to a place, waiting for them when they fall behind.
pub const GUIDE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("to", PortType::Place, "where to lead them: a named place, a point or a pose"),
        PortSpec::required("who", PortType::Person, "whom to lead: a person or face record, or a name"),
        PortSpec::optional(
            "max_gap",
            PortType::Distance,
            "2.0m",
            "how far behind the person may fall before the robot waits for them",
        ),
        PortSpec::optional(
            "lost_after",
            PortType::Duration,
            "20s",
            "how long the person may be out of view before giving up",
        ),
        PortSpec::optional("tolerance", PortType::Distance, "0.5m", "how close to the goal counts as arrived"),
    ],
    description: "Leads a person to a place: navigates there at walking pace, looks back, and waits when they fall more than `max_gap` behind.",
    example: r#"guide(to: "toilets", who: "Alice")"#,
    ..NodeSpec::skill("guide")
};

// ---------------------------------------------------------------------------------------
// Faces
// ---------------------------------------------------------------------------------------

/// Detects the most prominent face in the camera and identifies it.
pub const DETECT_FACE: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional(
            "min_confidence",
            PortType::Float,
            "0.5",
            "detections below this confidence are ignored",
        )
        .within(Range::Fraction),
        PortSpec::optional(
            "max_distance",
            PortType::Distance,
            "5.0m",
            "faces farther away are ignored (the short-range detector reaches 2 m, the full-range one 5 m)",
        ),
    ],
    output: Some(PortType::Record("face")),
    output_fields: FACE_FIELDS,
    description: "Looks for faces in the current camera frame and binds the most confident one (the nearest on a tie), identified against the face database.",
    example: "detect_face() -> face",
    ..NodeSpec::skill("detect_face")
};

/// Identifies a detected face against the face database.
pub const IDENTIFY_FACE: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required("face", PortType::Record("face"), "a face from detect_face")],
    output: Some(PortType::Record("identity")),
    output_fields: IDENTITY_FIELDS,
    description: "Identifies a face by the cosine similarity of its embedding to those in the face database, with an 'unknown' threshold calibrated on simulated data.",
    example: "sequence { detect_face() -> face  identify_face(face: face) -> identity }",
    ..NodeSpec::skill("identify_face")
};

/// Remembers the face in front of the robot under a name.
pub const ENROL: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("name", PortType::String, "the name to store the face under"),
        PortSpec::optional("frames", PortType::Int, "5", "how many frames to capture and average")
            .within(Range::AtLeastOne),
        PortSpec::optional(
            "countdown",
            PortType::Int,
            "3",
            "count down aloud from this number before capturing; 0 = no countdown",
        )
        .within(Range::NonNegative),
    ],
    description: "Remembers the face in front of the robot: counts down aloud, captures `frames` frames, averages their embeddings and writes the face database atomically.",
    example: r#"enrol(name: "Alice")"#,
    ..NodeSpec::skill("enrol")
};

// ---------------------------------------------------------------------------------------
// Dialogue
// ---------------------------------------------------------------------------------------

/// Listens for someone to speak.
pub const LISTEN: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional("timeout", PortType::Duration, "10s", "how long to listen"),
        PortSpec::optional(
            "from",
            PortType::Person,
            r#""""#,
            "only listen to this person; \"\" = anyone within earshot",
        ),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "Listens for someone to speak: a person within earshot in the simulator, or the user's typed line with `arbor run --interactive`.",
    example: "listen(timeout: 5s) -> utterance",
    ..NodeSpec::skill("listen")
};

/// Says something.
pub const SAY: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("text", PortType::String, "what to say; `{expr}` interpolation is allowed"),
        PortSpec::optional(
            "blocking",
            PortType::Bool,
            "true",
            "wait until the sentence has been spoken; false = SUCCESS at once",
        ),
    ],
    description: "Says `text`: to the trace as a `say` line, and to stdout as `robot: …`.",
    example: r#"say(text: "Hello! How can I help?")"#,
    ..NodeSpec::skill("say")
};

/// Asks a question and waits for the answer.
pub const ASK: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("question", PortType::String, "what to ask"),
        PortSpec::optional("timeout", PortType::Duration, "10s", "how long to wait for an answer once asked"),
    ],
    output: Some(PortType::Record("utterance")),
    output_fields: UTTERANCE_FIELDS,
    description: "Asks a question, then listens for the answer of the person it talks to.",
    example: r#"ask(question: "What is your name?", timeout: 10s) -> answer"#,
    ..NodeSpec::skill("ask")
};

/// Recognises the intent of a sentence.
pub const CLASSIFY_INTENT: NodeSpec = NodeSpec {
    inputs: &[PortSpec::required(
        "text",
        PortType::String,
        "the sentence, e.g. an utterance's text",
    )],
    output: Some(PortType::Record("intent")),
    output_fields: INTENT_FIELDS,
    description: "Recognises what a sentence asks for: greeting, goodbye, bathroom, tour, time or add_to_db, and unknown below a confidence threshold; the sentence-encoder backend when installed, else the built-in one.",
    example: r#"classify_intent(text: "where are the toilets?") -> intent"#,
    ..NodeSpec::skill("classify_intent")
};

// ---------------------------------------------------------------------------------------
// Intention
// ---------------------------------------------------------------------------------------

/// Predicts what a person is about to do from their body keypoints.
pub const PREDICT_INTENTION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "person",
        PortType::Person,
        r#""""#,
        "whose intention; \"\" = the nearest person in view",
    )],
    output: Some(PortType::Record("intention")),
    output_fields: INTENTION_FIELDS,
    description: "Predicts a person's interaction intention from their last 32 frames of 18 body keypoints with an LSTM: one of nine, from crossing to meeting the robot.",
    example: "predict_intention() -> intention",
    ..NodeSpec::skill("predict_intention")
};

/// Estimates where a person is heading.
pub const ESTIMATE_GOAL: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::optional(
            "person",
            PortType::Person,
            r#""""#,
            "whose goal; \"\" = the nearest person in view",
        ),
        PortSpec::optional(
            "goals",
            PortType::List,
            "[]",
            "the candidate places by name; [] = every named place of the world",
        ),
    ],
    output: Some(PortType::Record("goal")),
    output_fields: GOAL_FIELDS,
    description: "Estimates which place a person is heading for from their trajectory: an HMM over the candidate goals, decoded with Viterbi.",
    example: r#"estimate_goal(goals: ["coffee table", "bookshelf"]) -> goal"#,
    ..NodeSpec::skill("estimate_goal")
};

/// Reads a person's mood from their body language.
pub const DETECT_MOOD: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "person",
        PortType::Person,
        r#""""#,
        "whose mood; \"\" = the nearest person in view",
    )],
    output: Some(PortType::Record("mood")),
    output_fields: MOOD_FIELDS,
    description: "Reads a person's mood towards the robot from proxemic body cues (distance, orientation, approach speed): confident or suspicious.",
    example: "detect_mood() -> mood",
    ..NodeSpec::skill("detect_mood")
};

/// Moves so that a person changes course towards a place.
pub const RESHAPE_INTENTION: NodeSpec = NodeSpec {
    inputs: &[
        PortSpec::required("toward", PortType::Place, "where the person should end up heading"),
        PortSpec::optional(
            "person",
            PortType::Person,
            r#""""#,
            "whom to steer; \"\" = the nearest person in view",
        ),
        PortSpec::optional("timeout", PortType::Duration, "30s", "how long to try"),
    ],
    description: "Moves the robot through transient waypoints (an elastic net between the person's path and `toward`) so that the person changes course towards `toward`.",
    example: r#"reshape_intention(toward: "ticket office")"#,
    ..NodeSpec::skill("reshape_intention")
};

// ---------------------------------------------------------------------------------------
// Contact
// ---------------------------------------------------------------------------------------

/// Forecasts the probability of contact over the next moments.
pub const ANTICIPATE_CONTACT: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "horizon",
        PortType::Duration,
        "2s",
        "how far ahead to forecast",
    )],
    output: Some(PortType::Record("risk")),
    output_fields: RISK_FIELDS,
    description: "Forecasts the probability of contact with the robot for each control step up to `horizon`, with a recurrent model over egocentric depth grids and the robot's state and actions.",
    example: "anticipate_contact(horizon: 2s) -> risk",
    ..NodeSpec::skill("anticipate_contact")
};

/// Tells whether something is pushing the arm.
pub const DETECT_PERTURBATION: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional(
        "samples",
        PortType::Int,
        "20",
        "how many MC-dropout samples to draw",
    )],
    output: Some(PortType::Record("perturbation")),
    output_fields: PERTURBATION_FIELDS,
    description: "Tells whether something external is acting on the arm: compares the measured joint state with a dynamics model's prediction, and flags errors beyond its MC-dropout uncertainty.",
    example: "detect_perturbation() -> perturbation",
    ..NodeSpec::skill("detect_perturbation")
};

/// Pulls the arm back to a safe pose.
pub const RETRACT_ARM: NodeSpec = NodeSpec {
    inputs: &[PortSpec::optional("to", PortType::Angle, "0deg", "the joint angle of the retracted pose")],
    description: "Pulls the arm back to a safe, folded pose at its top speed.",
    example: "retract_arm()",
    ..NodeSpec::skill("retract_arm")
};
