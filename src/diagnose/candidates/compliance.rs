//! `compliance`: a spring in series between the driven node and the specimen (a test rig
//! or grip that is not rigid). Signature: a uniformly lower apparent stiffness, no loop.
//!
//! Not implemented yet: the series spring changes the deck's structure (a new driven
//! reference node, the face tied to it through a SPRING), which takes the one-element deck
//! out of the material-point driver (`calibrate::homogeneous`) and would need either an
//! extended point mapping (mixed control: the spring force equals the specimen's force at
//! every increment) or FE runs (≈ 100 s per fit of one element, docs/calibration.md). The
//! report lists it as "not evaluated" with this reason.

use super::{Candidate, Evidence, Offer, Target};

pub struct Compliance;

impl Candidate for Compliance {
    fn name(&self) -> &'static str {
        "compliance"
    }

    fn signature(&self) -> &'static str {
        "uniformly lower apparent stiffness, no loop"
    }

    fn augment(&self, _target: &Target, _evidence: &Evidence) -> Offer {
        Offer::NotImplemented(
            "the series spring changes the deck's structure (a driven reference node and a SPRING to the specimen); this augmentation is not implemented yet".into(),
        )
    }
}
