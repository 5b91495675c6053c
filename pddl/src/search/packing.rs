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

use crate::task::{holds, FactId, Task};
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
        Packer::from_variables(task.facts.len(), variables, rebuilt)
    }

    /// One bit per fact, the state's words copied; packs every state.
    pub fn plain(facts: usize) -> Self {
        Packer {
            slots: Vec::new(),
            fields: Vec::new(),
            by_code: Vec::new(),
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
            } else {
                always_valued += 1;
            }
            by_code.extend(members.iter().map(|fact| fact.0));
        }
        Packer {
            slots,
            fields,
            by_code,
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
        written.clear();
        written.resize(self.fields.len().div_ceil(64), 0);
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
                let variable = slot.variable as usize;
                let mark = 1u64 << (variable % 64);
                if written[variable / 64] & mark != 0 {
                    return Err(Unpackable);
                }
                written[variable / 64] |= mark;
                valued += (slot.word >> 31) as usize;
                packed[(slot.word & !ALWAYS_VALUED) as usize] |= slot.bits;
            }
        }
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

    /// Writes the state `packed` holds into `state`, one bit per fact.
    pub fn unpack(&self, packed: &[Bin], state: &mut Vec<u64>) {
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
        for field in &self.fields {
            let code = packed[field.word as usize] >> field.shift & field.mask;
            let fact = self.by_code[field.codes as usize + code as usize];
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
