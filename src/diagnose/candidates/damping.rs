//! `damping`: a dashpot in parallel with the specimen (loop area proportional to rate).
//!
//! Not implemented yet: a DASHPOT between the driven face and ground changes the deck's
//! structure (the material-point driver no longer applies), and `*DAMPING` (Rayleigh) acts
//! only in dynamic procedures, not in the quasi-static point driver. The report lists it
//! as "not evaluated" with this reason.

use super::{Candidate, Evidence, Offer, Target};

pub struct Damping;

impl Candidate for Damping {
    fn name(&self) -> &'static str {
        "damping"
    }

    fn signature(&self) -> &'static str {
        "loop area proportional to rate"
    }

    fn augment(&self, _target: &Target, _evidence: &Evidence) -> Offer {
        Offer::NotImplemented(
            "a parallel DASHPOT changes the deck's structure and *DAMPING acts only in dynamic steps; this augmentation is not implemented yet".into(),
        )
    }
}
