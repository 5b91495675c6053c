//! The typed abstract syntax tree of PDDL domains and problems.
//!
//! Every node that a diagnostic may point at carries a [`Span`] into its source text. Spans are
//! bookkeeping, not meaning: two nodes that differ only in their spans compare equal, so a tree
//! built by hand equals the tree parsed from its printed form.
//!
//! Names are stored lower-cased, because PDDL names are case-insensitive. Untyped items of a typed
//! list (`?x ?y` in `(?x ?y - block ?z)`) carry the type `object`, as the standard says.
//!
//! ```
//! use apf_pddl::ast::{Atom, Formula, Name, Term, Variable};
//!
//! // (on ?x b) built by hand
//! let atom = Atom::new(Name::new("on"), vec![Term::Variable(Variable::new("x")), Term::Constant(Name::new("b"))]);
//! let goal = Formula::Atom(atom);
//! assert_eq!(goal.to_string(), "(on ?x b)");
//! ```

use serde::{Deserialize, Serialize};
use std::hash::{Hash, Hasher};

pub use crate::requirement::Requirement;

/// A byte range `start..end` in the source text a node was parsed from.
///
/// Hand-built nodes use [`Span::default`]. Spans never affect equality or hashing.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Span {
    /// Byte offset of the first byte.
    pub start: usize,
    /// Byte offset one past the last byte.
    pub end: usize,
}

impl Span {
    /// The span `start..end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

impl PartialEq for Span {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Eq for Span {}

impl Hash for Span {
    fn hash<H: Hasher>(&self, _: &mut H) {}
}

/// A name: of a domain, problem, type, object, constant, predicate, function or action.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Name {
    /// The lower-cased text.
    pub text: String,
    /// Where the name was written.
    pub span: Span,
}

impl Name {
    /// A hand-built name; the text is lower-cased.
    pub fn new(text: impl Into<String>) -> Self {
        Name {
            text: text.into().to_lowercase(),
            span: Span::default(),
        }
    }

    /// The name as a string slice.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

/// A variable `?name`; `name` is stored without the `?`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Variable {
    /// The lower-cased name without the leading `?`.
    pub name: String,
    /// Where the variable was written, `?` included.
    pub span: Span,
}

impl Variable {
    /// A hand-built variable named `?name` (pass the name without `?`).
    pub fn new(name: impl Into<String>) -> Self {
        Variable {
            name: name.into().to_lowercase(),
            span: Span::default(),
        }
    }
}

/// An argument of an atom or function term: a constant (or object) or a variable.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Term {
    /// A constant of the domain or an object of the problem.
    Constant(Name),
    /// A variable bound by an action's parameters or a quantifier.
    Variable(Variable),
}

impl Term {
    /// Where the term was written.
    pub fn span(&self) -> Span {
        match self {
            Term::Constant(name) => name.span,
            Term::Variable(variable) => variable.span,
        }
    }
}

/// The type of a typed-list item: a named type or `(either t1 t2 ...)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Type {
    /// One named type, `object` for untyped items.
    Named(Name),
    /// The union of several named types.
    Either {
        /// The types of the union, at least one.
        types: Vec<Name>,
        /// Where `(either ...)` was written.
        span: Span,
    },
}

impl Type {
    /// The root type `object`.
    pub fn object() -> Self {
        Type::Named(Name::new("object"))
    }

    /// Whether this is the named type `object`.
    pub fn is_object(&self) -> bool {
        matches!(self, Type::Named(name) if name.text == "object")
    }

    /// The named types this type stands for: one, or the members of an `either`.
    pub fn names(&self) -> &[Name] {
        match self {
            Type::Named(name) => std::slice::from_ref(name),
            Type::Either { types, .. } => types,
        }
    }

    /// Where the type was written (for an implicit `object`, the item it belongs to).
    pub fn span(&self) -> Span {
        match self {
            Type::Named(name) => name.span,
            Type::Either { span, .. } => *span,
        }
    }
}

