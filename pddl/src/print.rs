//! AST → canonical, readable PDDL text.
//!
//! The printed text parses back to an equal AST (`parse(print(x)) == x`). Layout: one section
//! per line group, two-space indentation, a formula on one line when it fits in
//! [`LINE_WIDTH`] columns and broken at its operands otherwise, one initial fact per line.
//!
//! ```
//! let domain = apf_pddl::parse_domain(
//!     "(DEFINE (DOMAIN D) (:PREDICATES (P ?X - OBJECT)) (:ACTION A :PARAMETERS (?X) :EFFECT (P ?X)))",
//! ).unwrap();
//! assert_eq!(
//!     apf_pddl::print_domain(&domain),
//!     "(define (domain d)\n  (:predicates\n    (p ?x))\n  (:action a\n    :parameters (?x)\n    :effect (p ?x))\n)\n"
//! );
//! ```

use crate::ast::*;
use std::fmt::{self, Display, Write as _};

/// Width a formula may take on one line before the printer breaks it.
pub const LINE_WIDTH: usize = 100;

/// The canonical text of a domain.
pub fn print_domain(domain: &Domain) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "(define (domain {})", domain.name.text);
    print_requirements(&mut out, &domain.requirements);
    if !domain.types.is_empty() {
        let _ = writeln!(out, "  (:types {})", typed_list(&domain.types));
    }
    if !domain.constants.is_empty() {
        let _ = writeln!(out, "  (:constants {})", typed_list(&domain.constants));
    }
    if !domain.predicates.is_empty() {
        out.push_str("  (:predicates");
        for predicate in &domain.predicates {
            let _ = write!(
                out,
                "\n    {}",
                declaration(&predicate.name, &predicate.parameters)
            );
        }
        out.push_str(")\n");
    }
    if !domain.functions.is_empty() {
        out.push_str("  (:functions");
        for function in &domain.functions {
            let _ = write!(
                out,
                "\n    {} - number",
                declaration(&function.name, &function.parameters)
            );
        }
        out.push_str(")\n");
    }
    for derived in &domain.derived {
        let _ = write!(
            out,
            "  (:derived {}\n    ",
            declaration(&derived.predicate, &derived.parameters)
        );
        write_formula(&mut out, &derived.formula, 4);
        out.push_str(")\n");
    }
    for action in &domain.actions {
        let _ = write!(
            out,
            "  (:action {}\n    :parameters ({})",
            action.name.text,
            typed_list(&action.parameters)
        );
        if let Some(precondition) = &action.precondition {
            out.push_str("\n    :precondition ");
            write_formula(&mut out, precondition, 18);
        }
        if let Some(effect) = &action.effect {
            out.push_str("\n    :effect ");
            write_effect(&mut out, effect, 12);
        }
        out.push_str(")\n");
    }
    out.push_str(")\n");
    out
}

/// The canonical text of a problem.
pub fn print_problem(problem: &Problem) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "(define (problem {})", problem.name.text);
    let _ = writeln!(out, "  (:domain {})", problem.domain.text);
    print_requirements(&mut out, &problem.requirements);
    if !problem.objects.is_empty() {
        out.push_str("  (:objects");
        for group in type_groups(&problem.objects) {
            let _ = write!(
                out,
                "\n    {}",
                typed_group(group, is_last_group(&problem.objects, group))
            );
        }
        out.push_str(")\n");
    }
    out.push_str("  (:init");
    for element in &problem.init {
        let _ = write!(out, "\n    {element}");
    }
    out.push_str(")\n  (:goal ");
    write_formula(&mut out, &problem.goal, 9);
    out.push_str(")\n");
    if let Some(metric) = &problem.metric {
        let optimization = match metric.optimization {
            Optimization::Minimize => "minimize",
            Optimization::Maximize => "maximize",
        };
        let _ = writeln!(out, "  (:metric {optimization} {})", metric.expression);
    }
    out.push_str(")\n");
    out
}

/// The canonical text of a domain or problem.
pub fn print_file(file: &PddlFile) -> String {
    match file {
        PddlFile::Domain(domain) => print_domain(domain),
        PddlFile::Problem(problem) => print_problem(problem),
    }
}

fn print_requirements(out: &mut String, requirements: &[RequirementDecl]) {
    if requirements.is_empty() {
        return;
    }
    out.push_str("  (:requirements");
    for flag in requirements {
        let _ = write!(out, " {}", flag.requirement);
    }
    out.push_str(")\n");
}

fn declaration(name: &Name, parameters: &[TypedVariable]) -> String {
    if parameters.is_empty() {
        format!("({})", name.text)
    } else {
        format!("({} {})", name.text, typed_list(parameters))
    }
}

/// Maximal runs of consecutive items with the same type.
fn type_groups<T>(list: &[Typed<T>]) -> impl Iterator<Item = &[Typed<T>]> {
    list.chunk_by(|a, b| a.ty == b.ty)
}

fn is_last_group<T>(list: &[Typed<T>], group: &[Typed<T>]) -> bool {
    std::ptr::eq(group.as_ptr_range().end, list.as_ptr_range().end)
}

