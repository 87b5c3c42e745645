//! The position of each id among a scenario's robots or tasks (ids need not be `0..n`).

/// Positions by id (of a scenario's robots or tasks): `(id, position)` sorted by id.
#[derive(Debug, Clone, Default)]
pub struct IdIndex(Vec<(u32, usize)>);

impl IdIndex {
    /// Indexes `ids` by their order.
    pub fn new(ids: impl Iterator<Item = u32>) -> Self {
        let mut v: Vec<(u32, usize)> = ids.enumerate().map(|(k, id)| (id, k)).collect();
        v.sort_unstable();
        IdIndex(v)
    }

    /// The position of `id`.
    pub fn get(&self, id: u32) -> Option<usize> {
        self.0
            .binary_search_by_key(&id, |e| e.0)
            .ok()
            .map(|k| self.0[k].1)
    }
}
