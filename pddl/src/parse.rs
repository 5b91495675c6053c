//! Parsing PDDL text into the [`ast`](crate::ast).
//!
//! A structural scan runs first: it pairs parentheses (so an unclosed `(` is reported where it
//! opens, not at the end of the file) and bounds the nesting depth (so a formula nested 100,000
//! deep is an error, not a stack overflow). Then the pest grammar in `grammar.pest` parses, and
//! the pairs are converted into AST nodes with their spans.

use crate::ast::*;
use crate::diagnostic::{Diagnostic, DiagnosticKind};
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest::Parser as _;

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct PddlParser;

/// The deepest parenthesis nesting the parser accepts; real domains stay below 30. The limit keeps
/// the recursive descent (and the checker and printer after it) within a thread's stack.
pub const MAX_NESTING: usize = 256;

type Result<T> = std::result::Result<T, Diagnostic>;

/// Parses a domain or a problem, whichever the text holds.
///
/// ```
/// use apf_pddl::{parse, PddlFile};
/// let file = parse("(define (problem p) (:domain d) (:init (at a)) (:goal (at b)))").unwrap();
/// assert!(matches!(file, PddlFile::Problem(_)));
/// ```
pub fn parse(text: &str) -> Result<PddlFile> {
    // pest's recursive descent needs about 8 KiB of stack per nesting level in debug builds;
    // on a small thread stack, run it on a fresh segment rather than overflow.
    stacker::maybe_grow(PARSER_STACK_RED_ZONE, PARSER_STACK, || {
        let top = parse_rule(text, Rule::pddl_file)?;
        Ok(match top.as_rule() {
            Rule::domain => PddlFile::Domain(domain(top)?),
            _ => PddlFile::Problem(problem(top)?),
        })
    })
}

/// Stack the parser wants left before it starts; less, and it runs on a new segment.
const PARSER_STACK_RED_ZONE: usize = 4 << 20;
/// Size of that segment.
const PARSER_STACK: usize = 16 << 20;

/// Parses a domain; a problem is an error.
///
/// ```
/// let domain = apf_pddl::parse_domain("(define (domain d) (:predicates (p ?x)))").unwrap();
/// assert_eq!(domain.predicates[0].name.as_str(), "p");
/// ```
pub fn parse_domain(text: &str) -> Result<Domain> {
    match parse(text)? {
        PddlFile::Domain(domain) => Ok(domain),
        PddlFile::Problem(problem) => Err(wrong_kind("domain", "problem", problem.span)),
    }
}

/// Parses a problem; a domain is an error.
pub fn parse_problem(text: &str) -> Result<Problem> {
    match parse(text)? {
        PddlFile::Problem(problem) => Ok(problem),
        PddlFile::Domain(domain) => Err(wrong_kind("problem", "domain", domain.span)),
    }
}

fn wrong_kind(expected: &str, found: &str, span: Span) -> Diagnostic {
    let head = Span::new(span.start, span.start + 1);
    Diagnostic::error(
        DiagnosticKind::WrongFileKind {
            expected: expected.into(),
            found: found.into(),
        },
        head,
        format!("this defines a {found}"),
    )
}

fn parse_rule(text: &str, rule: Rule) -> Result<Pair<'_, Rule>> {
    scan_structure(text)?;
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

/// Pairs parentheses and bounds their depth, skipping comments.
fn scan_structure(text: &str) -> Result<()> {
    let bytes = text.as_bytes();
    let mut open: Vec<usize> = Vec::new();
    let mut saw_content = false;
    let mut index = 0;
    while index < bytes.len() {
        match bytes[index] {
            b';' => {
                while index < bytes.len() && bytes[index] != b'\n' {
                    index += 1;
                }
                continue;
            }
            b'(' => {
                open.push(index);
                if open.len() > MAX_NESTING {
                    return Err(Diagnostic::error(
                        DiagnosticKind::TooDeep { limit: MAX_NESTING },
                        Span::new(index, index + 1),
                        format!("this `(` is at depth {}", open.len()),
                    )
                    .with_help("PDDL this deep is almost certainly generated wrongly"));
                }
            }
            b')' => {
                if open.pop().is_none() {
                    return Err(Diagnostic::error(
                        DiagnosticKind::UnmatchedParenthesis,
                        Span::new(index, index + 1),
                        "this `)` has no matching `(`",
                    ));
                }
            }
            b':' if index == 0
                || bytes[index - 1] == b'('
                || bytes[index - 1].is_ascii_whitespace() =>
            {
                let keyword_end = bytes[index + 1..]
                    .iter()
                    .position(|b| !(b.is_ascii_alphanumeric() || *b == b'-' || *b == b'_'))
                    .map_or(bytes.len(), |length| index + 1 + length);
                check_keyword_depth(text, index, keyword_end, &open)?;
            }
            byte if !byte.is_ascii_whitespace() => {}
            _ => {
                index += 1;
                continue;
            }
        }
        saw_content = true;
        index += 1;
    }
    if let Some(&innermost) = open.last() {
        let mut diagnostic = Diagnostic::error(
            DiagnosticKind::UnclosedParenthesis,
            Span::new(innermost, innermost + 1),
            "this `(` is never closed",
        );
        if open.len() > 1 {
            diagnostic = diagnostic.with_help(format!(
                "{} parentheses are still open at the end of the file; a `)` is missing inside this one or before",
                open.len()
            ));
        }
        return Err(diagnostic);
    }
    if !saw_content {
        return Err(Diagnostic::error(
            DiagnosticKind::Empty,
            Span::new(text.len(), text.len()),
            "expected `(define (domain ...))` or `(define (problem ...))`",
        ));
    }
    Ok(())
}

/// A section keyword sits at a fixed depth: `(:action` opens depth 2 inside `(define`, and
/// `:parameters`/`:precondition`/`:effect` sit at depth 2 inside the action. Found deeper, the
/// parenthesis opened at that depth was never closed; naming it beats "unclosed `(define`".
fn check_keyword_depth(text: &str, start: usize, end: usize, open: &[usize]) -> Result<()> {
    const SECTIONS: &[&str] = &[
        "requirements",
        "types",
        "constants",
        "predicates",
        "functions",
        "derived",
        "action",
        "domain",
        "objects",
        "init",
        "goal",
        "metric",
    ];
    const ACTION_PARTS: &[&str] = &["parameters", "precondition", "effect"];
    let keyword = text[start + 1..end].to_ascii_lowercase();
    let opens_section = start > 0 && text.as_bytes()[start - 1] == b'(';
    // Depth counted without the section's own parenthesis.
    let depth = open.len() - usize::from(opens_section);
    let expected = if opens_section && SECTIONS.contains(&keyword.as_str()) {
        1
    } else if !opens_section && ACTION_PARTS.contains(&keyword.as_str()) {
        2
    } else {
        return Ok(());
    };
    if depth <= expected {
        return Ok(());
    }
    let culprit = open[expected];
    Err(Diagnostic::error(
        DiagnosticKind::UnclosedParenthesis,
        Span::new(culprit, culprit + 1),
        format!("this `(` is not closed before `:{keyword}`"),
    )
    .with_related(
        Span::new(start, end),
        format!("`:{keyword}` cannot appear inside it"),
    ))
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
    let text = pair.as_str();
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(Diagnostic::error(
            DiagnosticKind::NumberOutOfRange(text.to_string()),
            span(&pair),
            "expected a finite number",
        )),
    }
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
