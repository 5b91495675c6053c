//! The priority queue of the relaxation heuristics' Dijkstra runs.
//!
//! Keys only grow as a Dijkstra run proceeds and are small integers in practice (sums of action
//! costs), so a bucket per key beats a binary heap; keys past [`MAX_BUCKET`] go to a heap.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Keys up to this many use buckets.
const MAX_BUCKET: u64 = 1 << 16;

/// A min-queue of `(key, item)` for monotone use: no key smaller than the last popped one is
/// pushed.
#[derive(Default)]
pub struct MonotoneQueue {
    buckets: Vec<Vec<u32>>,
    current: usize,
    in_buckets: usize,
    overflow: BinaryHeap<Reverse<(u64, u32)>>,
}

impl MonotoneQueue {
    /// Empties the queue, keeping its buckets' memory.
    pub fn clear(&mut self) {
        // Buckets below `current` are empty already; only the rest can hold items.
        let from = self.current.min(self.buckets.len());
        for bucket in &mut self.buckets[from..] {
            bucket.clear();
        }
        self.current = 0;
        self.in_buckets = 0;
        self.overflow.clear();
    }

    /// Adds `item` with `key`.
    #[inline]
    pub fn push(&mut self, key: u64, item: u32) {
        if key >= MAX_BUCKET {
            self.overflow.push(Reverse((key, item)));
            return;
        }
        let key = key as usize;
        if key >= self.buckets.len() {
            self.buckets.resize_with(key + 1, Vec::new);
        }
        // Every bucket below `current` is empty; starting the scan at the smallest key pushed
        // keeps a run that starts high (LM-cut's incremental updates) from scanning up to it.
        if self.in_buckets == 0 || key < self.current {
            self.current = key;
        }
        self.buckets[key].push(item);
        self.in_buckets += 1;
    }

    /// Removes an item with the smallest key.
    #[inline]
    pub fn pop(&mut self) -> Option<(u64, u32)> {
        if self.in_buckets > 0 {
            while self.buckets[self.current].is_empty() {
                self.current += 1;
            }
            self.in_buckets -= 1;
            let item = self.buckets[self.current]
                .pop()
                .expect("the bucket is not empty");
            return Some((self.current as u64, item));
        }
        self.overflow.pop().map(|Reverse(entry)| entry)
    }
}
