//! Semantic checks of parsed domains and problems.
//!
//! The parser accepts anything that follows PDDL's grammar; the checker finds what a planner
//! would trip over: undeclared predicates, types, objects, constants, functions and variables;
//! wrong arities; arguments of the wrong type; duplicate definitions; unknown requirements; a
//! problem naming another domain. A construct used without declaring its requirement (`not` in a
//! precondition without `:negative-preconditions`) is a warning, as Fast Downward tolerates it;
//! it is reported once per construct and file.
//!
//! Types: a constant or object argument must be of the parameter's type or a subtype. A
//! variable argument must merely be able to denote such an object (its type and the
//! parameter's type overlap), because `(forall (?x - object) (when (p ?x) ...))` is good PDDL even
//! when `p` takes a subtype. A parent named in `(:types a - b)` need not be declared on its own.

use crate::ast::*;
use crate::diagnostic::{Diagnostic, DiagnosticKind};
use crate::hierarchy::TypeHierarchy;
// Keys are short names looked up per argument; FxHash is several times cheaper than SipHash
// there, and no key comes from an adversary who could exploit its collisions.
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// Checks a domain on its own. Errors and warnings come in source order.
///
/// ```
/// let domain = apf_pddl::parse_domain(
///     "(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (q ?x)))",
/// ).unwrap();
/// let diagnostics = apf_pddl::check_domain(&domain);
/// assert_eq!(diagnostics[0].kind.to_string(), "undeclared predicate `q`");
/// ```
pub fn check_domain(domain: &Domain) -> Vec<Diagnostic> {
    let mut checker = Checker::new(domain);
    checker.report_declaration_faults();
    checker.check_domain_bodies();
    checker.finish()
}

/// Checks a problem against its domain. Only faults of the problem are reported (check the domain
/// with [`check_domain`]); every span points into the problem's text. A problem that names another
/// domain gets that one error and no more, since every name would look undeclared.
pub fn check_problem(domain: &Domain, problem: &Problem) -> Vec<Diagnostic> {
    let mut checker = Checker::new(domain);
    checker.check_problem(problem);
    checker.finish()
}

/// A type as the set of named types it stands for (`either` is a union), borrowed from the AST.
type TypeSet<'a> = &'a [Name];

fn type_set(ty: &Type) -> TypeSet<'_> {
    ty.names()
}

/// Where a formula appears: a precondition-like context or an effect condition.
#[derive(Clone, Copy)]
struct Scope<'s, 'a> {
    variables: &'s [(&'a str, TypeSet<'a>)],
}

struct Checker<'a> {
    domain: &'a Domain,
    diagnostics: Vec<Diagnostic>,
    /// The declared types and their parents, for subtype questions at any depth.
    types: TypeHierarchy<'a>,
    /// Name comparisons left for did-you-mean suggestions (see [`closest`]).
    suggestions: usize,
    predicates: HashMap<&'a str, &'a PredicateDeclaration>,
    functions: HashMap<&'a str, &'a FunctionDeclaration>,
    /// Constants of the domain, then objects of the problem being checked.
    objects: HashMap<&'a str, TypeSet<'a>>,
    derived: HashSet<&'a str>,
    /// Names of the domain's constants.
    constants: HashSet<&'a str>,
    requirements: HashSet<Requirement>,
    /// Requirements already warned about as missing: one warning each is enough.
    warned: HashSet<Requirement>,
    /// Whether a problem is being checked (names are then objects or constants).
    in_problem: bool,
}

impl<'a> Checker<'a> {
    fn new(domain: &'a Domain) -> Self {
        let types = TypeHierarchy::new(&domain.type_parents());
        let mut checker = Checker {
            domain,
            diagnostics: Vec::new(),
            types,
            suggestions: SUGGESTION_BUDGET,
            predicates: HashMap::default(),
            functions: HashMap::default(),
            objects: HashMap::default(),
            derived: domain
                .derived
                .iter()
                .map(|d| d.predicate.as_str())
                .collect(),
            constants: domain.constants.iter().map(|c| c.item.as_str()).collect(),
            requirements: HashSet::default(),
            warned: HashSet::default(),
            in_problem: false,
        };
        for predicate in &domain.predicates {
            checker
                .predicates
                .entry(predicate.name.as_str())
                .or_insert(predicate);
        }
        for function in &domain.functions {
            checker
                .functions
                .entry(function.name.as_str())
                .or_insert(function);
        }
        for constant in &domain.constants {
            checker
                .objects
                .entry(constant.item.as_str())
                .or_insert_with(|| type_set(&constant.ty));
        }
        checker.add_requirements(&domain.requirements);
        checker
    }

