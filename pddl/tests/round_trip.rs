//! parse(print(ast)) == ast for generated ASTs of every shape the grammar allows.

use apf_pddl::ast::*;
use apf_pddl::{parse_domain, parse_problem, print_domain, print_problem};
use proptest::prelude::*;

const RESERVED: &[&str] = &[
    "and", "or", "not", "imply", "exists", "forall", "when", "increase", "either",
];

fn any_name() -> impl Strategy<Value = Name> {
    "[a-z][a-z0-9_-]{0,6}".prop_map(Name::new)
}

/// Predicate names may not be PDDL's connectives.
fn predicate_name() -> impl Strategy<Value = Name> {
    any_name().prop_filter("a connective is not a predicate", |name| {
        !RESERVED.contains(&name.as_str())
    })
}

fn variable() -> impl Strategy<Value = Variable> {
    "[a-z][a-z0-9_-]{0,4}".prop_map(Variable::new)
}

fn term() -> impl Strategy<Value = Term> {
    prop_oneof![
        any_name().prop_map(Term::Constant),
        variable().prop_map(Term::Variable)
    ]
}

fn ty() -> impl Strategy<Value = Type> {
    prop_oneof![
        3 => any_name().prop_map(Type::Named),
        1 => Just(Type::object()),
        1 => prop::collection::vec(any_name(), 1..3)
            .prop_map(|types| Type::Either { types, span: Span::default() }),
    ]
}

fn typed<T: std::fmt::Debug + Clone>(
    item: impl Strategy<Value = T>,
) -> impl Strategy<Value = Typed<T>> {
    (item, ty()).prop_map(|(item, ty)| Typed::new(item, ty))
}

fn typed_variables() -> impl Strategy<Value = Vec<TypedVariable>> {
    prop::collection::vec(typed(variable()), 0..4)
}

fn atom() -> impl Strategy<Value = Atom> {
    (predicate_name(), prop::collection::vec(term(), 0..4))
        .prop_map(|(predicate, args)| Atom::new(predicate, args))
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-1000i64..1000).prop_map(|n| n as f64),
        -1.0e9..1.0e9f64,
        prop::num::f64::NORMAL
    ]
}

fn function_term() -> impl Strategy<Value = FunctionTerm> {
    (any_name(), prop::collection::vec(term(), 0..3))
        .prop_map(|(function, args)| FunctionTerm::new(function, args))
}

fn numeric_expression() -> impl Strategy<Value = NumericExpression> {
    let leaf = prop_oneof![
        number().prop_map(NumericExpression::number),
        function_term().prop_map(NumericExpression::Function),
    ];
    leaf.prop_recursive(3, 8, 2, |inner| {
        (
            prop_oneof![
                Just(ArithmeticOperator::Add),
                Just(ArithmeticOperator::Subtract),
                Just(ArithmeticOperator::Multiply),
                Just(ArithmeticOperator::Divide)
            ],
            inner.clone(),
            inner,
        )
            .prop_map(|(operator, left, right)| NumericExpression::Operation {
                operator,
                left: Box::new(left),
                right: Box::new(right),
                span: Span::default(),
            })
    })
}

fn formula() -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        3 => atom().prop_map(Formula::Atom),
        1 => (term(), term()).prop_map(|(left, right)| Formula::Equality { left, right, span: Span::default() }),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        let span = Span::default();
        prop_oneof![
            inner.clone().prop_map(Formula::negation),
            prop::collection::vec(inner.clone(), 0..4).prop_map(Formula::and),
            prop::collection::vec(inner.clone(), 0..4)
                .prop_map(move |formulas| Formula::Or { formulas, span }),
            (inner.clone(), inner.clone()).prop_map(move |(condition, consequence)| {
                Formula::Imply {
                    condition: Box::new(condition),
                    consequence: Box::new(consequence),
                    span,
                }
            }),
            (typed_variables(), inner.clone()).prop_map(move |(variables, formula)| {
                Formula::Exists {
                    variables,
                    formula: Box::new(formula),
                    span,
                }
            }),
            (typed_variables(), inner).prop_map(move |(variables, formula)| Formula::Forall {
                variables,
                formula: Box::new(formula),
                span
            }),
        ]
    })
}

fn effect() -> impl Strategy<Value = Effect> {
    let span = Span::default();
    let leaf = prop_oneof![
        atom().prop_map(Effect::Add),
        atom().prop_map(move |atom| Effect::Delete { atom, span }),
        (function_term(), numeric_expression()).prop_map(move |(function, amount)| {
            Effect::Increase {
                function,
                amount,
                span,
            }
        }),
    ];
    leaf.prop_recursive(3, 16, 4, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Effect::and),
            (typed_variables(), inner.clone()).prop_map(move |(variables, effect)| {
                Effect::Forall {
                    variables,
                    effect: Box::new(effect),
                    span,
                }
            }),
            (formula(), inner).prop_map(move |(condition, effect)| Effect::When {
                condition,
                effect: Box::new(effect),
                span
            }),
        ]
    })
}

