//! PDDL requirement flags (`:typing`, `:adl`, ...) and what each one implies.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A requirement flag of PDDL 1.2–3.1.
///
/// apf reads every flag the language defines; [`Requirement::is_supported`] says which ones
/// its planner handles. A flag PDDL does not define is kept as [`Requirement::Unknown`] so the
/// checker can point at it.
///
/// ```
/// use apf_pddl::Requirement;
/// let adl = Requirement::from_keyword("adl");
/// assert!(adl.implied().contains(&Requirement::ConditionalEffects));
/// assert_eq!(Requirement::from_keyword("typing").to_string(), ":typing");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Requirement {
    /// `:strips`
    Strips,
    /// `:typing`
    Typing,
    /// `:negative-preconditions`
    NegativePreconditions,
    /// `:disjunctive-preconditions`
    DisjunctivePreconditions,
    /// `:equality`
    Equality,
    /// `:existential-preconditions`
    ExistentialPreconditions,
    /// `:universal-preconditions`
    UniversalPreconditions,
    /// `:quantified-preconditions`
    QuantifiedPreconditions,
    /// `:conditional-effects`
    ConditionalEffects,
    /// `:adl`
    Adl,
    /// `:action-costs`
    ActionCosts,
    /// `:derived-predicates`
    DerivedPredicates,
    /// `:numeric-fluents`
    NumericFluents,
    /// `:fluents`
    Fluents,
    /// `:object-fluents`
    ObjectFluents,
    /// `:durative-actions`
    DurativeActions,
    /// `:duration-inequalities`
    DurationInequalities,
    /// `:continuous-effects`
    ContinuousEffects,
    /// `:timed-initial-literals`
    TimedInitialLiterals,
    /// `:preferences`
    Preferences,
    /// `:constraints`
    Constraints,
    /// `:domain-axioms`
    DomainAxioms,
    /// `:safety-constraints`
    SafetyConstraints,
    /// A flag PDDL does not define (the text without the colon).
    Unknown(String),
}

const KEYWORDS: &[(&str, Requirement)] = &[
    ("strips", Requirement::Strips),
    ("typing", Requirement::Typing),
    ("negative-preconditions", Requirement::NegativePreconditions),
    (
        "disjunctive-preconditions",
        Requirement::DisjunctivePreconditions,
    ),
    ("equality", Requirement::Equality),
    (
        "existential-preconditions",
        Requirement::ExistentialPreconditions,
    ),
    (
        "universal-preconditions",
        Requirement::UniversalPreconditions,
    ),
    (
        "quantified-preconditions",
        Requirement::QuantifiedPreconditions,
    ),
    ("conditional-effects", Requirement::ConditionalEffects),
    ("adl", Requirement::Adl),
    ("action-costs", Requirement::ActionCosts),
    ("derived-predicates", Requirement::DerivedPredicates),
    ("numeric-fluents", Requirement::NumericFluents),
    ("fluents", Requirement::Fluents),
    ("object-fluents", Requirement::ObjectFluents),
    ("durative-actions", Requirement::DurativeActions),
    ("duration-inequalities", Requirement::DurationInequalities),
    ("continuous-effects", Requirement::ContinuousEffects),
    ("timed-initial-literals", Requirement::TimedInitialLiterals),
    ("preferences", Requirement::Preferences),
    ("constraints", Requirement::Constraints),
    ("domain-axioms", Requirement::DomainAxioms),
    ("safety-constraints", Requirement::SafetyConstraints),
];

impl Requirement {
    /// The requirement named by `keyword` (without the leading colon, any case).
    pub fn from_keyword(keyword: &str) -> Requirement {
        let keyword = keyword.to_lowercase();
        KEYWORDS
            .iter()
            .find(|(text, _)| *text == keyword)
            .map(|(_, requirement)| requirement.clone())
            .unwrap_or(Requirement::Unknown(keyword))
    }

    /// The keyword without the leading colon.
    pub fn keyword(&self) -> &str {
        match self {
            Requirement::Unknown(text) => text,
            known => KEYWORDS
                .iter()
                .find(|(_, requirement)| requirement == known)
                .map(|(text, _)| *text)
                .unwrap_or_default(),
        }
    }

    /// Every requirement PDDL defines, in the standard's order.
    pub fn all_known() -> impl Iterator<Item = Requirement> {
        KEYWORDS.iter().map(|(_, requirement)| requirement.clone())
    }

    /// This requirement and every requirement it implies (`:adl` implies `:typing`, ...).
    pub fn implied(&self) -> Vec<Requirement> {
        use Requirement::*;
        let mut implied = vec![self.clone()];
        match self {
            Adl => implied.extend([
                Strips,
                Typing,
                NegativePreconditions,
                DisjunctivePreconditions,
                Equality,
                ExistentialPreconditions,
                UniversalPreconditions,
                QuantifiedPreconditions,
                ConditionalEffects,
            ]),
            QuantifiedPreconditions => {
                implied.extend([ExistentialPreconditions, UniversalPreconditions])
            }
            Fluents => implied.extend([NumericFluents, ObjectFluents]),
            TimedInitialLiterals => implied.push(DurativeActions),
            _ => {}
        }
        implied
    }

    /// Whether apf's toolkit handles models that use this requirement.
    pub fn is_supported(&self) -> bool {
        use Requirement::*;
        matches!(
            self,
            Strips
                | Typing
                | NegativePreconditions
                | DisjunctivePreconditions
                | Equality
                | ExistentialPreconditions
                | UniversalPreconditions
                | QuantifiedPreconditions
                | ConditionalEffects
                | Adl
                | ActionCosts
                | DerivedPredicates
                | DomainAxioms
                | NumericFluents
        )
    }
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, ":{}", self.keyword())
    }
}
