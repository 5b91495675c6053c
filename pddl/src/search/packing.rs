//! Stored states packed by variable domain sizes, as Fast Downward's `IntPacker` packs them.
//!
//! A search works on states of one bit per fact ([`crate::task::State`]); the registry keeps
//! each state as the values of the task's finite-domain variables ([`FiniteDomain`]), each in
//! ⌈log2 (its values)⌉ bits, no variable across two 32-bit bins: a variable of 9 locations takes
//! 4 bits instead of 9, a binary fact 1 bit. A complement fact `(not f)` takes none when every
//! operator keeps it equal to "f is false" (checked here, once per task): it is rebuilt from
//! `f` on unpacking.
//!
//! Packing reads the mutex groups as promises. A state that breaks one (two facts of one
//! variable true, none of a variable that always has a value, or a complement equal to its
//! fact) cannot be packed; [`Packer::pack`] says so and the registry falls back to
//! [`Packer::plain`], one bit per fact, which [`Packer::new`] also picks where packing would
//! save no bin. No state a search reaches in a grounded task breaks them; hand-built tasks may.

use crate::task::{holds, FactId, Operator, OperatorId, Task};
use crate::translate::FiniteDomain;

/// Where a fact's value goes in a packed state.
#[derive(Clone, Copy, Debug)]
struct Slot {
    /// Its variable, or [`REBUILT`] for a complement rebuilt from its fact.
    variable: u32,
    /// The word, and in [`ALWAYS_VALUED`] whether the variable always has a value.
    word: u32,
    /// The variable's code for this fact, shifted into place.
    bits: Bin,
}

const ALWAYS_VALUED: u32 = 1 << 31;

const REBUILT: u32 = u32::MAX;

/// Where a variable sits in a packed state, and where its facts by code start in
/// [`Packer`]'s `by_code`.
#[derive(Clone, Copy, Debug)]
struct Field {
    word: u32,
    shift: u32,
    mask: Bin,
    codes: u32,
}

/// A code that stands for no fact: "none of those".
const NONE: u32 = u32::MAX;

/// See the [module](self).
#[derive(Clone, Debug)]
pub struct Packer {
    slots: Vec<Slot>,
    fields: Vec<Field>,
    /// Per variable from its field's `codes`: the fact of each code ([`NONE`] for code 0 of
    /// a variable that may have no fact true, "none of those").
    by_code: Vec<u32>,
    /// Parallel to `by_code`: the value the successor generator knows the code by (the fact's
    /// place in its variable, or the variable's number of facts for "none of those").
    value_by_code: Vec<u32>,
    /// How many of the fields are `FiniteDomain`'s variables (the rest: complements stored
    /// as binary variables).
    domain_variables: usize,
    /// Complements rebuilt on unpacking: `(f, not_f)`.
    rebuilt: Vec<(FactId, FactId)>,
    always_valued: usize,
    bins: usize,
    facts: usize,
    /// Whether states are stored as they are, one bit per fact ([`Packer::plain`]).
    plain: bool,
}

/// One bin of a packed state; no variable spans two (Fast Downward's bins are 32 bits too).
pub type Bin = u32;

/// Why a state could not be packed: it breaks a mutex group the layout relies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unpackable;

impl Packer {
    /// The layout for `task`'s states through its finite-domain variables.
    /// Where that saves no bin over one bit per fact, [`Packer::plain`] instead.
    pub fn new(task: &Task, domain: &FiniteDomain) -> Self {
        let packer = Packer::by_variables(task, domain);
        let plain = Packer::plain(task.facts.len());
        // A copy is cheaper than reading every fact's variable.
        if packer.bins < plain.bins {
            packer
        } else {
            plain
        }
    }

    /// The layout through `domain`'s variables, whether or not it saves room.
    pub fn by_variables(task: &Task, domain: &FiniteDomain) -> Self {
        let rebuilt = rebuildable_complements(task);
        let mut is_rebuilt = vec![false; task.facts.len()];
        for &(_, not_fact) in &rebuilt {
            is_rebuilt[not_fact.index()] = true;
        }
        let mut variables: Vec<(Vec<FactId>, bool)> = domain
            .variables
            .iter()
            .map(|v| (v.facts.clone(), v.none_of_those))
            .collect();
        // A complement that is not rebuilt is a fact like any other: a binary variable.
        for &(_, not_fact) in &task.negations {
            if !is_rebuilt[not_fact.index()] {
                variables.push((vec![not_fact], true));
            }
        }
        let mut packer = Packer::from_variables(task.facts.len(), variables, rebuilt);
        packer.domain_variables = domain.variables.len();
        packer
    }

