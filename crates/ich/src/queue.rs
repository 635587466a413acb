//! A monotone priority queue (radix heap) for the propagation.
//!
//! Window propagation pops keys in non-decreasing order and never pushes a key below the
//! last one popped (a child window is never nearer than its parent, up to rounding), which
//! is what a radix heap needs. Non-negative `f64`s order like their bit patterns, so the
//! heap buckets by the highest bit in which a key differs from the last popped one:
//! pushes are O(1), and each entry moves down at most 64 buckets over its life. Keys that
//! rounding puts a hair below the last popped one are filed with it.

/// An entry: its key and a packed event code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Entry {
    pub key: f64,
    pub code: u32,
}

#[derive(Debug, Default)]
pub(crate) struct MonotoneQueue {
    buckets: Vec<Vec<Entry>>,
    last: u64,
    len: usize,
}

fn bits(key: f64) -> u64 {
    // Keys are distances: non-negative (and -0.0 counts as 0).
    if key > 0.0 { key.to_bits() } else { 0 }
}

fn bucket_of(key: u64, last: u64) -> usize {
    if key <= last {
        0
    } else {
        64 - (key ^ last).leading_zeros() as usize
    }
}

impl MonotoneQueue {
    pub fn clear(&mut self) {
        if self.buckets.len() != 65 {
            self.buckets = (0..65).map(|_| Vec::new()).collect();
        }
        for b in &mut self.buckets {
            b.clear();
        }
        self.last = 0;
        self.len = 0;
    }

    pub fn push(&mut self, entry: Entry) {
        let b = bucket_of(bits(entry.key), self.last);
        self.buckets[b].push(entry);
        self.len += 1;
    }

    pub fn pop(&mut self) -> Option<Entry> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let moved = std::mem::take(&mut self.buckets[i]);
            let min = moved.iter().map(|e| bits(e.key)).min().unwrap_or(self.last);
            self.last = min.max(self.last);
            for e in &moved {
                let b = bucket_of(bits(e.key), self.last);
                self.buckets[b].push(*e);
            }
            // Give the emptied bucket its allocation back.
            let mut moved = moved;
            moved.clear();
            if self.buckets[i].is_empty() {
                self.buckets[i] = moved;
            }
            // Entries moved down together pop in code order; ones pushed later with a key
            // at or below `last` pop last-in-first-out. Either way the order is
            // deterministic.
            self.buckets[0].sort_unstable_by_key(|e| std::cmp::Reverse(e.code));
        }
        self.len -= 1;
        self.buckets[0].pop()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_with_ties_by_code_and_files_slightly_smaller_keys_with_the_last() {
        let mut q = MonotoneQueue::default();
        q.clear();
        let keys = [3.0, 1.0, 2.0, 1.0, 10.0, 0.0, 2.5];
        for (i, &k) in keys.iter().enumerate() {
            q.push(Entry {
                key: k,
                code: i as u32,
            });
        }
        let mut out = Vec::new();
        while let Some(e) = q.pop() {
            out.push((e.key, e.code));
            if e.code == 2 {
                // A key a hair below the last popped one (rounding) still comes out.
                q.push(Entry {
                    key: 2.0 - 1e-16,
                    code: 99,
                });
            }
        }
        assert_eq!(
            out,
            vec![
                (0.0, 5),
                (1.0, 1),
                (1.0, 3),
                (2.0, 2),
                (2.0 - 1e-16, 99),
                (2.5, 6),
                (3.0, 0),
                (10.0, 4)
            ]
        );
    }
}