    fn finish(mut self) -> Vec<Diagnostic> {
        self.diagnostics.sort_by_key(|d| d.span.start);
        self.diagnostics
    }

    fn push(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    fn add_requirements(&mut self, requirements: &[RequirementDecl]) {
        for flag in requirements {
            self.requirements.extend(flag.requirement.implied());
        }
    }

    fn check_requirement_flags(&mut self, requirements: &[RequirementDecl]) {
        let mut seen: HashMap<&Requirement, Span> = HashMap::default();
        for flag in requirements {
            match &flag.requirement {
                Requirement::Unknown(text) => {
                    let known: Vec<String> = Requirement::all_known()
                        .map(|r| r.keyword().to_string())
                        .collect();
                    let mut diagnostic = Diagnostic::error(
                        DiagnosticKind::UnknownRequirement(text.clone()),
                        flag.span,
                        "expected a requirement PDDL defines",
                    );
                    if let Some(suggestion) = closest(
                        text,
                        known.iter().map(String::as_str),
                        &mut self.suggestions,
                    ) {
                        diagnostic = diagnostic.with_help(format!("did you mean `:{suggestion}`?"));
                    }
                    self.push(diagnostic);
                }
                known if !known.is_supported() => self.push(Diagnostic::warning(
                    DiagnosticKind::UnsupportedRequirement(known.keyword().to_string()),
                    flag.span,
                    "apf reads this file but will not plan with this requirement",
                )),
                _ => {}
            }
            if let Some(first) = seen.insert(&flag.requirement, flag.span) {
                self.push(
                    Diagnostic::warning(
                        DiagnosticKind::Duplicate {
                            what: "requirement".into(),
                            name: flag.requirement.to_string(),
                        },
                        flag.span,
                        "already declared",
                    )
                    .with_related(first, "first declared here"),
                );
            }
        }
    }

    /// Warns, at its first use, when `requirement` is not declared.
    fn require(&mut self, requirement: Requirement, construct: &'static str, span: Span) {
        if self.requirements.contains(&requirement) || !self.warned.insert(requirement.clone()) {
            return;
        }
        self.push(
            Diagnostic::warning(
                DiagnosticKind::MissingRequirement {
                    construct: construct.into(),
                    requirement: requirement.keyword().into(),
                },
                span,
                format!("this needs `{requirement}`"),
            )
            .with_help(format!("add `{requirement}` to `(:requirements ...)`")),
        );
    }

    fn report_declaration_faults(&mut self) {
        let domain = self.domain;
        self.check_requirement_flags(&domain.requirements);
        if let Some(first) = domain.types.first() {
            self.require(Requirement::Typing, "a type declaration", first.item.span);
        }
        self.check_type_declarations();
        self.check_typed_names(&domain.constants, "constant");
        let mut seen = HashMap::default();
        for predicate in &domain.predicates {
            self.check_unique("predicate", &predicate.name, &mut seen);
            self.check_parameters(&predicate.parameters, false);
        }
        let mut seen = HashMap::default();
        for function in &domain.functions {
            if function.name.as_str() != "total-cost"
                && !self.requirements.contains(&Requirement::ActionCosts)
            {
                self.require(
                    Requirement::NumericFluents,
                    "a numeric function",
                    function.name.span,
                );
            } else if !self.requirements.contains(&Requirement::NumericFluents) {
                self.require(
                    Requirement::ActionCosts,
                    "a cost function",
                    function.name.span,
                );
            }
            self.check_unique("function", &function.name, &mut seen);
            self.check_parameters(&function.parameters, false);
        }
        let mut seen = HashMap::default();
        for action in &domain.actions {
            self.check_unique("action", &action.name, &mut seen);
        }
    }

    fn check_unique<'n>(&mut self, what: &str, name: &'n Name, seen: &mut HashMap<&'n str, Span>) {
        if let Some(first) = seen.insert(name.as_str(), name.span) {
            self.push(
                Diagnostic::error(
                    DiagnosticKind::Duplicate {
                        what: what.into(),
                        name: name.text.clone(),
                    },
                    name.span,
                    format!("{} {what} of this name is already defined", article(what)),
                )
                .with_related(first, "first defined here"),
            );
        }
    }