    /// One bit per fact, the state's words copied; packs every state.
    pub fn plain(facts: usize) -> Self {
        Packer {
            slots: Vec::new(),
            fields: Vec::new(),
            by_code: Vec::new(),
            value_by_code: Vec::new(),
            domain_variables: 0,
            rebuilt: Vec::new(),
            always_valued: 0,
            bins: 2 * facts.div_ceil(64).max(1),
            facts,
            plain: true,
        }
    }

    fn from_variables(
        facts: usize,
        variables: Vec<(Vec<FactId>, bool)>,
        rebuilt: Vec<(FactId, FactId)>,
    ) -> Self {
        let widths: Vec<u32> = variables
            .iter()
            .map(|(facts, none)| {
                let values = facts.len() + usize::from(*none);
                usize::BITS - (values.max(1) - 1).leading_zeros()
            })
            .collect();
        let (places, bins) = place(&widths);
        let mut slots = vec![
            Slot {
                variable: REBUILT,
                word: 0,
                bits: 0,
            };
            facts
        ];
        let mut fields = Vec::with_capacity(variables.len());
        let mut by_code = Vec::new();
        let mut value_by_code = Vec::new();
        let mut always_valued = 0;
        for (variable, ((members, may_be_none), (&width, &(word, shift)))) in variables
            .into_iter()
            .zip(widths.iter().zip(&places))
            .enumerate()
        {
            for (value, fact) in members.iter().enumerate() {
                let code = (value + usize::from(may_be_none)) as Bin;
                slots[fact.index()] = Slot {
                    variable: variable as u32,
                    word: word | if may_be_none { 0 } else { ALWAYS_VALUED },
                    bits: code << shift,
                };
            }
            fields.push(Field {
                word,
                shift,
                mask: if width == 0 {
                    0
                } else {
                    Bin::MAX >> (Bin::BITS - width)
                },
                codes: by_code.len() as u32,
            });
            if may_be_none {
                by_code.push(NONE);
                value_by_code.push(members.len() as u32);
            } else {
                always_valued += 1;
            }
            by_code.extend(members.iter().map(|fact| fact.0));
            value_by_code.extend(0..members.len() as u32);
        }
        Packer {
            slots,
            fields,
            by_code,
            value_by_code,
            domain_variables: 0,
            rebuilt,
            always_valued,
            bins: bins.max(1),
            facts,
            plain: false,
        }
    }

    /// How many facts an unpacked state has.
    pub fn facts(&self) -> usize {
        self.facts
    }

    /// How many bins a packed state takes.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Packs `state` (one bit per fact) into `packed` (`bins()` long); `written` is scratch.
    pub fn pack(
        &self,
        state: &[u64],
        packed: &mut [Bin],
        written: &mut Vec<u64>,
    ) -> Result<(), Unpackable> {
        if self.plain {
            for (pair, &word) in packed.chunks_exact_mut(2).zip(state) {
                pair[0] = word as Bin;
                pair[1] = (word >> Bin::BITS) as Bin;
            }
            return Ok(());
        }
        packed.fill(0);
        let valued = if self.fields.len() <= 64 {
            // Most tasks have at most 64 variables: their record fits one register.
            let mut seen = 0u64;
            self.pack_facts(state, packed, |variable| {
                let mark = 1u64 << variable;
                let first = seen & mark == 0;
                seen |= mark;
                first
            })?
        } else {
            written.clear();
            written.resize(self.fields.len().div_ceil(64), 0);
            self.pack_facts(state, packed, |variable| {
                let mark = 1u64 << (variable % 64);
                let first = written[variable / 64] & mark == 0;
                written[variable / 64] |= mark;
                first
            })?
        };
        // Each variable was set at most once, so the count says whether all were.
        if valued != self.always_valued {
            return Err(Unpackable);
        }
        let kept =
            |&(fact, not_fact): &(FactId, FactId)| holds(state, fact) != holds(state, not_fact);
        if !self.rebuilt.iter().all(kept) {
            return Err(Unpackable);
        }
        Ok(())
    }