/// An item of a typed list with its type: `truck1 - truck`, `?x - block`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Typed<T> {
    /// The typed item.
    pub item: T,
    /// Its type.
    pub ty: Type,
}

impl<T> Typed<T> {
    /// `item - ty`.
    pub fn new(item: T, ty: Type) -> Self {
        Typed { item, ty }
    }

    /// `item - object`.
    pub fn untyped(item: T) -> Self {
        Typed {
            item,
            ty: Type::object(),
        }
    }
}

/// A typed name: a type with its parent, a constant or an object with its type.
pub type TypedName = Typed<Name>;
/// A typed variable: a parameter or a quantified variable.
pub type TypedVariable = Typed<Variable>;

/// A requirement flag as written, `:typing`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RequirementDecl {
    /// Which requirement, or [`Requirement::Unknown`] for a flag PDDL does not define.
    pub requirement: Requirement,
    /// Where the flag was written.
    pub span: Span,
}

/// An atom `(predicate arg ...)`; in formulas the arguments are [`Term`]s, in `:init` [`Name`]s.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Atom<A = Term> {
    /// The predicate.
    pub predicate: Name,
    /// The arguments.
    pub args: Vec<A>,
    /// Where the atom was written, parentheses included.
    pub span: Span,
}

impl<A> Atom<A> {
    /// A hand-built atom.
    pub fn new(predicate: Name, args: Vec<A>) -> Self {
        Atom {
            predicate,
            args,
            span: Span::default(),
        }
    }
}

/// A goal description: a precondition, a goal, a quantifier body, a derived predicate's body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Formula {
    /// A predicate atom.
    Atom(Atom),
    /// `(= left right)`: the two terms denote the same object.
    Equality {
        /// Left-hand term.
        left: Term,
        /// Right-hand term.
        right: Term,
        /// Where the formula was written.
        span: Span,
    },
    /// `(not formula)`.
    Not {
        /// The negated formula.
        formula: Box<Formula>,
        /// Where the formula was written.
        span: Span,
    },
    /// `(and ...)`; empty for `(and)` and for an empty precondition `()`.
    And {
        /// The conjuncts.
        formulas: Vec<Formula>,
        /// Where the formula was written.
        span: Span,
    },
    /// `(or ...)`.
    Or {
        /// The disjuncts.
        formulas: Vec<Formula>,
        /// Where the formula was written.
        span: Span,
    },
    /// `(imply condition consequence)`.
    Imply {
        /// The antecedent.
        condition: Box<Formula>,
        /// The consequent.
        consequence: Box<Formula>,
        /// Where the formula was written.
        span: Span,
    },
    /// `(exists (vars) formula)`.
    Exists {
        /// The quantified variables.
        variables: Vec<TypedVariable>,
        /// The body.
        formula: Box<Formula>,
        /// Where the formula was written.
        span: Span,
    },
    /// `(forall (vars) formula)`.
    Forall {
        /// The quantified variables.
        variables: Vec<TypedVariable>,
        /// The body.
        formula: Box<Formula>,
        /// Where the formula was written.
        span: Span,
    },
}

impl Formula {
    /// A hand-built conjunction.
    pub fn and(formulas: Vec<Formula>) -> Self {
        Formula::And {
            formulas,
            span: Span::default(),
        }
    }

    /// A hand-built negation.
    pub fn negation(formula: Formula) -> Self {
        Formula::Not {
            formula: Box::new(formula),
            span: Span::default(),
        }
    }

