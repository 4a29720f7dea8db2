//! The Arbor skills: what the robot can sense and do, behind the skill leaves of a tree.
//!
//! Its one job is the skill implementations. A skill sees the world only through
//! `trait Robot` (all a skill may sense and do); it never depends on the simulator, which
//! the root crate plugs in as a `Robot`. Each skill declares its spec (`lang::NodeSpec`:
//! ports, output record, description, example) beside its code, and [`SKILLS`] lists them,
//! one line each: the checker's catalogue ([`catalog`]) and the registry are made from it.
//!
//! Learned models are trained by `arbor train` from the repository's data and shipped as
//! safetensors under `skills/models/`.

pub mod confusion;
pub mod contact;
pub mod dialogue;
pub mod faces;
pub mod goal;
pub mod intention;
pub mod motion;
pub mod perception;
pub mod proxemics;
pub mod robot;
pub mod training;

use std::sync::{Arc, OnceLock};

use lang::catalog::{NodeSpec, Specs};
use robot::SharedRobot;
use runtime::{Registry, Skill};

use dialogue::listen::Ears;
use motion::kit::MotionKit;

/// Every skill, one line each: its spec and how a node's instance is made.
pub const SKILLS: &[Entry] = &[
    // motion
    Entry::robot(&motion::navigate::NAVIGATE, |s| Box::new(motion::navigate::Navigate::new(s.kit()))),
    Entry::robot(&motion::go_home::GO_HOME, |s| Box::new(motion::go_home::GoHome::new(s.kit()))),
    Entry::robot(&motion::approach::APPROACH, |s| Box::new(motion::approach::Approach::new(s.kit()))),
    Entry::robot(&motion::approach::FOLLOW, |s| Box::new(motion::approach::Follow::new(s.kit()))),
    Entry::robot(&motion::turn_to::TURN_TO, |s| Box::new(motion::turn_to::TurnTo::new(s.kit()))),
    Entry::robot(&motion::stop::STOP, |s| Box::new(motion::stop::Stop::new(s.kit()))),
    Entry::robot(&motion::comfort_distance::COMFORT_DISTANCE, |s| {
        Box::new(motion::comfort_distance::ComfortDistance::new(s.kit()))
    }),
    Entry::robot(&motion::wait_for_person::WAIT_FOR_PERSON, |s| {
        Box::new(motion::wait_for_person::WaitForPerson::new(s.kit()))
    }),
    Entry::robot(&motion::guide::GUIDE, |s| Box::new(motion::guide::Guide::new(s.kit()))),
    // faces
    Entry::robot(&faces::detect_face::DETECT_FACE, |s| Box::new(faces::detect_face::DetectFace::new(s.kit()))),
    Entry::robot(&faces::identify_face::IDENTIFY_FACE, |s| Box::new(faces::identify_face::IdentifyFace::new(s.kit()))),
    Entry::robot(&faces::enrol::ENROL, |s| Box::new(faces::enrol::Enrol::new(s.kit()))),
    // intention
    Entry::robot(&intention::predict_intention::PREDICT_INTENTION, |s| {
        Box::new(intention::predict_intention::PredictIntention::new(s.kit()))
    }),
    // goal
    Entry::robot(&goal::estimate_goal::ESTIMATE_GOAL, |s| Box::new(goal::estimate_goal::EstimateGoal::new(s.kit()))),
    Entry::robot(&goal::detect_mood::DETECT_MOOD, |s| Box::new(goal::detect_mood::DetectMood::new(s.kit()))),
    Entry::robot(&goal::reshape_intention::RESHAPE_INTENTION, |s| {
        Box::new(goal::reshape_intention::ReshapeIntention::new(s.kit()))
    }),
    // contact
    Entry::robot(&contact::anticipate_contact::ANTICIPATE_CONTACT, |s| {
        Box::new(contact::anticipate_contact::AnticipateContact::new(s.arm()))
    }),
    Entry::robot(&contact::detect_perturbation::DETECT_PERTURBATION, |s| {
        Box::new(contact::detect_perturbation::DetectPerturbation::new(s.arm()))
    }),
    Entry::robot(&contact::move_arm::MOVE_ARM, |s| Box::new(contact::move_arm::MoveArm::new(s.arm()))),
    Entry::robot(&contact::move_arm::RETRACT_ARM, |s| Box::new(contact::move_arm::MoveArm::retract(s.arm()))),
    // dialogue: `say` needs no robot (the mission passes what it says to the world)
    Entry::free(&dialogue::say::SAY, || Box::new(dialogue::say::Say::new())),
    Entry { spec: &dialogue::classify_intent::CLASSIFY_INTENT, make: Make::IntentModel },
    Entry::robot(&dialogue::listen::LISTEN, |s| Box::new(dialogue::listen::Listen::new(s.kit(), s.ears()))),
    Entry::robot(&dialogue::listen::ASK, |s| Box::new(dialogue::listen::Ask::new(s.kit(), s.ears()))),
];