    /// ORs each true fact's code into `packed`; `first(variable)` records the variable and says
    /// whether it was not set before. Returns how many always-valued variables were set.
    #[inline(always)]
    fn pack_facts(
        &self,
        state: &[u64],
        packed: &mut [Bin],
        mut first: impl FnMut(usize) -> bool,
    ) -> Result<usize, Unpackable> {
        let mut valued = 0;
        for (word_index, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let fact = word_index * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let Some(slot) = self.slots.get(fact) else {
                    break;
                };
                if slot.variable == REBUILT {
                    continue;
                }
                if !first(slot.variable as usize) {
                    return Err(Unpackable);
                }
                valued += (slot.word >> 31) as usize;
                packed[(slot.word & !ALWAYS_VALUED) as usize] |= slot.bits;
            }
        }
        Ok(valued)
    }

    /// Writes the state `packed` holds into `state`, one bit per fact.
    pub fn unpack(&self, packed: &[Bin], state: &mut Vec<u64>) {
        self.unpack_with(packed, state, |_, _| {});
    }

    /// [`Packer::unpack`], and each `FiniteDomain` variable's value into `values` as the
    /// successor generator numbers them, read off the fields at once; `values` is left empty
    /// for the plain layout (which has no fields).
    pub fn unpack_values(&self, packed: &[Bin], state: &mut Vec<u64>, values: &mut Vec<u32>) {
        values.clear();
        let known = self.domain_variables;
        self.unpack_with(packed, state, |variable, code| {
            if variable < known {
                values.push(self.value_by_code[code]);
            }
        });
    }

    /// Unpacks, telling `record` each field's variable and its code's place in `by_code`.
    #[inline(always)]
    fn unpack_with(
        &self,
        packed: &[Bin],
        state: &mut Vec<u64>,
        mut record: impl FnMut(usize, usize),
    ) {
        state.clear();
        if self.plain {
            state.extend(
                packed
                    .chunks_exact(2)
                    .map(|pair| u64::from(pair[0]) | u64::from(pair[1]) << Bin::BITS),
            );
            return;
        }
        state.resize(self.facts.div_ceil(64).max(1), 0);
        for (variable, field) in self.fields.iter().enumerate() {
            let code = packed[field.word as usize] >> field.shift & field.mask;
            let at = field.codes as usize + code as usize;
            record(variable, at);
            let fact = self.by_code[at];
            if fact != NONE {
                state[fact as usize / 64] |= 1 << (fact % 64);
            }
        }
        for &(fact, not_fact) in &self.rebuilt {
            if !holds(state, fact) {
                state[not_fact.index() / 64] |= 1 << (not_fact.index() % 64);
            }
        }
    }
}

/// Operators' effects on packed states, where they are known without the state: Fast
/// Downward's way of generating a successor, the parent's bins with the effect variables'
/// fields set, instead of packing the successor's facts anew.
#[derive(Clone, Debug, Default)]
pub struct PackedEffects {
    /// Per operator: its range of `writes`, or `start == u32::MAX` where the effect is not
    /// known statically (the successor must be packed from its facts).
    ranges: Vec<(u32, u32)>,
    /// `(bin, field mask, new code)`, mask and code shifted into place.
    writes: Vec<(u32, Bin, Bin)>,
}

const UNKNOWN: u32 = u32::MAX;

impl PackedEffects {
    /// Writes the successor of `parent` by operator `op` into `child` (both `bins()` long);
    /// false (and `child` untouched) where `op`'s effect is not known statically.
    #[inline]
    pub fn apply(&self, op: OperatorId, parent: &[Bin], child: &mut [Bin]) -> bool {
        let Some(&(start, end)) = self.ranges.get(op.index()) else {
            return false;
        };
        if start == UNKNOWN {
            return false;
        }
        child.copy_from_slice(parent);
        for &(bin, mask, code) in &self.writes[start as usize..end as usize] {
            let bin = &mut child[bin as usize];
            *bin = *bin & !mask | code;
        }
        true
    }
}

impl Packer {
    /// Each operator's effect on states packed by this layout, where the operator's
    /// precondition (or a variable of one fact) says every effect variable's value before, so
    /// its value after is known, and that value keeps the mutex groups. None for the plain
    /// layout (a copy is all packing costs there), nor for tasks with axioms (derived facts
    /// change with the state).
    pub fn effects(&self, task: &Task) -> PackedEffects {
        if self.plain || !task.axioms.is_empty() {
            return PackedEffects::default();
        }
        let mut effects = PackedEffects::default();
        for op in &task.operators {
            let start = effects.writes.len() as u32;
            if self.operator_effect(op, &mut effects.writes) {
                effects.ranges.push((start, effects.writes.len() as u32));
            } else {
                effects.writes.truncate(start as usize);
                effects.ranges.push((UNKNOWN, UNKNOWN));
            }
        }
        effects
    }