/// `a b - t`; the last group's `- object` is left implicit, as PDDL allows.
fn typed_group<T: Display>(group: &[Typed<T>], last: bool) -> String {
    let mut text = group
        .iter()
        .map(|typed| typed.item.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    if let Some(first) = group.first() {
        if !(last && first.ty.is_object()) {
            let _ = write!(text, " - {}", first.ty);
        }
    }
    text
}

fn typed_list<T: Display>(list: &[Typed<T>]) -> String {
    type_groups(list)
        .map(|group| typed_group(group, is_last_group(list, group)))
        .collect::<Vec<_>>()
        .join(" ")
}

fn write_formula(out: &mut String, formula: &Formula, indent: usize) {
    let flat = formula.to_string();
    if indent + flat.len() <= LINE_WIDTH {
        out.push_str(&flat);
        return;
    }
    let inner = indent + 2;
    match formula {
        Formula::And { formulas, .. } | Formula::Or { formulas, .. } if !formulas.is_empty() => {
            out.push_str(if matches!(formula, Formula::And { .. }) {
                "(and"
            } else {
                "(or"
            });
            for operand in formulas {
                newline(out, inner);
                write_formula(out, operand, inner);
            }
            out.push(')');
        }
        Formula::Not { formula, .. } => {
            out.push_str("(not ");
            write_formula(out, formula, indent + 5);
            out.push(')');
        }
        Formula::Imply {
            condition,
            consequence,
            ..
        } => {
            out.push_str("(imply");
            newline(out, inner);
            write_formula(out, condition, inner);
            newline(out, inner);
            write_formula(out, consequence, inner);
            out.push(')');
        }
        Formula::Exists {
            variables,
            formula: body,
            ..
        }
        | Formula::Forall {
            variables,
            formula: body,
            ..
        } => {
            let keyword = if matches!(formula, Formula::Exists { .. }) {
                "exists"
            } else {
                "forall"
            };
            let _ = write!(out, "({keyword} ({})", typed_list(variables));
            newline(out, inner);
            write_formula(out, body, inner);
            out.push(')');
        }
        _ => out.push_str(&flat),
    }
}

fn write_effect(out: &mut String, effect: &Effect, indent: usize) {
    let flat = effect.to_string();
    if indent + flat.len() <= LINE_WIDTH {
        out.push_str(&flat);
        return;
    }
    let inner = indent + 2;
    match effect {
        Effect::And { effects, .. } if !effects.is_empty() => {
            out.push_str("(and");
            for operand in effects {
                newline(out, inner);
                write_effect(out, operand, inner);
            }
            out.push(')');
        }
        Effect::Forall {
            variables, effect, ..
        } => {
            let _ = write!(out, "(forall ({})", typed_list(variables));
            newline(out, inner);
            write_effect(out, effect, inner);
            out.push(')');
        }
        Effect::When {
            condition, effect, ..
        } => {
            out.push_str("(when");
            newline(out, inner);
            write_formula(out, condition, inner);
            newline(out, inner);
            write_effect(out, effect, inner);
            out.push(')');
        }
        _ => out.push_str(&flat),
    }
}

fn newline(out: &mut String, indent: usize) {
    out.push('\n');
    out.extend(std::iter::repeat_n(' ', indent));
}

fn write_list<T: Display>(f: &mut fmt::Formatter<'_>, head: &str, items: &[T]) -> fmt::Result {
    write!(f, "({head}")?;
    for item in items {
        write!(f, " {item}")?;
    }
    f.write_str(")")
}

impl Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl Display for Variable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "?{}", self.name)
    }
}

impl Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Term::Constant(name) => name.fmt(f),
            Term::Variable(variable) => variable.fmt(f),
        }
    }
}

impl Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Type::Named(name) => name.fmt(f),
            Type::Either { types, .. } => write_list(f, "either", types),
        }
    }
}

impl<A: Display> Display for Atom<A> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_list(f, &self.predicate.text, &self.args)
    }
}

impl<A: Display> Display for FunctionTerm<A> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_list(f, &self.function.text, &self.args)
    }
}

impl Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Formula::Atom(atom) => atom.fmt(f),
            Formula::Equality { left, right, .. } => write!(f, "(= {left} {right})"),
            Formula::Not { formula, .. } => write!(f, "(not {formula})"),
            Formula::And { formulas, .. } => write_list(f, "and", formulas),
            Formula::Or { formulas, .. } => write_list(f, "or", formulas),
            Formula::Imply {
                condition,
                consequence,
                ..
            } => write!(f, "(imply {condition} {consequence})"),
            Formula::Exists {
                variables, formula, ..
            } => write!(f, "(exists ({}) {formula})", typed_list(variables)),
            Formula::Forall {
                variables, formula, ..
            } => write!(f, "(forall ({}) {formula})", typed_list(variables)),
        }
    }
}

impl Display for NumericExpression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NumericExpression::Number { value, .. } => write!(f, "{value}"),
            NumericExpression::Function(term) => term.fmt(f),
            NumericExpression::Operation {
                operator,
                left,
                right,
                ..
            } => write!(f, "({} {left} {right})", operator.symbol()),
        }
    }
}

impl Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Effect::And { effects, .. } => write_list(f, "and", effects),
            Effect::Add(atom) => atom.fmt(f),
            Effect::Delete { atom, .. } => write!(f, "(not {atom})"),
            Effect::Forall {
                variables, effect, ..
            } => write!(f, "(forall ({}) {effect})", typed_list(variables)),
            Effect::When {
                condition, effect, ..
            } => write!(f, "(when {condition} {effect})"),
            Effect::Increase {
                function, amount, ..
            } => write!(f, "(increase {function} {amount})"),
        }
    }
}

impl Display for InitElement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InitElement::Atom(atom) => atom.fmt(f),
            InitElement::NegatedAtom { atom, .. } => write!(f, "(not {atom})"),
            InitElement::Assign {
                function, value, ..
            } => write!(f, "(= {function} {value})"),
        }
    }
}

impl Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&print_domain(self))
    }
}

impl Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&print_problem(self))
    }
}
