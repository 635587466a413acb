//! The propagation's priority queue: an indexed 4-ary min-heap with decrease-key.
//!
//! Items are dense ids (half-edges, then vertices), each in the heap at most once: queuing
//! an id already in it lowers its priority if the new one is smaller. A half-edge collects
//! windows with ever smaller keys as they arrive, so a heap with one entry per id pops
//! each batch once, where a heap of entries pops every stale key too (nine in ten on a
//! scanned mesh). Priorities are small integers (the propagation's distance buckets), and
//! equal priorities pop in id order, so runs are deterministic.

/// Marks an id that is not in the heap.
const ABSENT: u32 = u32::MAX;

/// Branching factor: shallower than binary, and four children share a cache line.
const D: usize = 4;

/// An indexed min-heap of `(priority, id)`, each entry one `u64` (priority above id), so
/// that one integer comparison orders by priority, then id.
#[derive(Debug, Default)]
pub(crate) struct IndexedHeap {
    heap: Vec<u64>,
    /// Per id, its slot in `heap`, or [`ABSENT`].
    pos: Vec<u32>,
}

#[inline]
fn entry(prio: u32, id: u32) -> u64 {
    ((prio as u64) << 32) | id as u64
}

#[inline]
fn id_of(e: u64) -> u32 {
    e as u32
}

impl IndexedHeap {
    /// Empties the heap and makes room for ids `0..n`.
    pub fn reset(&mut self, n: usize) {
        for &e in &self.heap {
            self.pos[id_of(e) as usize] = ABSENT;
        }
        self.heap.clear();
        if self.pos.len() != n {
            self.pos.clear();
            self.pos.resize(n, ABSENT);
        }
    }

    /// Queues `id` under `prio`, or lowers its priority if it is queued under a larger one.
    #[inline]
    pub fn push_or_decrease(&mut self, id: u32, prio: u32) {
        let p = self.pos[id as usize];
        let e = entry(prio, id);
        if p == ABSENT {
            self.heap.push(e);
            self.sift_up(self.heap.len() - 1);
        } else if e < self.heap[p as usize] {
            self.heap[p as usize] = e;
            self.sift_up(p as usize);
        }
    }

    /// Removes and returns the smallest `(priority, id)`.
    pub fn pop(&mut self) -> Option<(u32, u32)> {
        let top = *self.heap.first()?;
        self.pos[id_of(top) as usize] = ABSENT;
        let last = self.heap.pop()?;
        if !self.heap.is_empty() {
            self.fill_hole(last);
        }
        Some(((top >> 32) as u32, id_of(top)))
    }

    /// Refills the empty root with `last` bottom-up (Floyd): the hole sinks along the
    /// smaller children to a leaf, then `last` rises from there. `last` came from the
    /// bottom, so it rarely rises far, and each level costs one comparison fewer than
    /// sifting `last` down from the root. The result is the same heap order (entries are
    /// distinct integers).
    fn fill_hole(&mut self, last: u64) {
        let n = self.heap.len();
        let mut i = 0;
        loop {
            let first = D * i + 1;
            if first >= n {
                break;
            }
            let mut best = first;
            for c in first + 1..(first + D).min(n) {
                if self.heap[c] < self.heap[best] {
                    best = c;
                }
            }
            self.heap[i] = self.heap[best];
            self.pos[id_of(self.heap[i]) as usize] = i as u32;
            i = best;
        }
        self.heap[i] = last;
        self.sift_up(i);
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / D;
            if item >= self.heap[parent] {
                break;
            }
            self.heap[i] = self.heap[parent];
            self.pos[id_of(self.heap[i]) as usize] = i as u32;
            i = parent;
        }
        self.heap[i] = item;
        self.pos[id_of(item) as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_by_priority_then_id_and_a_requeued_id_keeps_its_smallest_priority() {
        let mut q = IndexedHeap::default();
        q.reset(10);
        for (id, k) in [
            (3, 30),
            (1, 10),
            (2, 20),
            (4, 10),
            (9, 100),
            (5, 0),
            (6, 25),
        ] {
            q.push_or_decrease(id, k);
        }
        // Lowering works, raising is ignored.
        q.push_or_decrease(9, 5);
        q.push_or_decrease(5, 70);
        let mut out = Vec::new();
        while let Some(e) = q.pop() {
            out.push(e);
            if e.1 == 2 {
                // An id popped before can be queued again.
                q.push_or_decrease(1, 22);
            }
        }
        assert_eq!(
            out,
            vec![
                (0, 5),
                (5, 9),
                (10, 1),
                (10, 4),
                (20, 2),
                (22, 1),
                (25, 6),
                (30, 3)
            ]
        );
        // Reset clears whatever was left.
        q.push_or_decrease(7, 1);
        q.reset(10);
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn random_priorities_pop_sorted_each_id_under_its_least() {
        let mut q = IndexedHeap::default();
        q.reset(1000);
        let mut state = 7u64;
        let mut best = vec![u32::MAX; 1000];
        for _ in 0..5000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let id = (state >> 33) as u32 % 1000;
            // Few distinct priorities, so that ties by id are exercised.
            let prio = (state >> 20) as u32 % 64;
            q.push_or_decrease(id, prio);
            best[id as usize] = best[id as usize].min(prio);
        }
        let mut last = (0, 0);
        let mut n = 0;
        while let Some(e) = q.pop() {
            assert!(e >= last, "{e:?} after {last:?}");
            assert_eq!(e.0, best[e.1 as usize]);
            last = e;
            n += 1;
        }
        assert_eq!(n, best.iter().filter(|&&b| b != u32::MAX).count());
    }
}
