//! `hyperelastic-order`: a higher-order strain energy. NEO HOOKE (W = C10 (Ī₁ − 3) + …)
//! becomes YEOH (W = C10 (Ī₁ − 3) + C20 (Ī₁ − 3)² + C30 (Ī₁ − 3)³ + …; Yeoh, Rubber Chem.
//! Technol. 66 (1993)), which reduces to it at C20 = C30 = 0.
//!
//! Explains an error that grows with strain, the same on loading and unloading (strain
//! stiffening or softening a one-constant law cannot follow). The keyword's form and its
//! data line are edited in place: `<C10>, <D1>` becomes `<C10>, C20, C30, <D1>` so that the
//! user's C10 and D1 (parameters or numbers) stay where they were. C20 and C30 start at
//! 10⁻⁴ C10 and 10⁻⁶ C10 (positive: the start is stable at any stretch).
//!
//! **Bounds from the recorded strain.** The term C_k0 (Ī₁ − 3)^k adds k C_k0 (Ī₁ − 3)^(k−1)
//! to ∂W/∂Ī₁ = C10 + …, so its size is measured at the largest Ī₁ of the test:
//! |C_k0| ≤ C10 min(1, 3 / (Ī₁,max − 3)^(k−1)), with Ī₁,max = λ² + 2/λ at the largest
//! uniaxial stretch the drive reaches (λ = 1 + 2 × the strain scale, [`Evidence::strain`]).
//! Within them a term changes ∂W/∂Ī₁ by at most a few C10 at the largest strain; beyond
//! them a negative term makes the strain energy lose stability inside the recorded range
//! (the point driver then fails). Why not the old |C20|, |C30| ≤ C10: on Treloar's
//! λ ≤ 7.6 (Ī₁ − 3 = 55) that range is 3000 times what C30 can be, so the fit's internal
//! variable (the sine transform of x/x₀ within the bounds) was scaled by the bound, and a
//! finite-difference step of 10⁻⁴ in it moved C30 by 100 times its start, to a law that
//! fails at λ ≈ 7: every Jacobian failed and the candidate stopped at its start
//! (measured: `tread calibrate` of C20, C30 on the fit block, `--fd-step 1e-4`, "User
//! (jacobian)" after 12 evaluations; with these bounds it converges to the same
//! C20 = −1.316e-3, C30 = 4.360e-5 as with a 10⁻⁶ step).

use super::{number, Augmentation, Candidate, Evidence, NewConstant, Offer, Target};
use crate::deck::source::Span;
use crate::model::material::HyperelasticForm;

pub struct HyperelasticOrder;

/// The bounds of |C20| and |C30| (module doc): C10 min(1, 3 / (Ī₁,max − 3)^(k−1)) at the
/// largest uniaxial stretch λ = 1 + 2 `strain` of the test.
fn bounds(c10: f64, strain: f64) -> (f64, f64) {
    let lambda = 1.0 + 2.0 * strain.max(0.0);
    let i1 = (lambda * lambda + 2.0 / lambda - 3.0).max(f64::MIN_POSITIVE);
    let c = c10.abs();
    (c * (3.0 / i1).min(1.0), c * (3.0 / (i1 * i1)).min(1.0))
}

impl Candidate for HyperelasticOrder {
    fn name(&self) -> &'static str {
        "hyperelastic-order"
    }

    fn signature(&self) -> &'static str {
        "error growing with strain, the same on loading and unloading"
    }

    fn augment(&self, target: &Target, evidence: &Evidence) -> Offer {
        let Some(h) = &target.material().hyperelastic else {
            return Offer::NotApplicable(format!(
                "material {} has no *HYPERELASTIC",
                target.name()
            ));
        };
        let c10 = match &h.form {
            HyperelasticForm::NeoHooke { c10, .. } => c10.value,
            _ => {
                return Offer::NotApplicable(
                    "the strain energy is not NEO HOOKE; only NEO HOOKE → YEOH is offered yet"
                        .into(),
                )
            }
        };
        if h.test_data.is_some() {
            return Offer::NotApplicable(
                "the constants come from TEST DATA INPUT, not from the deck's fields".into(),
            );
        }
        let blocks = target.option_blocks();
        let Some(block) = blocks.iter().find(|b| b.key == "HYPERELASTIC") else {
            return Offer::NotApplicable("the *HYPERELASTIC option is not in the deck".into());
        };
        let Some(form) = block.param("NEOHOOKE") else {
            return Offer::NotApplicable("*HYPERELASTIC names no NEO HOOKE form".into());
        };
        let Some(line) = block.data.first() else {
            return Offer::NotApplicable("*HYPERELASTIC has no data line".into());
        };
        let sources = &target.deck.sources;
        let raw = sources.text(line.span);
        let fields: Vec<&str> = raw
            .trim_end_matches([',', ' ', '\t', '\r'])
            .split(',')
            .map(str::trim)
            .collect();
        if fields.len() != 2 || block.data.len() != 1 || fields.iter().any(|f| f.is_empty()) {
            return Offer::NotApplicable(
                "the NEO HOOKE data line is not `C10, D1` (temperature dependence is not edited)"
                    .into(),
            );
        }
        let (c20, c30) = (1e-4 * c10, 1e-6 * c10);
        let (b20, b30) = bounds(c10, evidence.strain);
        let m = target.name().to_string();
        let line_span: Span = line.span;
        Offer::Augment(Augmentation {
            model_lines: Vec::new(),
            lines: Vec::new(),
            replacements: vec![
                (form.span, "YEOH".into()),
                (
                    line_span,
                    format!(
                        "{}, {}, {}, {}{}",
                        fields[0],
                        number(c20),
                        number(c30),
                        fields[1],
                        &raw[raw.trim_end().len()..]
                    ),
                ),
            ],
            constants: vec![
                NewConstant {
                    address: format!("{m}.HYPERELASTIC.2"),
                    label: "C20",
                    start: c20,
                    lower: Some(-b20),
                    upper: Some(b20),
                    log: false,
                },
                NewConstant {
                    address: format!("{m}.HYPERELASTIC.3"),
                    label: "C30",
                    start: c30,
                    lower: Some(-b30),
                    upper: Some(b30),
                    log: false,
                },
            ],
            summary: "*HYPERELASTIC, NEO HOOKE → YEOH: C20 and C30 fitted".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::bounds;

    /// Requirement: the bounds of C20 and C30 follow the largest recorded strain (hand
    /// values): Treloar's λ = 7.6 (Ī₁ − 3 = 55.02) gives 3 C10/55.02 and 3 C10/55.02²; a
    /// test to λ = 2 (Ī₁ − 3 = 2) gives C10 (capped) and 3 C10/4.
    #[test]
    fn bounds_follow_the_largest_recorded_strain() {
        let i1: f64 = 7.6 * 7.6 + 2.0 / 7.6 - 3.0;
        let (b20, b30) = bounds(0.2, 3.3);
        assert!((b20 - 0.6 / i1).abs() < 1e-12 * b20, "{b20}");
        assert!((b30 - 0.6 / (i1 * i1)).abs() < 1e-12 * b30, "{b30}");
        // Treloar's fitted Yeoh terms (C20 = −1.316e-3, C30 = 4.360e-5) lie inside.
        assert!(1.316e-3 < b20 && 4.360e-5 < b30);
        let (b20, b30) = bounds(0.2, 0.5);
        assert_eq!(b20, 0.2);
        assert!((b30 - 0.15).abs() < 1e-15, "{b30}");
    }
}