fn requirement() -> impl Strategy<Value = RequirementDecl> {
    let known: Vec<Requirement> = Requirement::all_known().collect();
    prop_oneof![
        4 => prop::sample::select(known),
        1 => "[a-z][a-z-]{0,8}".prop_map(|text| Requirement::from_keyword(&text)),
    ]
    .prop_map(|requirement| RequirementDecl {
        requirement,
        span: Span::default(),
    })
}

fn action() -> impl Strategy<Value = Action> {
    (
        any_name(),
        typed_variables(),
        prop::option::of(formula()),
        prop::option::of(effect()),
    )
        .prop_map(|(name, parameters, precondition, effect)| Action {
            name,
            parameters,
            precondition,
            effect,
            span: Span::default(),
        })
}

fn domain() -> impl Strategy<Value = Domain> {
    let declarations = prop::collection::vec(
        (predicate_name(), typed_variables()).prop_map(|(name, parameters)| PredicateDeclaration {
            name,
            parameters,
            span: Span::default(),
        }),
        0..4,
    );
    let functions = prop::collection::vec(
        (any_name(), typed_variables()).prop_map(|(name, parameters)| FunctionDeclaration {
            name,
            parameters,
            span: Span::default(),
        }),
        0..3,
    );
    let derived = prop::collection::vec(
        (predicate_name(), typed_variables(), formula()).prop_map(
            |(predicate, parameters, formula)| DerivedPredicate {
                predicate,
                parameters,
                formula,
                span: Span::default(),
            },
        ),
        0..2,
    );
    (
        any_name(),
        prop::collection::vec(requirement(), 0..4),
        prop::collection::vec(typed(any_name()), 0..4),
        prop::collection::vec(typed(any_name()), 0..4),
        declarations,
        functions,
        derived,
        prop::collection::vec(action(), 0..3),
    )
        .prop_map(
            |(name, requirements, types, constants, predicates, functions, derived, actions)| {
                Domain {
                    name,
                    requirements,
                    types,
                    constants,
                    predicates,
                    functions,
                    derived,
                    actions,
                    span: Span::default(),
                }
            },
        )
}

fn ground_atom() -> impl Strategy<Value = Atom<Name>> {
    (predicate_name(), prop::collection::vec(any_name(), 0..3))
        .prop_map(|(predicate, args)| Atom::new(predicate, args))
}

fn problem() -> impl Strategy<Value = Problem> {
    let span = Span::default();
    let init = prop::collection::vec(
        prop_oneof![
            4 => ground_atom().prop_map(InitElement::Atom),
            1 => ground_atom().prop_map(move |atom| InitElement::NegatedAtom { atom, span }),
            1 => (any_name(), prop::collection::vec(any_name(), 0..3), number()).prop_map(move |(function, args, value)| {
                InitElement::Assign { function: FunctionTerm::new(function, args), value, span }
            }),
        ],
        0..6,
    );
    let metric = prop::option::of(
        (
            prop_oneof![Just(Optimization::Minimize), Just(Optimization::Maximize)],
            numeric_expression(),
        )
            .prop_map(move |(optimization, expression)| Metric {
                optimization,
                expression,
                span,
            }),
    );
    (
        any_name(),
        any_name(),
        prop::collection::vec(requirement(), 0..2),
        prop::collection::vec(typed(any_name()), 0..6),
        init,
        formula(),
        metric,
    )
        .prop_map(
            move |(name, domain, requirements, objects, init, goal, metric)| Problem {
                name,
                domain,
                requirements,
                objects,
                init,
                goal,
                metric,
                span,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn printed_domains_parse_back_to_the_same_ast(domain in domain()) {
        let printed = print_domain(&domain);
        let reparsed = parse_domain(&printed).map_err(|e| TestCaseError::fail(format!("{e}\n{printed}")))?;
        prop_assert_eq!(reparsed, domain, "printed:\n{}", printed);
    }

    #[test]
    fn printed_problems_parse_back_to_the_same_ast(problem in problem()) {
        let printed = print_problem(&problem);
        let reparsed = parse_problem(&printed).map_err(|e| TestCaseError::fail(format!("{e}\n{printed}")))?;
        prop_assert_eq!(reparsed, problem, "printed:\n{}", printed);
    }

    #[test]
    fn fast_path_and_grammar_agree_on_printed_asts(problem in problem(), domain in domain()) {
        for printed in [print_problem(&problem), print_domain(&domain)] {
            let fast = apf_pddl::parse(&printed).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let grammar = apf_pddl::parse::parse_with_grammar(&printed).map_err(|e| TestCaseError::fail(e.to_string()))?;
            // Compared as JSON so that the spans must agree too.
            let as_json = |file: &apf_pddl::PddlFile| serde_json::to_string(file).unwrap_or_default();
            prop_assert_eq!(as_json(&fast), as_json(&grammar));
        }
    }

    #[test]
    fn the_ast_survives_serde(problem in problem()) {
        let json = serde_json::to_string(&problem).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back: Problem = serde_json::from_str(&json).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(back, problem);
    }
}
