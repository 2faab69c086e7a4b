//! Seeded generic configurations of a form's operands, for benchmarks and tests.

use relations_core::sample::Sampler;

use crate::RelationForm;
use crate::primitive::{AnyPrimitive, Primitive};

/// A form's operands, typed and dynamic, with parameter values (defaults, else 5 cm / 0.05 rad).
pub struct Configuration<F: RelationForm<M>, const M: usize> {
    /// Typed subject.
    pub subject: F::Subject,
    /// Typed reference.
    pub reference: F::Reference,
    /// The subject as an [`AnyPrimitive`].
    pub subject_any: AnyPrimitive,
    /// The reference as an [`AnyPrimitive`].
    pub reference_any: AnyPrimitive,
    /// Parameter values.
    pub params: Vec<f64>,
    /// The same values as the form's parameter array.
    pub typed_params: F::Params,
}

impl<F: RelationForm<M>, const M: usize> Configuration<F, M> {
    /// Draws generic operands from `rng`.
    pub fn sample(rng: &mut Sampler) -> Self {
        let subject_any =
            AnyPrimitive::from_coefficients(F::SUBJECT_KIND, &rng.primitive(F::SUBJECT_KIND))
                .expect("the sampler draws valid primitives");
        let reference_any =
            AnyPrimitive::from_coefficients(F::REFERENCE_KIND, &rng.primitive(F::REFERENCE_KIND))
                .expect("the sampler draws valid primitives");
        // Windings at their grounding state.
        let params: Vec<f64> = F::PARAMS
            .iter()
            .map(|p| p.default.unwrap_or(0.05))
            .chain(std::iter::repeat_n(0.0, F::WINDINGS))
            .collect();
        let typed_params = F::Params::try_from(&params[..])
            .ok()
            .expect("one value per parameter and winding");
        Configuration {
            subject: F::Subject::from_any(&subject_any)
                .expect("sampled with the form's kind")
                .clone(),
            reference: F::Reference::from_any(&reference_any)
                .expect("sampled with the form's kind")
                .clone(),
            subject_any,
            reference_any,
            params,
            typed_params,
        }
    }
}
