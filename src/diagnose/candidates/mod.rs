//! The candidate library: each missing-physics hypothesis is a small named deck
//! augmentation with few free parameters whose start values come from the recordings
//! ([`Evidence`]). One file per physics; [`all`] is the registry, in the order the report
//! lists them.
//!
//! | name | augmentation | signature it explains |
//! | --- | --- | --- |
//! | `hyperelastic-order` | NEO HOOKE → YEOH (C20, C30 free) | error growing with strain, same on loading and unloading |
//! | `hysteresis` | `*HYSTERESIS` (Bergström–Boyce; S, A free) | loop area growing with amplitude, weak in rate |
//! | `viscoelastic` | `*VISCOELASTIC, TIME=PRONY` (g₁, τ₁ free) | loop area peaking at a frequency; relaxation at holds |
//! | `mullins` | `*MULLINS EFFECT` (Ogden–Roxburgh; r, m free) | first loading stiffer than later cycles |
//! | `compliance` | a spring in series with the specimen | uniformly lower apparent stiffness, no loop |
//! | `damping` | a dashpot in parallel | loop area proportional to rate |

mod compliance;
mod damping;
mod hyperelastic_order;
mod hysteresis;
mod mullins;
mod viscoelastic;

use crate::deck::source::Span;
use crate::deck::Deck;
use crate::model::Model;

/// What the recordings say about scales, for start values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Evidence {
    /// The drive's period (s), else the recording's duration; geometric mean over recordings.
    pub period: f64,
    /// The longest hold of the drive (s), if any.
    pub hold: Option<f64>,
    /// Loop area / (π x_a y_a) per cycle (x_a, y_a the half ranges): 0 without a loop.
    pub loop_ratio: f64,
    /// Stress scale: half the force range over the loaded face's area.
    pub stress: f64,
    /// Strain scale: half the drive's range over the specimen's length along it.
    pub strain: f64,
}

/// A new free constant the augmentation brings, addressed `MATERIAL.OPTION.POSITION`.
#[derive(Clone, Debug, PartialEq)]
pub struct NewConstant {
    pub address: String,
    /// Its name in reports (`S`, `A`, `g1`...).
    pub label: &'static str,
    pub start: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub log: bool,
}

/// The edits and free constants of one candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct Augmentation {
    /// Option lines appended to the material (without line ends).
    pub lines: Vec<String>,
    /// Replacements of deck text.
    pub replacements: Vec<(Span, String)>,
    pub constants: Vec<NewConstant>,
    /// What was added, in words (`*HYSTERESIS S, A, m = 4, C = −1, E = 0.01`).
    pub summary: String,
}

/// What a candidate offers for a deck.
#[derive(Clone, Debug, PartialEq)]
pub enum Offer {
    Augment(Augmentation),
    /// The physics is already in the model, or the deck's form does not allow it.
    NotApplicable(String),
    /// The augmentation is not implemented for this kind of deck yet.
    NotImplemented(String),
}

/// The material the diagnosis augments.
pub struct Target<'a> {
    pub deck: &'a Deck,
    pub model: &'a Model,
    pub material: usize,
}

impl Target<'_> {
    pub fn material(&self) -> &crate::model::material::Material {
        &self.model.materials.list[self.material]
    }

    pub fn name(&self) -> &str {
        &self.material().name
    }

    /// The deck blocks of the material's options (after its `*MATERIAL` line).
    pub fn option_blocks(&self) -> Vec<&crate::deck::block::Block> {
        let key = crate::deck::normalize::label_key(self.name());
        let blocks = &self.deck.blocks;
        let Some(start) = blocks.iter().position(|b| {
            b.key == "MATERIAL" && b.value("NAME").is_some_and(|v| v.label_key() == key)
        }) else {
            return Vec::new();
        };
        blocks[start + 1..]
            .iter()
            .take_while(|b| crate::keywords::registry::is_material_option(&b.key))
            .collect()
    }
}

/// One missing-physics hypothesis.
pub trait Candidate: Sync {
    /// The name in reports (`hysteresis`).
    fn name(&self) -> &'static str;
    /// The signature it explains, in words.
    fn signature(&self) -> &'static str;
    /// The augmentation of `target`'s deck, with start values from `evidence`.
    fn augment(&self, target: &Target, evidence: &Evidence) -> Offer;
}

/// Every candidate, in report order.
pub fn all() -> Vec<Box<dyn Candidate>> {
    vec![
        Box::new(hyperelastic_order::HyperelasticOrder),
        Box::new(hysteresis::Hysteresis),
        Box::new(viscoelastic::Viscoelastic),
        Box::new(mullins::Mullins),
        Box::new(compliance::Compliance),
        Box::new(damping::Damping),
    ]
}

/// Numbers for deck lines.
pub(crate) fn number(x: f64) -> String {
    crate::deck::edit::format_value(x)
}
