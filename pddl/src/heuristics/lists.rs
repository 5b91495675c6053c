//! Lists of ids packed into one buffer (compressed rows): the relaxed tasks' preconditions,
//! effects and their inverses, read without a pointer chase per list.

/// `len()` lists of `u32`, list `i` at `items[start[i]..start[i + 1]]`.
#[derive(Clone, Debug, Default)]
pub struct Lists {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Lists {
    /// The lists in order.
    pub fn from_rows<'a>(rows: impl IntoIterator<Item = &'a [u32]>) -> Self {
        let mut lists = Lists {
            start: vec![0],
            items: Vec::new(),
        };
        for row in rows {
            lists.items.extend_from_slice(row);
            lists.start.push(lists.items.len() as u32);
        }
        lists
    }

    /// For each of `count` ids, the rows of `self` that contain it, in row order.
    pub fn inverse(&self, count: usize) -> Self {
        let mut rows = vec![Vec::new(); count];
        for row in 0..self.len() {
            for &item in self.get(row) {
                rows[item as usize].push(row as u32);
            }
        }
        Lists::from_rows(rows.iter().map(Vec::as_slice))
    }

    /// How many lists.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// List `row`.
    #[inline]
    pub fn get(&self, row: usize) -> &[u32] {
        &self.items[self.start[row] as usize..self.start[row + 1] as usize]
    }
}

/// Calls `visit` with every fact below `facts` that holds in `state`, in id order.
#[inline]
pub fn for_each_true(state: &[u64], facts: usize, mut visit: impl FnMut(u32)) {
    for (word_index, &word) in state.iter().enumerate() {
        let mut bits = word;
        while bits != 0 {
            let fact = word_index * 64 + bits.trailing_zeros() as usize;
            if fact >= facts {
                return;
            }
            bits &= bits - 1;
            visit(fact as u32);
        }
    }
}
