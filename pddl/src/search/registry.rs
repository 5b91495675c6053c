//! The state registry: every state stored once, in one flat buffer, and known by its id.

use hashbrown::HashTable;
use rustc_hash::FxHasher;
use std::hash::{Hash, Hasher};

pub use crate::task::StateId;

/// States of a fixed number of 64-bit words, stored contiguously and deduplicated.
pub struct StateRegistry {
    words: usize,
    buffer: Vec<u64>,
    table: HashTable<u32>,
}

fn hash(state: &[u64]) -> u64 {
    let mut hasher = FxHasher::default();
    state.hash(&mut hasher);
    hasher.finish()
}

impl StateRegistry {
    /// A registry for states of `words` words.
    pub fn new(words: usize) -> Self {
        StateRegistry {
            words,
            buffer: Vec::new(),
            table: HashTable::new(),
        }
    }

    /// How many states are registered.
    pub fn len(&self) -> usize {
        self.buffer.len() / self.words
    }

    /// Whether no state is registered.
    pub fn is_empty(&self) -> bool {
        self.buffer.is_empty()
    }

    /// Writes the state with id `id` into `state`.
    pub fn unpack(&self, id: StateId, state: &mut Vec<u64>) {
        state.clear();
        state.extend_from_slice(self.get(id));
    }

    /// The state with id `id`.
    pub fn state(&self, id: StateId) -> Vec<u64> {
        self.get(id).to_vec()
    }

    fn get(&self, id: StateId) -> &[u64] {
        &self.buffer[id.index() * self.words..(id.index() + 1) * self.words]
    }

    /// The id of `state`, registering it if new; the flag says whether it was new.
    pub fn insert(&mut self, state: &[u64]) -> (StateId, bool) {
        let words = self.words;
        let hash_value = hash(state);
        let buffer = &self.buffer;
        if let Some(&id) = self.table.find(hash_value, |&id| {
            &buffer[id as usize * words..(id as usize + 1) * words] == state
        }) {
            return (StateId(id), false);
        }
        let id = self.len() as u32;
        self.buffer.extend_from_slice(state);
        let buffer = &self.buffer;
        self.table.insert_unique(hash_value, id, |&id| {
            hash(&buffer[id as usize * words..(id as usize + 1) * words])
        });
        (StateId(id), true)
    }
}