    /// The formula with every term (in atoms and equalities, at any depth) replaced by `map`'s
    /// image of it; quantified variables' declarations stay as they are.
    ///
    /// ```
    /// use apf_pddl::ast::{Formula, Name, Term};
    /// use apf_pddl::parse_problem;
    /// let problem = parse_problem("(define (problem p) (:domain d) (:init) (:goal (on a b)))").unwrap();
    /// let swapped = problem.goal.map_terms(&|t: &Term| match t {
    ///     Term::Constant(n) if n.as_str() == "a" => Term::Constant(Name::new("b")),
    ///     Term::Constant(n) if n.as_str() == "b" => Term::Constant(Name::new("a")),
    ///     other => other.clone(),
    /// });
    /// let Formula::Atom(atom) = swapped else { unreachable!() };
    /// assert_eq!(atom.args[0], Term::Constant(Name::new("b")));
    /// ```
    pub fn map_terms(&self, map: &impl Fn(&Term) -> Term) -> Formula {
        let inner = |formula: &Formula| Box::new(formula.map_terms(map));
        match self {
            Formula::Atom(atom) => Formula::Atom(Atom {
                predicate: atom.predicate.clone(),
                args: atom.args.iter().map(map).collect(),
                span: atom.span,
            }),
            Formula::Equality { left, right, span } => Formula::Equality {
                left: map(left),
                right: map(right),
                span: *span,
            },
            Formula::Not { formula, span } => Formula::Not {
                formula: inner(formula),
                span: *span,
            },
            Formula::And { formulas, span } => Formula::And {
                formulas: formulas.iter().map(|f| f.map_terms(map)).collect(),
                span: *span,
            },
            Formula::Or { formulas, span } => Formula::Or {
                formulas: formulas.iter().map(|f| f.map_terms(map)).collect(),
                span: *span,
            },
            Formula::Imply {
                condition,
                consequence,
                span,
            } => Formula::Imply {
                condition: inner(condition),
                consequence: inner(consequence),
                span: *span,
            },
            Formula::Exists {
                variables,
                formula,
                span,
            } => Formula::Exists {
                variables: variables.clone(),
                formula: inner(formula),
                span: *span,
            },
            Formula::Forall {
                variables,
                formula,
                span,
            } => Formula::Forall {
                variables: variables.clone(),
                formula: inner(formula),
                span: *span,
            },
        }
    }

    /// Where the formula was written.
    pub fn span(&self) -> Span {
        match self {
            Formula::Atom(atom) => atom.span,
            Formula::Equality { span, .. }
            | Formula::Not { span, .. }
            | Formula::And { span, .. }
            | Formula::Or { span, .. }
            | Formula::Imply { span, .. }
            | Formula::Exists { span, .. }
            | Formula::Forall { span, .. } => *span,
        }
    }
}

/// A numeric function term `(function arg ...)`, such as `(total-cost)` or `(road-length ?a ?b)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FunctionTerm<A = Term> {
    /// The function.
    pub function: Name,
    /// The arguments.
    pub args: Vec<A>,
    /// Where the term was written.
    pub span: Span,
}

impl<A> FunctionTerm<A> {
    /// A hand-built function term.
    pub fn new(function: Name, args: Vec<A>) -> Self {
        FunctionTerm {
            function,
            args,
            span: Span::default(),
        }
    }
}

/// An arithmetic operator of a numeric expression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ArithmeticOperator {
    /// `+`
    Add,
    /// `-`
    Subtract,
    /// `*`
    Multiply,
    /// `/`
    Divide,
}

impl ArithmeticOperator {
    /// The operator as PDDL writes it.
    pub fn symbol(self) -> &'static str {
        match self {
            ArithmeticOperator::Add => "+",
            ArithmeticOperator::Subtract => "-",
            ArithmeticOperator::Multiply => "*",
            ArithmeticOperator::Divide => "/",
        }
    }
}

/// A numeric expression: an action's cost increase or a problem's metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum NumericExpression {
    /// A literal number.
    Number {
        /// The value (finite).
        value: f64,
        /// Where the number was written.
        span: Span,
    },
    /// The value of a function term.
    Function(FunctionTerm),
    /// `(op left right)`.
    Operation {
        /// The operator.
        operator: ArithmeticOperator,
        /// Left operand.
        left: Box<NumericExpression>,
        /// Right operand.
        right: Box<NumericExpression>,
        /// Where the expression was written.
        span: Span,
    },
}

