//! The fast path: a tokenizer and a recursive-descent parser for PDDL written the usual way,
//! with every token separated by whitespace or parentheses.
//!
//! It is conservative by design. It accepts a file only where the grammar in `grammar.pest`
//! accepts it and builds exactly the AST (spans included) that [`pest_tree`](super::pest_tree)
//! builds; on anything unusual — a token it does not recognise whole, a malformed number, a
//! construct out of place — it returns `None` and the grammar parses instead, so every syntax
//! error is still the grammar's. It never reports errors itself. It also checks the nesting depth
//! and balance itself, so a valid file is read in one pass.

use super::MAX_NESTING;
use crate::ast::*;

/// A token: a parenthesis or a maximal run of other non-blank characters.
#[derive(Clone, Copy)]
enum Token {
    Open(usize),
    Close(usize),
    Word(usize, usize),
}

/// How the tokenizer treats a byte.
#[derive(Clone, Copy, PartialEq)]
enum Class {
    Blank,
    Comment,
    Open,
    Close,
    Word,
}

/// The class of every byte, looked up once per byte.
const CLASSES: [Class; 256] = {
    let mut classes = [Class::Word; 256];
    classes[b' ' as usize] = Class::Blank;
    classes[b'\t' as usize] = Class::Blank;
    classes[b'\r' as usize] = Class::Blank;
    classes[b'\n' as usize] = Class::Blank;
    classes[0x0C] = Class::Blank;
    classes[b';' as usize] = Class::Comment;
    classes[b'(' as usize] = Class::Open;
    classes[b')' as usize] = Class::Close;
    classes
};

/// Splits `text` into tokens, skipping whitespace and `;` comments. `None` when parentheses do
/// not balance or nest deeper than [`MAX_NESTING`]: the structural pre-pass then explains why.
fn tokenize(text: &str) -> Option<Vec<Token>> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::with_capacity(bytes.len() / 4);
    let mut depth = 0usize;
    let mut index = 0;
    while index < bytes.len() {
        match CLASSES[bytes[index] as usize] {
            Class::Blank => index += 1,
            Class::Comment => {
                index += bytes[index..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .unwrap_or(bytes.len() - index);
            }
            Class::Open => {
                depth += 1;
                if depth > MAX_NESTING {
                    return None;
                }
                tokens.push(Token::Open(index));
                index += 1;
            }
            Class::Close => {
                depth = depth.checked_sub(1)?;
                tokens.push(Token::Close(index));
                index += 1;
            }
            Class::Word => {
                let start = index;
                index += 1;
                while index < bytes.len() && CLASSES[bytes[index] as usize] == Class::Word {
                    index += 1;
                }
                tokens.push(Token::Word(start, index));
            }
        }
    }
    (depth == 0).then_some(tokens)
}

/// Parses `text` if it is plain PDDL; `None` leaves it to the grammar.
pub(super) fn parse(text: &str) -> Option<PddlFile> {
    let mut parser = Parser {
        text,
        tokens: tokenize(text)?,
        at: 0,
    };
    let start = parser.open()?;
    parser.keyword("define")?;
    parser.open()?;
    let file = if parser.peek_keyword("domain") {
        parser.at += 1;
        PddlFile::Domain(parser.domain(start)?)
    } else {
        parser.keyword("problem")?;
        PddlFile::Problem(parser.problem(start)?)
    };
    (parser.at == parser.tokens.len()).then_some(file)
}

/// PDDL's connectives, which the grammar refuses as predicate names.
const RESERVED: &[&str] = &[
    "and", "or", "not", "imply", "exists", "forall", "when", "increase", "either",
];

struct Parser<'t> {
    text: &'t str,
    tokens: Vec<Token>,
    at: usize,
}

impl<'t> Parser<'t> {
    fn peek(&self) -> Option<Token> {
        self.tokens.get(self.at).copied()
    }

    fn next(&mut self) -> Option<Token> {
        let token = self.peek()?;
        self.at += 1;
        Some(token)
    }

    /// Consumes `(`; returns its offset.
    fn open(&mut self) -> Option<usize> {
        match self.next()? {
            Token::Open(at) => Some(at),
            _ => None,
        }
    }

    /// Consumes `)`; returns the offset just past it.
    fn close(&mut self) -> Option<usize> {
        match self.next()? {
            Token::Close(at) => Some(at + 1),
            _ => None,
        }
    }

