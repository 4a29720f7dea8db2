//! Contact with the arm (issue 19): the arm's learned dynamics, from which a push is told
//! apart by how far the sensed state departs from the predicted one (`dynamics.rs`); the
//! self-supervised labels that gives and how they compare with the truth (`labels.rs`);
//! the network that sees a push coming in the depth grid (`anticipation.rs`); what the
//! skills share in a run (`watch.rs`) and the skills: `anticipate_contact`,
//! `detect_perturbation`, `move_arm` and `retract_arm`.

pub mod anticipate_contact;
pub mod anticipation;
pub mod detect_perturbation;
pub mod dynamics;
pub mod labels;
pub mod move_arm;
pub mod watch;

use std::sync::{Arc, OnceLock};

use anticipation::AnticipationModel;
use labels::Labeller;

/// The shipped weights, written by `arbor train contact`.
const SHIPPED_LABELLER: &[u8] = include_bytes!("../../models/contact_labeller.safetensors");
const SHIPPED_ANTICIPATION: &[u8] = include_bytes!("../../models/contact_anticipation.safetensors");

/// The shipped labeller (the dynamics model, its floor and threshold), or why it does not
/// load.
pub fn shipped_labeller() -> Result<Arc<Labeller>, String> {
    static MODEL: OnceLock<Result<Arc<Labeller>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            Labeller::load_bytes(SHIPPED_LABELLER)
                .map(Arc::new)
                .map_err(|e| format!("the contact labeller is damaged ({e}); run `arbor train contact`"))
        })
        .clone()
}

/// The shipped anticipation network, or why it does not load.
pub fn shipped_anticipation() -> Result<Arc<AnticipationModel>, String> {
    static MODEL: OnceLock<Result<Arc<AnticipationModel>, String>> = OnceLock::new();
    MODEL
        .get_or_init(|| {
            AnticipationModel::load_bytes(SHIPPED_ANTICIPATION)
                .map(Arc::new)
                .map_err(|e| format!("the anticipation network is damaged ({e}); run `arbor train contact`"))
        })
        .clone()
}
