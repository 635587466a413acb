//! The propagation's priority queue: an indexed 4-ary min-heap with decrease-key.
//!
//! Items are dense ids (half-edges, then vertices), each in the heap at most once: queuing
//! an id already in it lowers its key if the new one is smaller. A half-edge collects
//! windows with ever smaller keys as they arrive, so a heap with one entry per id pops
//! each batch once, where a heap of entries pops every stale key too (nine in ten on a
//! scanned mesh). The heap holds the front only (a few thousand entries), so it stays in
//! cache. Equal keys pop in id order, so runs are deterministic.

/// Marks an id that is not in the heap.
const ABSENT: u32 = u32::MAX;

/// Branching factor: shallower than binary, and four children share a cache line or two.
const D: usize = 4;

/// An indexed min-heap of `(key, id)`.
#[derive(Debug, Default)]
pub(crate) struct IndexedHeap {
    heap: Vec<(f64, u32)>,
    /// Per id, its slot in `heap`, or [`ABSENT`].
    pos: Vec<u32>,
}

#[inline]
fn less(a: (f64, u32), b: (f64, u32)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl IndexedHeap {
    /// Empties the heap and makes room for ids `0..n`.
    pub fn reset(&mut self, n: usize) {
        for &(_, id) in &self.heap {
            self.pos[id as usize] = ABSENT;
        }
        self.heap.clear();
        if self.pos.len() != n {
            self.pos.clear();
            self.pos.resize(n, ABSENT);
        }
    }

    /// Queues `id` under `key`, or lowers its key if it is queued under a larger one.
    #[inline]
    pub fn push_or_decrease(&mut self, id: u32, key: f64) {
        let p = self.pos[id as usize];
        if p == ABSENT {
            self.heap.push((key, id));
            self.sift_up(self.heap.len() - 1);
        } else if key < self.heap[p as usize].0 {
            self.heap[p as usize].0 = key;
            self.sift_up(p as usize);
        }
    }

    /// Removes and returns the smallest `(key, id)`.
    pub fn pop(&mut self) -> Option<(f64, u32)> {
        let top = *self.heap.first()?;
        self.pos[top.1 as usize] = ABSENT;
        let last = self.heap.pop()?;
        if !self.heap.is_empty() {
            self.fill_hole(last);
        }
        Some(top)
    }

    /// Refills the empty root with `last` bottom-up (Floyd): the hole sinks along the
    /// smaller children to a leaf, then `last` rises from there. `last` came from the
    /// bottom, so it rarely rises far, and each level costs one comparison fewer than
    /// sifting `last` down from the root. The result is the same heap order (keys and ids
    /// are totally ordered).
    fn fill_hole(&mut self, last: (f64, u32)) {
        let n = self.heap.len();
        let mut i = 0;
        loop {
            let first = D * i + 1;
            if first >= n {
                break;
            }
            let mut best = first;
            for c in first + 1..(first + D).min(n) {
                if less(self.heap[c], self.heap[best]) {
                    best = c;
                }
            }
            self.heap[i] = self.heap[best];
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = best;
        }
        self.heap[i] = last;
        self.sift_up(i);
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / D;
            if !less(item, self.heap[parent]) {
                break;
            }
            self.heap[i] = self.heap[parent];
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = parent;
        }
        self.heap[i] = item;
        self.pos[item.1 as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_ties_by_id_and_a_requeued_id_keeps_its_smallest_key() {
        let mut q = IndexedHeap::default();
        q.reset(10);
        for (id, k) in [
            (3, 3.0),
            (1, 1.0),
            (2, 2.0),
            (4, 1.0),
            (9, 10.0),
            (5, 0.0),
            (6, 2.5),
        ] {
            q.push_or_decrease(id, k);
        }
        // Lowering works, raising is ignored.
        q.push_or_decrease(9, 0.5);
        q.push_or_decrease(5, 7.0);
        let mut out = Vec::new();
        while let Some(e) = q.pop() {
            out.push(e);
            if e.1 == 2 {
                // An id popped before can be queued again.
                q.push_or_decrease(1, 2.25);
            }
        }
        assert_eq!(
            out,
            vec![
                (0.0, 5),
                (0.5, 9),
                (1.0, 1),
                (1.0, 4),
                (2.0, 2),
                (2.25, 1),
                (2.5, 6),
                (3.0, 3)
            ]
        );
        // Reset clears whatever was left.
        q.push_or_decrease(7, 1.0);
        q.reset(10);
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn random_keys_pop_sorted() {
        let mut q = IndexedHeap::default();
        q.reset(1000);
        let mut state = 7u64;
        let mut best = vec![f64::INFINITY; 1000];
        for _ in 0..5000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let id = (state >> 33) as u32 % 1000;
            let key = (state >> 11) as f64 / (1u64 << 53) as f64;
            q.push_or_decrease(id, key);
            best[id as usize] = best[id as usize].min(key);
        }
        let mut last = (f64::NEG_INFINITY, 0);
        let mut n = 0;
        while let Some(e) = q.pop() {
            assert!(!less(e, last), "{e:?} after {last:?}");
            assert_eq!(e.0, best[e.1 as usize]);
            last = e;
            n += 1;
        }
        assert_eq!(n, best.iter().filter(|b| b.is_finite()).count());
    }
}