    fn at_close(&self) -> bool {
        matches!(self.peek(), Some(Token::Close(_)))
    }

    fn at_open(&self) -> bool {
        matches!(self.peek(), Some(Token::Open(_)))
    }

    fn word(&mut self) -> Option<(&'t str, Span)> {
        match self.next()? {
            Token::Word(start, end) => Some((&self.text[start..end], Span::new(start, end))),
            _ => None,
        }
    }

    fn peek_word(&self) -> Option<&'t str> {
        match self.peek()? {
            Token::Word(start, end) => Some(&self.text[start..end]),
            _ => None,
        }
    }

    fn peek_keyword(&self, keyword: &str) -> bool {
        self.peek_word()
            .is_some_and(|word| word.eq_ignore_ascii_case(keyword))
    }

    /// Whether the token after the next one is the word `keyword` (as in `( and`).
    fn peek_second_keyword(&self, keyword: &str) -> bool {
        match self.tokens.get(self.at + 1) {
            Some(Token::Word(start, end)) => self.text[*start..*end].eq_ignore_ascii_case(keyword),
            _ => false,
        }
    }

    fn keyword(&mut self, keyword: &str) -> Option<()> {
        let (word, _) = self.word()?;
        word.eq_ignore_ascii_case(keyword).then_some(())
    }

    fn name(&mut self) -> Option<Name> {
        let (word, span) = self.word()?;
        is_name(word).then(|| Name {
            text: word.to_ascii_lowercase(),
            span,
        })
    }

    fn predicate_name(&mut self) -> Option<Name> {
        let name = self.name()?;
        (!RESERVED.contains(&name.as_str())).then_some(name)
    }

    fn variable(&mut self) -> Option<Variable> {
        let (word, span) = self.word()?;
        let name = word.strip_prefix('?')?;
        is_name(name).then(|| Variable {
            name: name.to_ascii_lowercase(),
            span,
        })
    }

    fn term(&mut self) -> Option<Term> {
        if self.peek_word()?.starts_with('?') {
            self.variable().map(Term::Variable)
        } else {
            self.name().map(Term::Constant)
        }
    }

    fn terms_until_close(&mut self) -> Option<Vec<Term>> {
        let mut terms = Vec::new();
        while !self.at_close() {
            terms.push(self.term()?);
        }
        Some(terms)
    }

    fn type_spec(&mut self) -> Option<Type> {
        if self.at_open() {
            let start = self.open()?;
            self.keyword("either")?;
            let mut types = vec![self.name()?];
            while !self.at_close() {
                types.push(self.name()?);
            }
            let end = self.close()?;
            Some(Type::Either {
                types,
                span: Span::new(start, end),
            })
        } else {
            self.name().map(Type::Named)
        }
    }

    /// A typed list up to the closing parenthesis: `item+ - type` groups, then untyped items.
    fn typed_list<T>(
        &mut self,
        item: fn(&mut Self) -> Option<T>,
        item_span: fn(&T) -> Span,
    ) -> Option<Vec<Typed<T>>> {
        let mut list = Vec::new();
        let mut pending: Vec<T> = Vec::new();
        while !self.at_close() {
            if self.peek_word() == Some("-") {
                self.at += 1;
                if pending.is_empty() {
                    return None;
                }
                let ty = self.type_spec()?;
                list.extend(pending.drain(..).map(|item| Typed::new(item, ty.clone())));
            } else {
                pending.push(item(self)?);
            }
        }
        list.extend(pending.into_iter().map(|item| {
            let span = item_span(&item);
            Typed::new(
                item,
                Type::Named(Name {
                    text: "object".into(),
                    span,
                }),
            )
        }));
        Some(list)
    }

    fn typed_names(&mut self) -> Option<Vec<TypedName>> {
        self.typed_list(Self::name, |name| name.span)
    }

    fn typed_variables(&mut self) -> Option<Vec<TypedVariable>> {
        self.typed_list(Self::variable, |variable| variable.span)
    }

    fn requirements(&mut self) -> Option<Vec<RequirementDecl>> {
        let mut requirements = Vec::new();
        while !self.at_close() {
            let (word, span) = self.word()?;
            let keyword = word.strip_prefix(':')?;
            if !is_name(keyword) {
                return None;
            }
            requirements.push(RequirementDecl {
                requirement: Requirement::from_keyword(keyword),
                span,
            });
        }
        self.close()?;
        Some(requirements)
    }

    /// `(name ?params)` as in `:predicates`, `:functions` and a derived predicate's head.
    fn declaration(&mut self, predicate: bool) -> Option<(Name, Vec<TypedVariable>, Span)> {
        let start = self.open()?;
        let name = if predicate {
            self.predicate_name()?
        } else {
            self.name()?
        };
        let parameters = self.typed_variables()?;
        let end = self.close()?;
        Some((name, parameters, Span::new(start, end)))
    }

    fn domain(&mut self, start: usize) -> Option<Domain> {
        let mut domain = Domain::new(self.name()?);
        self.close()?;
        while self.at_open() {
            let section_start = self.open()?;
            let (keyword, _) = self.word()?;
            match keyword.to_ascii_lowercase().as_str() {
                ":requirements" => domain.requirements.extend(self.requirements()?),
                ":types" => {
                    domain.types.extend(self.typed_names()?);
                    self.close()?;
                }
                ":constants" => {
                    domain.constants.extend(self.typed_names()?);
                    self.close()?;
                }
                ":predicates" => {
                    while !self.at_close() {
                        let (name, parameters, span) = self.declaration(true)?;
                        domain.predicates.push(PredicateDeclaration {
                            name,
                            parameters,
                            span,
                        });
                    }
                    self.close()?;
                }
                ":functions" => {
                    while !self.at_close() {
                        let (name, parameters, span) = self.declaration(false)?;
                        domain.functions.push(FunctionDeclaration {
                            name,
                            parameters,
                            span,
                        });
                        if self.peek_word() == Some("-") {
                            self.at += 1;
                            self.keyword("number")?;
                        }
                    }
                    self.close()?;
                }
                ":derived" => {
                    let (predicate, parameters, _) = self.declaration(true)?;
                    let formula = self.formula()?;
                    let end = self.close()?;
                    domain.derived.push(DerivedPredicate {
                        predicate,
                        parameters,
                        formula,
                        span: Span::new(section_start, end),
                    });
                }
                ":action" => domain.actions.push(self.action(section_start)?),
                _ => return None,
            }
        }
        let end = self.close()?;
        domain.span = Span::new(start, end);
        Some(domain)
    }

    fn action(&mut self, start: usize) -> Option<Action> {
        let mut action = Action {
            name: self.name()?,
            parameters: Vec::new(),
            precondition: None,
            effect: None,
            span: Span::default(),
        };
        if self.peek_keyword(":parameters") {
            self.at += 1;
            self.open()?;
            action.parameters = self.typed_variables()?;
            self.close()?;
        }
        if self.peek_keyword(":precondition") {
            self.at += 1;
            action.precondition = Some(match self.empty()? {
                Some(span) => Formula::And {
                    formulas: Vec::new(),
                    span,
                },
                None => self.formula()?,
            });
        }
        if self.peek_keyword(":effect") {
            self.at += 1;
            action.effect = Some(match self.empty()? {
                Some(span) => Effect::And {
                    effects: Vec::new(),
                    span,
                },
                None => self.effect()?,
            });
        }
        let end = self.close()?;
        action.span = Span::new(start, end);
        Some(action)
    }

    /// `()`, consumed; `Some(None)` when the next tokens are not `()`.
    fn empty(&mut self) -> Option<Option<Span>> {
        match (self.peek()?, self.tokens.get(self.at + 1)) {
            (Token::Open(start), Some(Token::Close(end))) => {
                self.at += 2;
                Some(Some(Span::new(start, end + 1)))
            }
            _ => Some(None),
        }
    }

    /// The connective after an opening parenthesis, lower-cased, if the word is one.
    fn connective(&self) -> Option<String> {
        match self.tokens.get(self.at + 1) {
            Some(Token::Word(start, end)) => {
                let word = self.text[*start..*end].to_ascii_lowercase();
                (RESERVED.contains(&word.as_str()) || word == "=").then_some(word)
            }
            _ => None,
        }
    }

    fn formula(&mut self) -> Option<Formula> {
        let connective = self.connective();
        let start = self.open()?;
        let Some(connective) = connective else {
            let predicate = self.predicate_name()?;
            let args = self.terms_until_close()?;
            let end = self.close()?;
            return Some(Formula::Atom(Atom {
                predicate,
                args,
                span: Span::new(start, end),
            }));
        };
        self.at += 1;
        let formula = match connective.as_str() {
            "and" | "or" => {
                let mut formulas = Vec::new();
                while !self.at_close() {
                    formulas.push(self.formula()?);
                }
                let span = Span::new(start, self.close()?);
                if connective == "and" {
                    Formula::And { formulas, span }
                } else {
                    Formula::Or { formulas, span }
                }
            }
            "not" => {
                let formula = Box::new(self.formula()?);
                Formula::Not {
                    formula,
                    span: Span::new(start, self.close()?),
                }
            }
            "imply" => {
                let condition = Box::new(self.formula()?);
                let consequence = Box::new(self.formula()?);
                Formula::Imply {
                    condition,
                    consequence,
                    span: Span::new(start, self.close()?),
                }
            }
            "exists" | "forall" => {
                self.open()?;
                let variables = self.typed_variables()?;
                self.close()?;
                let formula = Box::new(self.formula()?);
                let span = Span::new(start, self.close()?);
                if connective == "exists" {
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
            "=" => {
                let left = self.term()?;
                let right = self.term()?;
                Formula::Equality {
                    left,
                    right,
                    span: Span::new(start, self.close()?),
                }
            }
            _ => return None,
        };
        Some(formula)
    }

    fn atom(&mut self) -> Option<Atom> {
        let start = self.open()?;
        let predicate = self.predicate_name()?;
        let args = self.terms_until_close()?;
        let end = self.close()?;
        Some(Atom {
            predicate,
            args,
            span: Span::new(start, end),
        })
    }

    fn effect(&mut self) -> Option<Effect> {
        let Some(connective) = self.connective() else {
            return self.atom().map(Effect::Add);
        };
        let start = self.open()?;
        self.at += 1;
        let effect = match connective.as_str() {
            "and" => {
                let mut effects = Vec::new();
                while !self.at_close() {
                    effects.push(self.effect()?);
                }
                Effect::And {
                    effects,
                    span: Span::new(start, self.close()?),
                }
            }
            "not" => {
                let atom = self.atom()?;
                Effect::Delete {
                    atom,
                    span: Span::new(start, self.close()?),
                }
            }
            "forall" => {
                self.open()?;
                let variables = self.typed_variables()?;
                self.close()?;
                let effect = Box::new(self.effect()?);
                Effect::Forall {
                    variables,
                    effect,
                    span: Span::new(start, self.close()?),
                }
            }
            "when" => {
                let condition = self.formula()?;
                let effect = Box::new(self.effect()?);
                Effect::When {
                    condition,
                    effect,
                    span: Span::new(start, self.close()?),
                }
            }
            "increase" => {
                let function = self.function_term()?;
                let amount = self.numeric_expression()?;
                Effect::Increase {
                    function,
                    amount,
                    span: Span::new(start, self.close()?),
                }
            }
            _ => return None,
        };
        Some(effect)
    }

    fn function_term(&mut self) -> Option<FunctionTerm> {
        let start = self.open()?;
        let function = self.name()?;
        let args = self.terms_until_close()?;
        let end = self.close()?;
        Some(FunctionTerm {
            function,
            args,
            span: Span::new(start, end),
        })
    }

    fn number(&mut self) -> Option<(f64, Span)> {
        let (word, span) = self.word()?;
        if !is_number(word) {
            return None;
        }
        let value: f64 = word.parse().ok()?;
        value.is_finite().then_some((value, span))
    }

    fn numeric_expression(&mut self) -> Option<NumericExpression> {
        if !self.at_open() {
            let (value, span) = self.number()?;
            return Some(NumericExpression::Number { value, span });
        }
        let operator = match self.tokens.get(self.at + 1) {
            Some(Token::Word(start, end)) => match &self.text[*start..*end] {
                "+" => Some(ArithmeticOperator::Add),
                "-" => Some(ArithmeticOperator::Subtract),
                "*" => Some(ArithmeticOperator::Multiply),
                "/" => Some(ArithmeticOperator::Divide),
                _ => None,
            },
            _ => None,
        };
        let Some(operator) = operator else {
            return self.function_term().map(NumericExpression::Function);
        };
        let start = self.open()?;
        self.at += 1;
        let left = Box::new(self.numeric_expression()?);
        let right = Box::new(self.numeric_expression()?);
        Some(NumericExpression::Operation {
            operator,
            left,
            right,
            span: Span::new(start, self.close()?),
        })
    }

    fn ground_atom(&mut self) -> Option<Atom<Name>> {
        let start = self.open()?;
        let predicate = self.predicate_name()?;
        let mut args = Vec::new();
        while !self.at_close() {
            args.push(self.name()?);
        }
        let end = self.close()?;
        Some(Atom {
            predicate,
            args,
            span: Span::new(start, end),
        })
    }

    fn init_element(&mut self) -> Option<InitElement> {
        let start = match self.peek()? {
            Token::Open(start) => start,
            _ => return None,
        };
        if self.peek_second_keyword("=") {
            self.at += 2;
            let term_start = self.open()?;
            let function = self.name()?;
            let mut args = Vec::new();
            while !self.at_close() {
                args.push(self.name()?);
            }
            let term_end = self.close()?;
            let (value, _) = self.number()?;
            let end = self.close()?;
            return Some(InitElement::Assign {
                function: FunctionTerm {
                    function,
                    args,
                    span: Span::new(term_start, term_end),
                },
                value,
                span: Span::new(start, end),
            });
        }
        if self.peek_second_keyword("not") {
            self.at += 2;
            let atom = self.ground_atom()?;
            let end = self.close()?;
            return Some(InitElement::NegatedAtom {
                atom,
                span: Span::new(start, end),
            });
        }
        self.ground_atom().map(InitElement::Atom)
    }

    fn problem(&mut self, start: usize) -> Option<Problem> {
        let name = self.name()?;
        self.close()?;
        self.open()?;
        self.keyword(":domain")?;
        let domain = self.name()?;
        self.close()?;
        let mut problem = Problem {
            name,
            domain,
            requirements: Vec::new(),
            objects: Vec::new(),
            init: Vec::new(),
            goal: Formula::and(Vec::new()),
            metric: None,
            span: Span::default(),
        };
        if self.peek_second_keyword(":requirements") {
            self.at += 2;
            problem.requirements = self.requirements()?;
        }
        if self.peek_second_keyword(":objects") {
            self.at += 2;
            problem.objects = self.typed_names()?;
            self.close()?;
        }
        self.open()?;
        self.keyword(":init")?;
        while !self.at_close() {
            problem.init.push(self.init_element()?);
        }
        self.close()?;
        self.open()?;
        self.keyword(":goal")?;
        problem.goal = self.formula()?;
        self.close()?;
        if self.peek_second_keyword(":metric") {
            let metric_start = self.open()?;
            self.at += 1;
            let (optimization, _) = self.word()?;
            let optimization = if optimization.eq_ignore_ascii_case("minimize") {
                Optimization::Minimize
            } else if optimization.eq_ignore_ascii_case("maximize") {
                Optimization::Maximize
            } else {
                return None;
            };
            let expression = self.numeric_expression()?;
            let end = self.close()?;
            problem.metric = Some(Metric {
                optimization,
                expression,
                span: Span::new(metric_start, end),
            });
        }
        let end = self.close()?;
        problem.span = Span::new(start, end);
        Some(problem)
    }
}

/// A letter, then letters, digits, `-` and `_`: the grammar's `name`.
fn is_name(word: &str) -> bool {
    let bytes = word.as_bytes();
    bytes.first().is_some_and(u8::is_ascii_alphabetic)
        && bytes[1..]
            .iter()
            .all(|b| b.is_ascii_alphanumeric() || *b == b'-' || *b == b'_')
}

/// The grammar's `number`: `-`? digits (`.` digits)? (`e` sign? digits)?.
fn is_number(word: &str) -> bool {
    let mut rest = word.strip_prefix('-').unwrap_or(word).as_bytes();
    let digits = |rest: &mut &[u8]| {
        let count = rest.iter().take_while(|b| b.is_ascii_digit()).count();
        *rest = &rest[count..];
        count > 0
    };
    if !digits(&mut rest) {
        return false;
    }
    if let Some(fraction) = rest.strip_prefix(b".") {
        rest = fraction;
        if !digits(&mut rest) {
            return false;
        }
    }
    if let Some(exponent) = rest.strip_prefix(b"e").or_else(|| rest.strip_prefix(b"E")) {
        rest = exponent;
        rest = rest
            .strip_prefix(b"+")
            .or_else(|| rest.strip_prefix(b"-"))
            .unwrap_or(rest);
        if !digits(&mut rest) {
            return false;
        }
    }
    rest.is_empty()
}
