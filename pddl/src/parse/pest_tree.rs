//! The reference parser: the pest grammar in `grammar.pest`, its pairs converted into AST nodes.
//!
//! Every file the fast path declines comes here, so this is also where syntax errors are
//! described: what the grammar expected at the furthest point it reached, and what is there.

use crate::ast::*;
use crate::diagnostic::{Diagnostic, DiagnosticKind};
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest::Parser as _;

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct PddlParser;

type Result<T> = std::result::Result<T, Diagnostic>;

/// Parses an IPC plan with the grammar's `plan_file` rule.
pub(crate) fn plan(text: &str) -> Result<crate::plan::Plan> {
    let pairs =
        PddlParser::parse(Rule::plan_file, text).map_err(|error| syntax_error(text, error))?;
    let mut steps = Vec::new();
    for step in pairs.filter(|pair| pair.as_rule() == Rule::plan_step) {
        let span = span(&step);
        let mut time = None;
        let mut duration = None;
        let mut names = Vec::new();
        for part in step.into_inner() {
            match part.as_rule() {
                Rule::plan_time => {
                    let text = part.as_str().trim_end_matches(':');
                    time = Some(super::number_value(text, span_of(&part))?);
                }
                Rule::plan_open => {}
                Rule::plan_duration => duration = Some(number(first(part))?),
                _ => names.push(name(part)),
            }
        }
        let mut names = names.into_iter();
        let Some(action) = names.next() else { continue };
        steps.push(crate::plan::PlanStep {
            action,
            args: names.collect(),
            time,
            duration,
            span,
        });
    }
    Ok(crate::plan::Plan { steps })
}

/// Parses a domain or a problem with the grammar.
pub(super) fn parse(text: &str) -> Result<PddlFile> {
    let top = parse_rule(text, Rule::pddl_file)?;
    Ok(match top.as_rule() {
        Rule::domain => PddlFile::Domain(domain(top)?),
        _ => PddlFile::Problem(problem(top)?),
    })
}

fn parse_rule(text: &str, rule: Rule) -> Result<Pair<'_, Rule>> {
    let mut pairs = PddlParser::parse(rule, text).map_err(|error| syntax_error(text, error))?;
    // The file rules are silent, so the first pair is the domain or problem itself.
    pairs.next().ok_or_else(|| {
        Diagnostic::error(
            DiagnosticKind::Empty,
            Span::new(0, 0),
            "expected `(define ...)`",
        )
    })
}

fn syntax_error(text: &str, error: pest::error::Error<Rule>) -> Diagnostic {
    let position = match error.location {
        InputLocation::Pos(position) => position,
        InputLocation::Span((start, _)) => start,
    };
    let expected = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => describe_expected(positives),
        ErrorVariant::CustomError { message } => message.clone(),
    };
    let found = describe_found(text, position);
    let end = (position + found_token(text, position).len()).max(position);
    Diagnostic::error(
        DiagnosticKind::Syntax {
            expected: expected.clone(),
            found,
        },
        Span::new(position, end),
        format!("expected {expected}"),
    )
}

