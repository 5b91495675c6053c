//! The state registry: every state stored once, packed ([`packing`](super::packing)), in one
//! flat buffer, and known by its id.

use super::packing::{Bin, PackedEffects, Packer};
use super::successors::Successor;
use crate::task::Task;
use foldhash::fast::FixedState;
use hashbrown::HashTable;
use std::hash::{BuildHasher, Hasher};

pub use crate::task::StateId;

/// States packed into a fixed number of bins, stored contiguously and deduplicated.
pub struct StateRegistry {
    packer: Packer,
    /// The operators' effects on packed states, for [`StateRegistry::insert_successor`].
    effects: PackedEffects,
    bins: usize,
    buffer: Vec<Bin>,
    table: HashTable<u32>,
    /// Scratch: the state being inserted, packed, and the packer's record of its variables.
    packed: Vec<Bin>,
    written: Vec<u64>,
}

/// Hashes the bins two at a time as words (foldhash, deterministic): a packed state is a few
/// bins, and hashing them as bytes costs more than the lookup it serves.
fn hash(state: &[Bin]) -> u64 {
    let mut hasher = FixedState::default().build_hasher();
    let mut pairs = state.chunks_exact(2);
    for pair in &mut pairs {
        hasher.write_u64(u64::from(pair[0]) | u64::from(pair[1]) << Bin::BITS);
    }
    for &bin in pairs.remainder() {
        hasher.write_u32(bin);
    }
    hasher.finish()
}

/// Compares bin by bin: for states of a few bins a library `memcmp` call costs more than it saves.
fn same(a: &[Bin], b: &[Bin]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y)
}

impl StateRegistry {
    /// A registry that stores states as `packer` lays them out.
    pub fn new(packer: Packer) -> Self {
        let bins = packer.bins();
        StateRegistry {
            packer,
            effects: PackedEffects::default(),
            bins,
            buffer: Vec::new(),
            table: HashTable::new(),
            packed: vec![0; bins],
            written: Vec::new(),
        }
    }

    /// A registry for `task`'s states that builds successors from their parents' bins
    /// ([`PackedEffects`]) where the operator's effect allows.
    pub fn for_task(task: &Task, packer: Packer) -> Self {
        let effects = packer.effects(task);
        StateRegistry {
            effects,
            ..StateRegistry::new(packer)
        }
    }

    /// How many states are registered.
    pub fn len(&self) -> usize {
        self.buffer.len() / self.bins
    }

    /// Whether no state is registered.
    pub fn is_empty(&self) -> bool {
        self.buffer.is_empty()
    }

    /// How many bytes one stored state takes.
    pub fn bytes_per_state(&self) -> usize {
        self.bins * std::mem::size_of::<Bin>()
    }

    /// Writes the state with id `id` into `state`, one bit per fact.
    pub fn unpack(&self, id: StateId, state: &mut Vec<u64>) {
        self.packer.unpack(self.packed(id.index()), state);
    }

    /// [`StateRegistry::unpack`], and each variable's value for
    /// [`Successors::expand`](super::successors::Successors::expand) (left empty where the
    /// states are stored plainly).
    pub fn unpack_values(&self, id: StateId, state: &mut Vec<u64>, values: &mut Vec<u32>) {
        self.packer
            .unpack_values(self.packed(id.index()), state, values);
    }

    /// The state with id `id`, one bit per fact.
    pub fn state(&self, id: StateId) -> Vec<u64> {
        let mut state = Vec::new();
        self.unpack(id, &mut state);
        state
    }

    fn packed(&self, index: usize) -> &[Bin] {
        &self.buffer[index * self.bins..(index + 1) * self.bins]
    }

    /// The id of `successor`, a successor of state `parent`, registering it if new; the flag
    /// says whether it was new. The same as [`StateRegistry::insert`] of its facts, but where
    /// the operator's effect on packed states is known the successor is built from its
    /// parent's bins and its facts are not worked out.
    pub fn insert_successor(
        &mut self,
        parent: StateId,
        successor: &mut Successor<'_>,
    ) -> (StateId, bool) {
        let index = parent.index();
        let from = &self.buffer[index * self.bins..(index + 1) * self.bins];
        if self.effects.apply(successor.op(), from, &mut self.packed) {
            self.find_or_add()
        } else {
            self.insert(successor.facts())
        }
    }

    /// The id of `state` (one bit per fact), registering it if new; the flag says whether it
    /// was new.
    pub fn insert(&mut self, state: &[u64]) -> (StateId, bool) {
        if self
            .packer
            .pack(state, &mut self.packed, &mut self.written)
            .is_err()
        {
            // The state breaks a mutex group the layout trusted: store every state plainly.
            self.repack(Packer::plain(self.packer.facts()));
            let packed = self.packer.pack(state, &mut self.packed, &mut self.written);
            debug_assert!(packed.is_ok(), "the plain layout packs every state");
        }
        self.find_or_add()
    }

    /// The id of the state in `self.packed`, registering it if new.
    fn find_or_add(&mut self) -> (StateId, bool) {
        let bins = self.bins;
        let hash_value = hash(&self.packed);
        let (buffer, packed) = (&self.buffer, &self.packed);
        if let Some(&id) = self.table.find(hash_value, |&id| {
            same(
                &buffer[id as usize * bins..(id as usize + 1) * bins],
                packed,
            )
        }) {
            return (StateId(id), false);
        }
        let id = self.len() as u32;
        self.buffer.extend_from_slice(&self.packed);
        let buffer = &self.buffer;
        self.table.insert_unique(hash_value, id, |&id| {
            hash(&buffer[id as usize * bins..(id as usize + 1) * bins])
        });
        (StateId(id), true)
    }

    /// Stores every registered state anew with `packer`; ids stay.
    fn repack(&mut self, packer: Packer) {
        let old = std::mem::replace(&mut self.packer, packer);
        // Plain states are copies; no effect is applied to their bins.
        self.effects = PackedEffects::default();
        let old_bins = self.bins;
        self.bins = self.packer.bins();
        let stored = std::mem::take(&mut self.buffer);
        self.table.clear();
        self.packed = vec![0; self.bins];
        let mut state = Vec::new();
        for packed in stored.chunks_exact(old_bins) {
            old.unpack(packed, &mut state);
            let repacked = self
                .packer
                .pack(&state, &mut self.packed, &mut self.written);
            debug_assert!(repacked.is_ok(), "the plain layout packs every state");
            let id = self.len() as u32;
            self.buffer.extend_from_slice(&self.packed);
            let (bins, buffer) = (self.bins, &self.buffer);
            self.table.insert_unique(hash(&self.packed), id, |&id| {
                hash(&buffer[id as usize * bins..(id as usize + 1) * bins])
            });
        }
    }
}