    /// A type declared twice (storage's `area - object` and `area crate - surface`) is a
    /// warning, not an error: Fast Downward and VAL accept it, and Fast Downward makes the type
    /// a subtype of every parent it is given, which is what [`Domain::type_parents`] does too.
    fn check_type_redeclared<'n>(&mut self, name: &'n Name, seen: &mut HashMap<&'n str, Span>) {
        let Some(first) = seen.insert(name.as_str(), name.span) else {
            return;
        };
        let parents: Vec<&str> = self
            .domain
            .type_parents()
            .get(name.as_str())
            .map(|parents| parents.to_vec())
            .unwrap_or_default();
        self.push(
            Diagnostic::warning(
                DiagnosticKind::Duplicate {
                    what: "type".into(),
                    name: name.text.clone(),
                },
                name.span,
                "a type of this name is already declared",
            )
            .with_related(first, "first declared here")
            .with_help(format!(
                "as in Fast Downward, `{}` is a subtype of every parent it is given: {}",
                name.text,
                parents.join(", ")
            )),
        );
    }

    fn check_type_declarations(&mut self) {
        let domain = self.domain;
        let mut seen = HashMap::default();
        for declared in &domain.types {
            if declared.item.as_str() != "object" {
                self.check_type_redeclared(&declared.item, &mut seen);
            }
            if self.types.on_cycle(declared.item.as_str()) {
                self.push(Diagnostic::error(
                    DiagnosticKind::TypeCycle(declared.item.text.clone()),
                    declared.item.span,
                    "the chain of parent types leads back here",
                ));
            }
        }
    }

    /// Whether named type `sub` is `sup` or one of its descendants.
    fn is_subtype(&self, sub: &str, sup: &str) -> bool {
        sub == sup || sup == "object" || self.types.reaches(sub, sup)
    }

    fn check_type(&mut self, ty: &Type) {
        for name in ty.names() {
            if !self.types.contains(name.as_str()) {
                let mut diagnostic = Diagnostic::error(
                    DiagnosticKind::UndeclaredType(name.text.clone()),
                    name.span,
                    "expected a type declared in `(:types ...)`",
                );
                let known = self.types.names();
                if let Some(suggestion) = closest(name.as_str(), known, &mut self.suggestions) {
                    diagnostic = diagnostic.with_help(format!("did you mean `{suggestion}`?"));
                }
                self.push(diagnostic);
            } else if !ty.is_object() {
                self.require(Requirement::Typing, "a typed list", name.span);
            }
        }
    }

    fn check_typed_names(&mut self, list: &[TypedName], what: &str) {
        let mut seen = HashMap::default();
        for typed in list {
            self.check_unique(what, &typed.item, &mut seen);
            self.check_type(&typed.ty);
        }
    }

    /// Checks a list of bound variables. In a predicate or function declaration the names only
    /// document the arguments, so a repeated name (as in IPC logistics' `(in ?obj ?obj)`) is merely
    /// a warning; where the variables are bound, it is an error.
    fn check_parameters(&mut self, parameters: &[TypedVariable], binds: bool) {
        let mut seen: HashMap<&str, Span> = HashMap::default();
        for parameter in parameters {
            if let Some(first) = seen.insert(parameter.item.name.as_str(), parameter.item.span) {
                let report = if binds {
                    Diagnostic::error
                } else {
                    Diagnostic::warning
                };
                self.push(
                    report(
                        DiagnosticKind::Duplicate {
                            what: "variable".into(),
                            name: format!("?{}", parameter.item.name),
                        },
                        parameter.item.span,
                        "this variable is already bound in the same list",
                    )
                    .with_related(first, "first bound here"),
                );
            }
            self.check_type(&parameter.ty);
        }
    }

    fn check_domain_bodies(&mut self) {
        let domain = self.domain;
        let effect_predicates: HashSet<&str> = domain
            .actions
            .iter()
            .filter_map(|action| action.effect.as_ref())
            .flat_map(changed_predicates)
            .collect();
        for derived in &domain.derived {
            self.require(
                Requirement::DerivedPredicates,
                "a derived predicate",
                derived.span,
            );
            self.check_parameters(&derived.parameters, true);
            match self.predicates.get(derived.predicate.as_str()).copied() {
                None => self.undeclared_predicate(&derived.predicate),
                Some(declaration) if declaration.parameters.len() != derived.parameters.len() => {
                    self.push(arity_error(
                        &derived.predicate,
                        declaration.parameters.len(),
                        derived.parameters.len(),
                        derived.predicate.span,
                    ))
                }
                Some(_) => {}
            }
            if effect_predicates.contains(derived.predicate.as_str()) {
                self.push(Diagnostic::error(
                    DiagnosticKind::DerivedInEffect(derived.predicate.text.clone()),
                    derived.predicate.span,
                    "derived predicates are computed, never set by actions",
                ));
            }
            let scope = bind(&[], &derived.parameters);
            self.check_formula(&derived.formula, Scope { variables: &scope });
        }
        for action in &domain.actions {
            self.check_parameters(&action.parameters, true);
            let scope = bind(&[], &action.parameters);
            let scope = Scope { variables: &scope };
            if let Some(precondition) = &action.precondition {
                self.check_formula(precondition, scope);
            }
            if let Some(effect) = &action.effect {
                self.check_effect(effect, scope);
            }
        }
    }

    fn undeclared_predicate(&mut self, name: &Name) {
        let mut diagnostic = Diagnostic::error(
            DiagnosticKind::UndeclaredPredicate(name.text.clone()),
            name.span,
            "expected a predicate declared in `(:predicates ...)`",
        );
        let known = self.predicates.keys().copied();
        if let Some(suggestion) = closest(name.as_str(), known, &mut self.suggestions) {
            diagnostic = diagnostic.with_help(format!("did you mean `{suggestion}`?"));
        }
        self.push(diagnostic);
    }

    fn check_formula(&mut self, formula: &'a Formula, scope: Scope<'_, 'a>) {
        match formula {
            Formula::Atom(atom) => self.check_atom(atom, scope),
            Formula::Equality { left, right, span } => {
                self.require(Requirement::Equality, "an equality `=`", *span);
                self.term_type(left, scope);
                self.term_type(right, scope);
            }
            Formula::Not { formula, span } => {
                self.require(
                    Requirement::NegativePreconditions,
                    "a negative condition `not`",
                    *span,
                );
                self.check_formula(formula, scope);
            }
            Formula::And { formulas, .. } => {
                for formula in formulas {
                    self.check_formula(formula, scope);
                }
            }
            Formula::Or { formulas, span } => {
                self.require(
                    Requirement::DisjunctivePreconditions,
                    "a disjunction `or`",
                    *span,
                );
                for formula in formulas {
                    self.check_formula(formula, scope);
                }
            }
            Formula::Imply {
                condition,
                consequence,
                span,
            } => {
                self.require(
                    Requirement::DisjunctivePreconditions,
                    "an implication `imply`",
                    *span,
                );
                self.check_formula(condition, scope);
                self.check_formula(consequence, scope);
            }
            Formula::Exists {
                variables,
                formula,
                span,
            } => {
                self.require(
                    Requirement::ExistentialPreconditions,
                    "an existential `exists`",
                    *span,
                );
                self.check_quantified(variables, scope, |checker, inner| {
                    checker.check_formula(formula, inner)
                });
            }
            Formula::Forall {
                variables,
                formula,
                span,
            } => {
                self.require(
                    Requirement::UniversalPreconditions,
                    "a universal `forall` condition",
                    *span,
                );
                self.check_quantified(variables, scope, |checker, inner| {
                    checker.check_formula(formula, inner)
                });
            }
        }
    }

    fn check_quantified(
        &mut self,
        variables: &'a [TypedVariable],
        scope: Scope<'_, 'a>,
        body: impl FnOnce(&mut Self, Scope<'_, 'a>),
    ) {
        self.check_parameters(variables, true);
        let inner = bind(scope.variables, variables);
        body(self, Scope { variables: &inner });
    }

    fn check_effect(&mut self, effect: &'a Effect, scope: Scope<'_, 'a>) {
        match effect {
            Effect::And { effects, .. } => {
                for effect in effects {
                    self.check_effect(effect, scope);
                }
            }
            Effect::Add(atom) | Effect::Delete { atom, .. } => self.check_atom(atom, scope),
            Effect::Forall {
                variables,
                effect,
                span,
            } => {
                self.require(
                    Requirement::ConditionalEffects,
                    "a universal `forall` effect",
                    *span,
                );
                self.check_quantified(variables, scope, |checker, inner| {
                    checker.check_effect(effect, inner)
                });
            }
            Effect::When {
                condition,
                effect,
                span,
            } => {
                self.require(
                    Requirement::ConditionalEffects,
                    "a conditional effect `when`",
                    *span,
                );
                self.check_formula(condition, scope);
                self.check_effect(effect, scope);
            }
            Effect::Increase {
                function,
                amount,
                span,
            } => {
                if function.function.as_str() == "total-cost" {
                    if !self.requirements.contains(&Requirement::NumericFluents) {
                        self.require(Requirement::ActionCosts, "an action cost", *span);
                    }
                } else {
                    self.require(Requirement::NumericFluents, "a numeric effect", *span);
                }
                self.check_function_term(function, scope);
                self.check_numeric(amount, scope);
            }
        }
    }

    fn check_numeric(&mut self, expression: &'a NumericExpression, scope: Scope<'_, 'a>) {
        match expression {
            NumericExpression::Number { .. } => {}
            NumericExpression::Function(term) => self.check_function_term(term, scope),
            NumericExpression::Operation { left, right, .. } => {
                self.check_numeric(left, scope);
                self.check_numeric(right, scope);
            }
        }
    }

    fn check_function_term(&mut self, term: &'a FunctionTerm, scope: Scope<'_, 'a>) {
        let Some(declaration) = self.functions.get(term.function.as_str()).copied() else {
            let mut diagnostic = Diagnostic::error(
                DiagnosticKind::UndeclaredFunction(term.function.text.clone()),
                term.function.span,
                "expected a function declared in `(:functions ...)`",
            );
            let known = self.functions.keys().copied();
            if let Some(suggestion) = closest(term.function.as_str(), known, &mut self.suggestions)
            {
                diagnostic = diagnostic.with_help(format!("did you mean `{suggestion}`?"));
            }
            self.push(diagnostic);
            for arg in &term.args {
                self.term_type(arg, scope);
            }
            return;
        };
        self.check_arguments(
            &term.function,
            &declaration.parameters,
            &term.args,
            term.span,
            scope,
        );
    }

    fn check_atom(&mut self, atom: &'a Atom, scope: Scope<'_, 'a>) {
        let Some(declaration) = self.predicates.get(atom.predicate.as_str()).copied() else {
            self.undeclared_predicate(&atom.predicate);
            for arg in &atom.args {
                self.term_type(arg, scope);
            }
            return;
        };
        self.check_arguments(
            &atom.predicate,
            &declaration.parameters,
            &atom.args,
            atom.span,
            scope,
        );
    }

    fn check_arguments(
        &mut self,
        head: &Name,
        parameters: &'a [TypedVariable],
        args: &[Term],
        span: Span,
        scope: Scope<'_, 'a>,
    ) {
        if parameters.len() != args.len() {
            self.push(arity_error(head, parameters.len(), args.len(), span));
        }
        for (arg, parameter) in args.iter().zip(parameters) {
            let Some(found) = self.term_type(arg, scope) else {
                continue;
            };
            let expected = type_set(&parameter.ty);
            let fits = match arg {
                Term::Constant(_) => self.fits(found, expected),
                Term::Variable(_) => self.overlaps(found, expected),
            };
            if !fits {
                self.push(type_error(
                    &arg.to_string(),
                    &parameter.ty,
                    found,
                    arg.span(),
                    head,
                ));
            }
        }
        for arg in args.iter().skip(parameters.len()) {
            self.term_type(arg, scope);
        }
    }

    /// Whether every type is declared; an undeclared one is already reported, and checking
    /// arguments against it would only repeat that error.
    fn all_declared(&self, types: &[Name]) -> bool {
        types.iter().all(|ty| self.types.contains(ty.as_str()))
    }

    /// Every type in `found` is a subtype of some type in `expected`.
    fn fits(&self, found: &[Name], expected: &[Name]) -> bool {
        !self.all_declared(found)
            || !self.all_declared(expected)
            || found.iter().all(|f| {
                expected
                    .iter()
                    .any(|e| self.is_subtype(f.as_str(), e.as_str()))
            })
    }

    /// Some object could be of both types.
    fn overlaps(&self, found: &[Name], expected: &[Name]) -> bool {
        !self.all_declared(found)
            || !self.all_declared(expected)
            || found.iter().any(|f| {
                expected.iter().any(|e| {
                    self.is_subtype(f.as_str(), e.as_str())
                        || self.is_subtype(e.as_str(), f.as_str())
                })
            })
    }

    /// The type of a term, or `None` (after reporting it) when it is not declared or bound.
    fn term_type(&mut self, term: &Term, scope: Scope<'_, 'a>) -> Option<TypeSet<'a>> {
        match term {
            Term::Variable(variable) => {
                let bound = scope
                    .variables
                    .iter()
                    .rev()
                    .find(|(name, _)| *name == variable.name);
                match bound {
                    Some((_, ty)) => Some(*ty),
                    None => {
                        self.push(
                            Diagnostic::error(
                                DiagnosticKind::FreeVariable(variable.name.clone()),
                                variable.span,
                                "expected a variable bound by `:parameters` or a quantifier",
                            )
                            .with_help(format!(
                                "declare `?{}` in the action's parameters or quantify it with `forall`/`exists`",
                                variable.name
                            )),
                        );
                        None
                    }
                }
            }
            Term::Constant(name) => {
                let what = if self.in_problem {
                    "object or constant"
                } else {
                    "constant"
                };
                self.object_type(name, what)
            }
        }
    }

    fn object_type(&mut self, name: &Name, what: &str) -> Option<TypeSet<'a>> {
        if let Some(ty) = self.objects.get(name.as_str()) {
            return Some(*ty);
        }
        let mut diagnostic = Diagnostic::error(
            DiagnosticKind::UndeclaredObject {
                what: what.into(),
                name: name.text.clone(),
            },
            name.span,
            if what == "constant" {
                "expected a constant declared in `(:constants ...)` or a `?variable`"
            } else {
                "expected an object of `(:objects ...)` or a domain constant"
            },
        );
        let known = self.objects.keys().copied();
        if let Some(suggestion) = closest(name.as_str(), known, &mut self.suggestions) {
            diagnostic = diagnostic.with_help(format!("did you mean `{suggestion}`?"));
        }
        self.push(diagnostic);
        None
    }

    fn check_problem(&mut self, problem: &'a Problem) {
        let domain = self.domain;
        if problem.domain.as_str() != domain.name.as_str() {
            // Checked against another domain, every name would be "undeclared": say only this.
            self.push(Diagnostic::error(
                DiagnosticKind::DomainMismatch {
                    expected: domain.name.text.clone(),
                    found: problem.domain.text.clone(),
                },
                problem.domain.span,
                format!("expected `{}`", domain.name.text),
            ));
            return;
        }
        self.check_requirement_flags(&problem.requirements);
        self.add_requirements(&problem.requirements);
        self.in_problem = true;
        self.check_typed_names(&problem.objects, "object");
        for object in &problem.objects {
            let name = object.item.as_str();
            if self.constants.contains(name) {
                self.push(Diagnostic::warning(
                    DiagnosticKind::Duplicate {
                        what: "object".into(),
                        name: name.to_string(),
                    },
                    object.item.span,
                    "the domain already declares this as a constant",
                ));
            } else {
                self.objects
                    .entry(name)
                    .or_insert_with(|| type_set(&object.ty));
            }
        }
        for element in &problem.init {
            match element {
                InitElement::Atom(atom) | InitElement::NegatedAtom { atom, .. } => {
                    if self.derived.contains(atom.predicate.as_str()) {
                        self.push(Diagnostic::error(
                            DiagnosticKind::DerivedInInit(atom.predicate.text.clone()),
                            atom.span,
                            "derived predicates are computed from the other facts",
                        ));
                    }
                    match self.predicates.get(atom.predicate.as_str()).copied() {
                        None => self.undeclared_predicate(&atom.predicate),
                        Some(declaration) => self.check_ground_arguments(
                            &atom.predicate,
                            &declaration.parameters,
                            &atom.args,
                            atom.span,
                        ),
                    }
                }
                InitElement::Assign { function, span, .. } => {
                    match self.functions.get(function.function.as_str()).copied() {
                        None => self.push(Diagnostic::error(
                            DiagnosticKind::UndeclaredFunction(function.function.text.clone()),
                            function.function.span,
                            "expected a function declared in the domain's `(:functions ...)`",
                        )),
                        Some(declaration) => self.check_ground_arguments(
                            &function.function,
                            &declaration.parameters,
                            &function.args,
                            *span,
                        ),
                    }
                }
            }
        }
        self.check_formula(&problem.goal, Scope { variables: &[] });
        if let Some(metric) = &problem.metric {
            self.check_numeric(&metric.expression, Scope { variables: &[] });
        }
    }

    fn check_ground_arguments(
        &mut self,
        head: &Name,
        parameters: &'a [TypedVariable],
        args: &[Name],
        span: Span,
    ) {
        if parameters.len() != args.len() {
            self.push(arity_error(head, parameters.len(), args.len(), span));
        }
        for (index, arg) in args.iter().enumerate() {
            let Some(found) = self.object_type(arg, "object or constant") else {
                continue;
            };
            if let Some(parameter) = parameters.get(index) {
                if !self.fits(found, type_set(&parameter.ty)) {
                    self.push(type_error(&arg.text, &parameter.ty, found, arg.span, head));
                }
            }
        }
    }
}