    /// Pushes `op`'s writes; false where its effect on some variable depends on the state.
    fn operator_effect(&self, op: &Operator, writes: &mut Vec<(u32, Bin, Bin)>) -> bool {
        if !op.conditional.is_empty() {
            return false;
        }
        let mut touched: Vec<u32> = op
            .add
            .iter()
            .chain(&op.delete)
            .map(|fact| self.slots[fact.index()].variable)
            .filter(|&variable| variable != REBUILT)
            .collect();
        touched.sort_unstable();
        touched.dedup();
        for variable in touched {
            let of_variable = |facts: &[FactId]| -> Vec<FactId> {
                facts
                    .iter()
                    .copied()
                    .filter(|fact| self.slots[fact.index()].variable == variable)
                    .collect()
            };
            let field = self.fields[variable as usize];
            let members = self.members(variable);
            let before = of_variable(&op.precondition);
            // Which of the variable's facts hold before: the precondition's, or for a variable
            // of one fact either way (deleting and adding then decide alone).
            let mut after: Vec<FactId> = match (before.len(), members.len()) {
                (1, _) => before,
                (0, 1) => Vec::new(),
                _ => return false,
            };
            let deleted = of_variable(&op.delete);
            let added = of_variable(&op.add);
            if members.len() == 1 && deleted.is_empty() && added.is_empty() {
                continue;
            }
            after.retain(|fact| !deleted.contains(fact));
            for fact in added {
                if !after.contains(&fact) {
                    after.push(fact);
                }
            }
            let code = match after.as_slice() {
                [fact] => self.slots[fact.index()].bits >> field.shift,
                // "None of those": code 0, where the variable may have no value.
                [] if self.by_code[field.codes as usize] == NONE => 0,
                _ => return false,
            };
            writes.push((field.word, field.mask << field.shift, code << field.shift));
        }
        true
    }

    /// The facts of `variable`, by code.
    fn members(&self, variable: u32) -> &[u32] {
        let field = self.fields[variable as usize];
        let end = self
            .fields
            .get(variable as usize + 1)
            .map_or(self.by_code.len(), |next| next.codes as usize);
        let codes = &self.by_code[field.codes as usize..end];
        codes.strip_prefix(&[NONE]).unwrap_or(codes)
    }
}

/// Each field's word and shift, widest first into the first word with room (no field across
/// two bins, so reading one is a shift and a mask); and how many bins.
fn place(widths: &[u32]) -> (Vec<(u32, u32)>, usize) {
    let mut order: Vec<usize> = (0..widths.len()).collect();
    order.sort_by_key(|&v| std::cmp::Reverse(widths[v]));
    let mut used: Vec<u32> = Vec::new();
    let mut places = vec![(0, 0); widths.len()];
    for v in order {
        let width = widths[v];
        let word = match used.iter().position(|&u| u + width <= Bin::BITS) {
            Some(word) => word,
            None => {
                used.push(0);
                used.len() - 1
            }
        };
        places[v] = (word as u32, used[word]);
        used[word] += width;
    }
    (places, used.len())
}

/// The complement pairs every operator keeps exact: exactly one of the two holds initially,
/// and each effect that adds or deletes one does the opposite to the other (and no operator
/// both adds and deletes either, where adds winning would break the pair).
fn rebuildable_complements(task: &Task) -> Vec<(FactId, FactId)> {
    let initial = |fact: FactId| task.initial.binary_search(&fact).is_ok();
    let derived = task.derived_facts();
    task.negations
        .iter()
        .copied()
        .filter(|&(fact, not_fact)| {
            initial(fact) != initial(not_fact)
                && derived.binary_search(&fact).is_err()
                && derived.binary_search(&not_fact).is_err()
                && task.operators.iter().all(|op| {
                    let blocks = std::iter::once((&op.add, &op.delete))
                        .chain(op.conditional.iter().map(|e| (&e.add, &e.delete)));
                    let mut adds = [false; 2];
                    let mut deletes = [false; 2];
                    for (add, delete) in blocks {
                        let has = |list: &Vec<FactId>, f| list.binary_search(&f).is_ok();
                        let (add_f, add_n) = (has(add, fact), has(add, not_fact));
                        let (del_f, del_n) = (has(delete, fact), has(delete, not_fact));
                        if add_f != del_n || del_f != add_n {
                            return false;
                        }
                        adds[0] |= add_f;
                        adds[1] |= add_n;
                        deletes[0] |= del_f;
                        deletes[1] |= del_n;
                    }
                    !(adds[0] && deletes[0] || adds[1] && deletes[1])
                })
        })
        .collect()
}