impl NumericExpression {
    /// A hand-built literal number.
    pub fn number(value: f64) -> Self {
        NumericExpression::Number {
            value,
            span: Span::default(),
        }
    }

    /// Where the expression was written.
    pub fn span(&self) -> Span {
        match self {
            NumericExpression::Number { span, .. } | NumericExpression::Operation { span, .. } => {
                *span
            }
            NumericExpression::Function(term) => term.span,
        }
    }
}

/// An action effect.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Effect {
    /// `(and ...)`; empty for `(and)` and `()`.
    And {
        /// The simultaneous effects.
        effects: Vec<Effect>,
        /// Where the effect was written.
        span: Span,
    },
    /// An atom made true.
    Add(Atom),
    /// `(not atom)`: an atom made false.
    Delete {
        /// The atom made false.
        atom: Atom,
        /// Where `(not ...)` was written.
        span: Span,
    },
    /// `(forall (vars) effect)`: the effect for every binding of the variables.
    Forall {
        /// The quantified variables.
        variables: Vec<TypedVariable>,
        /// The effect.
        effect: Box<Effect>,
        /// Where the effect was written.
        span: Span,
    },
    /// `(when condition effect)`: a conditional effect, its condition evaluated before the action.
    When {
        /// The condition.
        condition: Formula,
        /// The effect applied when the condition holds.
        effect: Box<Effect>,
        /// Where the effect was written.
        span: Span,
    },
    /// `(increase function amount)`, as `(increase (total-cost) 1)` for action costs.
    Increase {
        /// The increased function.
        function: FunctionTerm,
        /// By how much.
        amount: NumericExpression,
        /// Where the effect was written.
        span: Span,
    },
}

impl Effect {
    /// A hand-built conjunction of effects.
    pub fn and(effects: Vec<Effect>) -> Self {
        Effect::And {
            effects,
            span: Span::default(),
        }
    }

    /// Where the effect was written.
    pub fn span(&self) -> Span {
        match self {
            Effect::Add(atom) => atom.span,
            Effect::And { span, .. }
            | Effect::Delete { span, .. }
            | Effect::Forall { span, .. }
            | Effect::When { span, .. }
            | Effect::Increase { span, .. } => *span,
        }
    }
}

/// A predicate declaration `(name ?param - type ...)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PredicateDeclaration {
    /// The predicate's name.
    pub name: Name,
    /// Its typed parameters.
    pub parameters: Vec<TypedVariable>,
    /// Where the declaration was written.
    pub span: Span,
}

/// A numeric function declaration `(name ?param - type ...) - number`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FunctionDeclaration {
    /// The function's name.
    pub name: Name,
    /// Its typed parameters.
    pub parameters: Vec<TypedVariable>,
    /// Where the declaration was written.
    pub span: Span,
}

/// A derived predicate (axiom) `(:derived (name ?params) formula)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DerivedPredicate {
    /// The derived predicate's name; it must be declared in `:predicates`.
    pub predicate: Name,
    /// The head's typed parameters.
    pub parameters: Vec<TypedVariable>,
    /// When the head holds.
    pub formula: Formula,
    /// Where the axiom was written.
    pub span: Span,
}

/// An action schema.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// The action's name.
    pub name: Name,
    /// Its typed parameters.
    pub parameters: Vec<TypedVariable>,
    /// Its precondition, if it has one.
    pub precondition: Option<Formula>,
    /// Its effect, if it has one.
    pub effect: Option<Effect>,
    /// Where the action was written.
    pub span: Span,
}