/// The scope `outer` extended with `variables`.
fn bind<'a>(
    outer: &[(&'a str, TypeSet<'a>)],
    variables: &'a [TypedVariable],
) -> Vec<(&'a str, TypeSet<'a>)> {
    outer
        .iter()
        .cloned()
        .chain(
            variables
                .iter()
                .map(|v| (v.item.name.as_str(), type_set(&v.ty))),
        )
        .collect()
}

/// Predicates an effect adds or deletes.
fn changed_predicates(effect: &Effect) -> Vec<&str> {
    match effect {
        Effect::And { effects, .. } => effects.iter().flat_map(changed_predicates).collect(),
        Effect::Add(atom) | Effect::Delete { atom, .. } => vec![atom.predicate.as_str()],
        Effect::Forall { effect, .. } | Effect::When { effect, .. } => changed_predicates(effect),
        Effect::Increase { .. } => Vec::new(),
    }
}

fn arity_error(head: &Name, expected: usize, found: usize, span: Span) -> Diagnostic {
    Diagnostic::error(
        DiagnosticKind::WrongArity {
            name: head.text.clone(),
            expected,
            found,
        },
        span,
        format!(
            "expected {expected} argument{}",
            if expected == 1 { "" } else { "s" }
        ),
    )
}

fn type_error(
    argument: &str,
    expected: &Type,
    found: &[Name],
    span: Span,
    head: &Name,
) -> Diagnostic {
    let found = match found {
        [one] => one.text.clone(),
        many => format!(
            "(either {})",
            many.iter().map(Name::as_str).collect::<Vec<_>>().join(" ")
        ),
    };
    Diagnostic::error(
        DiagnosticKind::WrongType {
            argument: argument.into(),
            expected: expected.to_string(),
            found,
        },
        span,
        format!("expected a `{expected}` here, as `{head}` declares"),
    )
}