fn describe_expected(rules: &[Rule]) -> String {
    let mut names: Vec<&str> = Vec::new();
    for rule in rules {
        let description = describe_rule(*rule);
        if !names.contains(&description) {
            names.push(description);
        }
    }
    match names.as_slice() {
        [] => "valid PDDL".to_string(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

fn describe_rule(rule: Rule) -> &'static str {
    use Rule::*;
    match rule {
        EOI => "end of file",
        name => "a name",
        variable => "a variable",
        number => "a number",
        predicate_name => "a predicate name",
        requirement => "a requirement such as `:strips`",
        either_type => "`(either ...)`",
        typed_name_group | untyped_names | typed_names => "a list of names",
        typed_var_group | untyped_variables | typed_variables => "a list of variables",
        domain => "`(define (domain ...) ...)`",
        problem => "`(define (problem ...) ...)`",
        requirements => "`(:requirements ...)`",
        types_section => "`(:types ...)`",
        constants_section => "`(:constants ...)`",
        predicates_section => "`(:predicates ...)`",
        predicate_declaration => "a predicate declaration",
        functions_section => "`(:functions ...)`",
        function_group | function_declaration => "a function declaration",
        derived => "`(:derived ...)`",
        action => "`(:action ...)`",
        parameters => "`:parameters`",
        precondition => "`:precondition`",
        effect => "`:effect`",
        empty => "`()`",
        and_formula | or_formula | not_formula | imply_formula | exists_formula
        | forall_formula | equality | atom => "a formula",
        and_effect | forall_effect | when_effect | increase_effect | delete_effect => "an effect",
        function_term | ground_function_term => "a function term",
        operation | operator => "a numeric expression",
        objects => "`(:objects ...)`",
        init => "`(:init ...)`",
        init_assign | init_negated | ground_atom => "an initial fact",
        goal => "`(:goal ...)`",
        metric => "`(:metric ...)`",
        optimization => "`minimize` or `maximize`",
        plan_step | plan_open => "a plan step `(action arg ...)`",
        plan_time => "a timestamp `N:`",
        plan_duration => "a duration `[N]`",
        _ => "valid PDDL",
    }
}

fn found_token(text: &str, position: usize) -> &str {
    let rest = &text[position.min(text.len())..];
    let first = rest.chars().next();
    match first {
        None => "",
        Some(c @ ('(' | ')')) => &rest[..c.len_utf8()],
        Some(_) => {
            let end = rest
                .find(|c: char| c.is_whitespace() || c == '(' || c == ')' || c == ';')
                .unwrap_or(rest.len());
            &rest[..end]
        }
    }
}

fn describe_found(text: &str, position: usize) -> String {
    let token = found_token(text, position);
    if token.is_empty() {
        "end of file".to_string()
    } else {
        let shown: String = token.chars().take(40).collect();
        let ellipsis = if shown.len() < token.len() { "…" } else { "" };
        format!("`{shown}{ellipsis}`")
    }
}

// ---------------------------------------------------------------- pairs → AST

fn span(pair: &Pair<'_, Rule>) -> Span {
    let pest_span = pair.as_span();
    Span::new(pest_span.start(), pest_span.end())
}

// The grammar admits only ASCII in names, so ASCII lower-casing is exact and cheaper.
fn name(pair: Pair<'_, Rule>) -> Name {
    Name {
        text: pair.as_str().to_ascii_lowercase(),
        span: span(&pair),
    }
}

fn variable(pair: Pair<'_, Rule>) -> Variable {
    Variable {
        name: pair.as_str()[1..].to_ascii_lowercase(),
        span: span(&pair),
    }
}

fn term(pair: Pair<'_, Rule>) -> Term {
    match pair.as_rule() {
        Rule::variable => Term::Variable(variable(pair)),
        _ => Term::Constant(name(pair)),
    }
}

fn type_spec(pair: Pair<'_, Rule>) -> Type {
    match pair.as_rule() {
        Rule::either_type => Type::Either {
            span: span(&pair),
            types: pair.into_inner().map(name).collect(),
        },
        _ => Type::Named(name(pair)),
    }
}

/// A typed list: groups `item+ - type`, then untyped items, which are `object`s.
fn typed_list<T>(
    pair: Pair<'_, Rule>,
    item: fn(Pair<'_, Rule>) -> T,
    item_span: fn(&T) -> Span,
) -> Vec<Typed<T>> {
    let mut list = Vec::new();
    for group in pair.into_inner() {
        let group_rule = group.as_rule();
        let mut members: Vec<Pair<'_, Rule>> = group.into_inner().collect();
        if matches!(group_rule, Rule::typed_name_group | Rule::typed_var_group) {
            let Some(ty) = members.pop().map(type_spec) else {
                continue;
            };
            list.extend(
                members
                    .into_iter()
                    .map(|member| Typed::new(item(member), ty.clone())),
            );
        } else {
            list.extend(members.into_iter().map(|member| {
                let item = item(member);
                let span = item_span(&item);
                Typed::new(
                    item,
                    Type::Named(Name {
                        text: "object".into(),
                        span,
                    }),
                )
            }));
        }
    }
    list
}

fn typed_names(pair: Pair<'_, Rule>) -> Vec<TypedName> {
    typed_list(pair, name, |name| name.span)
}

fn typed_variables(pair: Pair<'_, Rule>) -> Vec<TypedVariable> {
    typed_list(pair, variable, |variable| variable.span)
}

fn requirements(pair: Pair<'_, Rule>) -> Vec<RequirementDecl> {
    pair.into_inner()
        .map(|flag| RequirementDecl {
            requirement: Requirement::from_keyword(&flag.as_str()[1..]),
            span: span(&flag),
        })
        .collect()
}

fn domain(pair: Pair<'_, Rule>) -> Result<Domain> {
    let whole = span(&pair);
    let mut inner = pair.into_inner();
    let mut domain = Domain::new(name(next(&mut inner)));
    domain.span = whole;
    for section in inner {
        match section.as_rule() {
            Rule::requirements => domain.requirements.extend(requirements(section)),
            Rule::types_section => domain.types.extend(typed_names(first(section))),
            Rule::constants_section => domain.constants.extend(typed_names(first(section))),
            Rule::predicates_section => {
                domain
                    .predicates
                    .extend(section.into_inner().map(|declaration| {
                        let span = span(&declaration);
                        let mut parts = declaration.into_inner();
                        PredicateDeclaration {
                            name: name(next(&mut parts)),
                            parameters: typed_variables(next(&mut parts)),
                            span,
                        }
                    }))
            }
            Rule::functions_section => {
                for group in section.into_inner() {
                    domain
                        .functions
                        .extend(group.into_inner().map(|declaration| {
                            let span = span(&declaration);
                            let mut parts = declaration.into_inner();
                            FunctionDeclaration {
                                name: name(next(&mut parts)),
                                parameters: typed_variables(next(&mut parts)),
                                span,
                            }
                        }))
                }
            }
            Rule::derived => {
                let span = span(&section);
                let mut parts = section.into_inner();
                domain.derived.push(DerivedPredicate {
                    predicate: name(next(&mut parts)),
                    parameters: typed_variables(next(&mut parts)),
                    formula: formula(next(&mut parts))?,
                    span,
                });
            }
            Rule::action => domain.actions.push(action(section)?),
            _ => {}
        }
    }
    Ok(domain)
}

fn action(pair: Pair<'_, Rule>) -> Result<Action> {
    let span = span(&pair);
    let mut inner = pair.into_inner();
    let mut action = Action {
        name: name(next(&mut inner)),
        parameters: Vec::new(),
        precondition: None,
        effect: None,
        span,
    };
    for part in inner {
        match part.as_rule() {
            Rule::parameters => action.parameters = typed_variables(first(part)),
            Rule::precondition => {
                let body = first(part);
                action.precondition = Some(match body.as_rule() {
                    Rule::empty => Formula::And {
                        formulas: Vec::new(),
                        span: span_of(&body),
                    },
                    _ => formula(body)?,
                });
            }
            _ => {
                let body = first(part);
                action.effect = Some(match body.as_rule() {
                    Rule::empty => Effect::And {
                        effects: Vec::new(),
                        span: span_of(&body),
                    },
                    _ => effect(body)?,
                });
            }
        }
    }
    Ok(action)
}

fn span_of(pair: &Pair<'_, Rule>) -> Span {
    span(pair)
}

fn formula(pair: Pair<'_, Rule>) -> Result<Formula> {
    let span = span(&pair);
    let rule = pair.as_rule();
    let mut inner = pair.into_inner();
    Ok(match rule {
        Rule::and_formula => Formula::And {
            formulas: inner.map(formula).collect::<Result<_>>()?,
            span,
        },
        Rule::or_formula => Formula::Or {
            formulas: inner.map(formula).collect::<Result<_>>()?,
            span,
        },
        Rule::not_formula => Formula::Not {
            formula: Box::new(formula(next(&mut inner))?),
            span,
        },
        Rule::imply_formula => Formula::Imply {
            condition: Box::new(formula(next(&mut inner))?),
            consequence: Box::new(formula(next(&mut inner))?),
            span,
        },
        Rule::exists_formula | Rule::forall_formula => {
            let variables = typed_variables(next(&mut inner));
            let formula = Box::new(formula(next(&mut inner))?);
            if rule == Rule::exists_formula {
                Formula::Exists {
                    variables,
                    formula,
                    span,
                }
            } else {
                Formula::Forall {
                    variables,
                    formula,
                    span,
                }
            }
        }
        Rule::equality => Formula::Equality {
            left: term(next(&mut inner)),
            right: term(next(&mut inner)),
            span,
        },
        _ => Formula::Atom(Atom {
            predicate: name(next(&mut inner)),
            args: inner.map(term).collect(),
            span,
        }),
    })
}

fn atom(pair: Pair<'_, Rule>) -> Atom {
    let span = span(&pair);
    let mut inner = pair.into_inner();
    Atom {
        predicate: name(next(&mut inner)),
        args: inner.map(term).collect(),
        span,
    }
}

fn effect(pair: Pair<'_, Rule>) -> Result<Effect> {
    let span = span(&pair);
    let rule = pair.as_rule();
    let mut inner = pair.into_inner();
    Ok(match rule {
        Rule::and_effect => Effect::And {
            effects: inner.map(effect).collect::<Result<_>>()?,
            span,
        },
        Rule::forall_effect => Effect::Forall {
            variables: typed_variables(next(&mut inner)),
            effect: Box::new(effect(next(&mut inner))?),
            span,
        },
        Rule::when_effect => Effect::When {
            condition: formula(next(&mut inner))?,
            effect: Box::new(effect(next(&mut inner))?),
            span,
        },
        Rule::increase_effect => Effect::Increase {
            function: function_term(next(&mut inner)),
            amount: numeric_expression(next(&mut inner))?,
            span,
        },
        Rule::delete_effect => Effect::Delete {
            atom: atom(next(&mut inner)),
            span,
        },
        _ => Effect::Add(Atom {
            predicate: name(next(&mut inner)),
            args: inner.map(term).collect(),
            span,
        }),
    })
}

fn function_term(pair: Pair<'_, Rule>) -> FunctionTerm {
    let span = span(&pair);
    let mut inner = pair.into_inner();
    FunctionTerm {
        function: name(next(&mut inner)),
        args: inner.map(term).collect(),
        span,
    }
}

fn number(pair: Pair<'_, Rule>) -> Result<f64> {
    super::number_value(pair.as_str(), span(&pair))
}

fn numeric_expression(pair: Pair<'_, Rule>) -> Result<NumericExpression> {
    let span = span(&pair);
    Ok(match pair.as_rule() {
        Rule::number => NumericExpression::Number {
            value: number(pair)?,
            span,
        },
        Rule::operation => {
            let mut inner = pair.into_inner();
            let operator = match next(&mut inner).as_str() {
                "+" => ArithmeticOperator::Add,
                "-" => ArithmeticOperator::Subtract,
                "*" => ArithmeticOperator::Multiply,
                _ => ArithmeticOperator::Divide,
            };
            NumericExpression::Operation {
                operator,
                left: Box::new(numeric_expression(next(&mut inner))?),
                right: Box::new(numeric_expression(next(&mut inner))?),
                span,
            }
        }
        _ => NumericExpression::Function(function_term(pair)),
    })
}

fn ground_atom(pair: Pair<'_, Rule>) -> Atom<Name> {
    let span = span(&pair);
    let mut inner = pair.into_inner();
    Atom {
        predicate: name(next(&mut inner)),
        args: inner.map(name).collect(),
        span,
    }
}

fn problem(pair: Pair<'_, Rule>) -> Result<Problem> {
    let whole = span(&pair);
    let mut inner = pair.into_inner();
    let problem_name = name(next(&mut inner));
    let domain_name = name(next(&mut inner));
    let mut problem = Problem {
        name: problem_name,
        domain: domain_name,
        requirements: Vec::new(),
        objects: Vec::new(),
        init: Vec::new(),
        goal: Formula::and(Vec::new()),
        metric: None,
        span: whole,
    };
    for section in inner {
        match section.as_rule() {
            Rule::requirements => problem.requirements = requirements(section),
            Rule::objects => problem.objects = typed_names(first(section)),
            Rule::init => {
                for element in section.into_inner() {
                    let span = span(&element);
                    problem.init.push(match element.as_rule() {
                        Rule::init_assign => {
                            let mut parts = element.into_inner();
                            let term = next(&mut parts);
                            let term_span = span_of(&term);
                            let mut term_parts = term.into_inner();
                            InitElement::Assign {
                                function: FunctionTerm {
                                    function: name(next(&mut term_parts)),
                                    args: term_parts.map(name).collect(),
                                    span: term_span,
                                },
                                value: number(next(&mut parts))?,
                                span,
                            }
                        }
                        Rule::init_negated => InitElement::NegatedAtom {
                            atom: ground_atom(first(element)),
                            span,
                        },
                        _ => InitElement::Atom(ground_atom(element)),
                    });
                }
            }
            Rule::goal => problem.goal = formula(first(section))?,
            Rule::metric => {
                let span = span(&section);
                let mut parts = section.into_inner();
                let optimization = if next(&mut parts).as_str().eq_ignore_ascii_case("minimize") {
                    Optimization::Minimize
                } else {
                    Optimization::Maximize
                };
                problem.metric = Some(Metric {
                    optimization,
                    expression: numeric_expression(next(&mut parts))?,
                    span,
                });
            }
            _ => {}
        }
    }
    Ok(problem)
}

/// The next child of a pair; the grammar guarantees it exists.
fn next<'a>(pairs: &mut pest::iterators::Pairs<'a, Rule>) -> Pair<'a, Rule> {
    pairs
        .next()
        .expect("the grammar guarantees this child exists")
}

fn first(pair: Pair<'_, Rule>) -> Pair<'_, Rule> {
    next(&mut pair.into_inner())
}