/// A planning domain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// The domain's name.
    pub name: Name,
    /// `(:requirements ...)`.
    pub requirements: Vec<RequirementDecl>,
    /// `(:types ...)`: each type with its parent type.
    pub types: Vec<TypedName>,
    /// `(:constants ...)`.
    pub constants: Vec<TypedName>,
    /// `(:predicates ...)`.
    pub predicates: Vec<PredicateDeclaration>,
    /// `(:functions ...)`.
    pub functions: Vec<FunctionDeclaration>,
    /// `(:derived ...)` axioms, in source order.
    pub derived: Vec<DerivedPredicate>,
    /// `(:action ...)` schemas, in source order.
    pub actions: Vec<Action>,
    /// The whole `(define ...)`.
    pub span: Span,
}

impl Domain {
    /// Each type's parent types: every declared type and every type named as a parent is a key,
    /// `object` among them with no parents (a declaration of `object` itself is ignored).
    ///
    /// ```
    /// let domain = apf_pddl::parse_domain("(define (domain d) (:types truck - vehicle))").unwrap();
    /// let parents = domain.type_parents();
    /// assert_eq!(parents["truck"], ["vehicle"]);
    /// assert!(parents["vehicle"].is_empty() && parents["object"].is_empty());
    /// ```
    pub fn type_parents(&self) -> std::collections::HashMap<&str, Vec<&str>> {
        let mut parents: std::collections::HashMap<&str, Vec<&str>> = Default::default();
        parents.insert("object", Vec::new());
        for declared in &self.types {
            if declared.item.as_str() == "object" {
                continue;
            }
            for parent in declared.ty.names() {
                parents.entry(parent.as_str()).or_default();
            }
            parents
                .entry(declared.item.as_str())
                .or_default()
                .extend(declared.ty.names().iter().map(Name::as_str));
        }
        parents
    }

    /// An empty domain named `name`, to fill in by hand.
    pub fn new(name: Name) -> Self {
        Domain {
            name,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            derived: Vec::new(),
            actions: Vec::new(),
            span: Span::default(),
        }
    }
}

/// A fact of a problem's initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum InitElement {
    /// A true ground atom.
    Atom(Atom<Name>),
    /// `(not atom)`: redundant under the closed-world assumption, but legal PDDL.
    NegatedAtom {
        /// The atom stated false.
        atom: Atom<Name>,
        /// Where `(not ...)` was written.
        span: Span,
    },
    /// `(= (function arg ...) value)`: a numeric fluent's initial value.
    Assign {
        /// The ground function term.
        function: FunctionTerm<Name>,
        /// Its value (finite).
        value: f64,
        /// Where the assignment was written.
        span: Span,
    },
}

impl InitElement {
    /// Where the element was written.
    pub fn span(&self) -> Span {
        match self {
            InitElement::Atom(atom) => atom.span,
            InitElement::NegatedAtom { span, .. } | InitElement::Assign { span, .. } => *span,
        }
    }
}

/// Whether a metric is minimized or maximized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Optimization {
    /// `minimize`
    Minimize,
    /// `maximize`
    Maximize,
}

/// `(:metric minimize (total-cost))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    /// Minimize or maximize.
    pub optimization: Optimization,
    /// The measured expression.
    pub expression: NumericExpression,
    /// Where the metric was written.
    pub span: Span,
}

/// A planning problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// The problem's name.
    pub name: Name,
    /// The name of the domain it belongs to.
    pub domain: Name,
    /// `(:requirements ...)`, rarely given in problems.
    pub requirements: Vec<RequirementDecl>,
    /// `(:objects ...)`.
    pub objects: Vec<TypedName>,
    /// `(:init ...)`.
    pub init: Vec<InitElement>,
    /// `(:goal ...)`.
    pub goal: Formula,
    /// `(:metric ...)`, if given.
    pub metric: Option<Metric>,
    /// The whole `(define ...)`.
    pub span: Span,
}

/// A parsed PDDL file: a domain or a problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PddlFile {
    /// A `(define (domain ...))`.
    Domain(Domain),
    /// A `(define (problem ...))`.
    Problem(Problem),
}