/// "a" or "an", as English wants before `word`.
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// How many name comparisons one check may spend on did-you-mean suggestions: a file with
/// 100,000 misspelt names among 100,000 declared ones would otherwise take 10^10 comparisons,
/// and nobody reads past the first few suggestions.
const SUGGESTION_BUDGET: usize = 200_000;

/// Names longer than this get no suggestion: edit distance costs the product of the lengths.
const MAX_SUGGESTED_NAME: usize = 64;

/// The known name closest to `name`, if one is close enough to be a likely typo. Each call takes
/// as many comparisons from `budget` as there are known names, or, when fewer are left, makes
/// none: so which diagnostics get suggestions depends on their order only, not on hashing.
fn closest<'k>(
    name: &str,
    known: impl ExactSizeIterator<Item = &'k str>,
    budget: &mut usize,
) -> Option<&'k str> {
    if name.len() > MAX_SUGGESTED_NAME || known.len() > *budget {
        return None;
    }
    *budget -= known.len();
    known
        .filter(|candidate| {
            let limit = (name.len().max(candidate.len()) / 3).max(1);
            candidate.len() <= 2 * MAX_SUGGESTED_NAME
                && candidate.len().abs_diff(name.len()) <= limit
        })
        .map(|candidate| (strsim::damerau_levenshtein(name, candidate), candidate))
        .filter(|(distance, candidate)| *distance <= (name.len().max(candidate.len()) / 3).max(1))
        .min()
        .map(|(_, candidate)| candidate)
}