/// One skill of [`SKILLS`].
pub struct Entry {
    pub spec: &'static NodeSpec,
    make: Make,
}

/// How a skill's instances are made.
enum Make {
    /// from nothing: the skill needs no robot
    Free(fn() -> Box<dyn Skill>),
    /// from the robot's senses, shared by every skill of a run
    Robot(fn(&Senses) -> Box<dyn Skill>),
    /// from the intent model that [`register_intents`] loads once for the registry
    IntentModel,
}

impl Entry {
    const fn free(spec: &'static NodeSpec, make: fn() -> Box<dyn Skill>) -> Entry {
        Entry { spec, make: Make::Free(make) }
    }

    const fn robot(spec: &'static NodeSpec, make: fn(&Senses) -> Box<dyn Skill>) -> Entry {
        Entry { spec, make: Make::Robot(make) }
    }

    /// Whether the skill acts through a robot, so that without one it needs a world.
    pub fn needs_robot(&self) -> bool {
        matches!(self.make, Make::Robot(_))
    }
}

/// What the robot's skills share in a run: the robot with its people tracker, what was
/// heard, and the watch over its arm.
struct Senses {
    kit: Arc<MotionKit>,
    ears: Arc<Ears>,
    arm: Arc<contact::watch::ArmWatch>,
}

impl Senses {
    fn arm(&self) -> Arc<contact::watch::ArmWatch> {
        Arc::clone(&self.arm)
    }

    fn kit(&self) -> Arc<MotionKit> {
        Arc::clone(&self.kit)
    }

    fn ears(&self) -> Arc<Ears> {
        Arc::clone(&self.ears)
    }
}

/// The checker's catalogue: the node kinds and every skill of [`SKILLS`].
pub fn catalog() -> &'static Specs {
    static CATALOG: OnceLock<Specs> = OnceLock::new();
    CATALOG.get_or_init(|| Specs::new(SKILLS.iter().map(|entry| entry.spec)))
}

/// Registers every skill that runs without a robot, and declares those that act through
/// one, so that a program calling them checks and compiling it says it needs a world.
pub fn register_all(registry: &mut Registry) {
    for entry in SKILLS {
        match entry.make {
            Make::Free(make) => registry.register(entry.spec, Box::new(make)),
            Make::Robot(_) => registry.expect_with_robot([entry.spec]),
            Make::IntentModel => {
                let _ = register_intents(registry, None);
            }
        }
    }
}

/// Registers `classify_intent` over `backend`'s model, or with `None` the sentence encoder
/// when it is installed, else the built-in model (replacing an earlier registration). The
/// model is the returned one, loaded once for every `classify_intent` of the registry.
pub fn register_intents(
    registry: &mut Registry,
    backend: Option<dialogue::intent::Backend>,
) -> Arc<dialogue::classify_intent::SharedModel> {
    let intents = dialogue::classify_intent::SharedModel::new(backend);
    let shared = Arc::clone(&intents);
    registry.register(
        &dialogue::classify_intent::CLASSIFY_INTENT,
        Box::new(move || Box::new(dialogue::classify_intent::ClassifyIntent::new(Arc::clone(&shared)))),
    );
    intents
}

/// Registers the skills of [`SKILLS`] that act through `robot`. They share one people
/// tracker, returned so that the run loop can feed it every sensor frame
/// (`Perception::update`) while no skill is looking.
pub fn register_robot(registry: &mut Registry, robot: SharedRobot) -> Arc<perception::Perception> {
    registry.attach_robot();
    let perception = perception::Perception::new();
    let kit = MotionKit::with_perception(robot, Arc::clone(&perception));
    let arm = contact::watch::ArmWatch::new(Arc::clone(kit.robot()));
    let senses = Arc::new(Senses { kit, ears: Ears::new(), arm });
    for entry in SKILLS {
        if let Make::Robot(make) = entry.make {
            let senses = Arc::clone(&senses);
            registry.register(entry.spec, Box::new(move || make(&senses)));
        }
    }
    perception
}
