//! The propagation's priority queue: distance buckets, each swept in id order.
//!
//! Items are dense ids (half-edges, then vertices), each queued at most once under a
//! bucket number: queuing an id already queued moves it to a smaller bucket, never to a
//! larger one. A half-edge collects windows with ever smaller keys as they arrive, so one
//! entry per id pops each batch once. Within a bucket, the least id pops first, so the
//! per-id arrays are walked in memory order where exact distance order would jump from
//! front to front, and a window's children, queued on neighbouring half-edges, mostly pop
//! while their data is still in cache (a plain sweep that leaves ids queued behind it
//! for a second pass pops fewer times but misses the cache more). The next
//! [`RING`] buckets are bitsets (a bit per id, and a bit per nonzero word to skip empty
//! stretches); later ones wait in an indexed heap. Runs are deterministic.

/// Marks an id that is not queued.
const ABSENT: u32 = u32::MAX;

/// The largest bucket: larger ones are queued under it.
const LAST: u32 = u32::MAX - 1;

/// Buckets held as bitsets: the current one and the next few (a window's key mostly
/// exceeds its parent's by at most an edge, under a bucket's width of four mean edges;
/// larger steps wait in the heap, which only costs time).
const RING: u32 = 4;

/// One bucket: a bit per id, a bit per nonzero word of those, and how many are set.
#[derive(Debug, Default)]
struct Bits {
    words: Vec<u64>,
    summary: Vec<u64>,
    count: usize,
}

impl Bits {
    fn sized(n: usize) -> Self {
        let nw = n.div_ceil(64);
        Bits {
            words: vec![0; nw],
            summary: vec![0; nw.div_ceil(64)],
            count: 0,
        }
    }

    #[inline]
    fn set(&mut self, id: u32) {
        let (w, b) = (id as usize / 64, id % 64);
        if self.words[w] == 0 {
            self.summary[w / 64] |= 1 << (w % 64);
        }
        self.words[w] |= 1 << b;
        self.count += 1;
    }

    #[inline]
    fn clear(&mut self, id: u32) {
        let (w, b) = (id as usize / 64, id % 64);
        self.words[w] &= !(1 << b);
        if self.words[w] == 0 {
            self.summary[w / 64] &= !(1 << (w % 64));
        }
        self.count -= 1;
    }

    /// The first id at or after `from` that is set, if any.
    fn next_from(&self, from: usize) -> Option<u32> {
        let w = from / 64;
        if w >= self.words.len() {
            return None;
        }
        let first = self.words[w] & (!0u64 << (from % 64));
        if first != 0 {
            return Some((w * 64 + first.trailing_zeros() as usize) as u32);
        }
        // The next nonzero word, from the summary.
        let w1 = w + 1;
        let mut s = w1 / 64;
        if s >= self.summary.len() {
            return None;
        }
        let mut bits = self.summary[s] & (!0u64 << (w1 % 64));
        loop {
            if bits != 0 {
                let wi = s * 64 + bits.trailing_zeros() as usize;
                return Some((wi * 64 + self.words[wi].trailing_zeros() as usize) as u32);
            }
            s += 1;
            if s >= self.summary.len() {
                return None;
            }
            bits = self.summary[s];
        }
    }
}

/// The propagation's queue: buckets `base .. base + RING` as bitsets, later ones in a
/// heap. Pops return the bucket an id was queued under (below `base` for one queued
/// late, which joins the current bucket) and the id, the least id of the least bucket.
#[derive(Debug, Default)]
pub(crate) struct BucketQueue {
    /// Per id, the bucket it is queued under, or [`ABSENT`].
    slot: Vec<u32>,
    ring: Vec<Bits>,
    base: u32,
    /// No id below this is queued in bucket `base`.
    low: usize,
    far: IndexedHeap,
    len: usize,
}

impl BucketQueue {
    /// Empties the queue and makes room for ids `0..n`: O(queued ids + n / 1024) when `n`
    /// is unchanged (the summary words are scanned), else a reallocation.
    pub fn reset(&mut self, n: usize) {
        if self.slot.len() != n {
            *self = BucketQueue {
                slot: vec![ABSENT; n],
                ring: (0..RING).map(|_| Bits::sized(n)).collect(),
                ..BucketQueue::default()
            };
            self.far.reset(n);
            return;
        }
        for bits in &mut self.ring {
            let mut from = 0;
            while let Some(id) = bits.next_from(from) {
                bits.clear(id);
                self.slot[id as usize] = ABSENT;
                from = id as usize + 1;
            }
        }
        while let Some((_, id)) = self.far.pop() {
            self.slot[id as usize] = ABSENT;
        }
        self.base = 0;
        self.low = 0;
        self.len = 0;
    }

    /// The ring bucket that holds bucket `b` (`b < base + RING`; one below `base` waits
    /// in the current bucket).
    #[inline]
    fn ring_of(&self, b: u32) -> usize {
        (b.max(self.base) % RING) as usize
    }

    /// Whether bucket `b` lies beyond the ring (`base + RING` computed without overflow).
    #[inline]
    fn is_far(&self, b: u32) -> bool {
        b as u64 >= self.base as u64 + RING as u64
    }

    /// Queues `id` under bucket `b`, or moves it there from a larger bucket. Buckets above
    /// [`LAST`] share bucket `LAST` (`u32::MAX` marks an id that is not queued).
    #[inline]
    pub fn push_or_decrease(&mut self, id: u32, b: u32) {
        let b = b.min(LAST);
        let cur = self.slot[id as usize];
        if cur != ABSENT {
            if cur <= b {
                return;
            }
            if self.is_far(cur) {
                self.far.remove(id);
            } else {
                let r = self.ring_of(cur);
                self.ring[r].clear(id);
            }
        } else {
            self.len += 1;
        }
        self.slot[id as usize] = b;
        if self.is_far(b) {
            self.far.push_or_decrease(id, b);
        } else {
            if b <= self.base {
                self.low = self.low.min(id as usize);
            }
            let r = self.ring_of(b);
            self.ring[r].set(id);
        }
    }

    /// Removes and returns the least id of the least bucket.
    pub fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len == 0 {
            return None;
        }
        loop {
            let r = (self.base % RING) as usize;
            if self.ring[r].count > 0 {
                let bits = &mut self.ring[r];
                // No id below `low` is set in this bucket, so this is its least.
                let id = bits.next_from(self.low)?;
                bits.clear(id);
                self.low = id as usize + 1;
                self.len -= 1;
                let b = std::mem::replace(&mut self.slot[id as usize], ABSENT);
                return Some((b, id));
            }
            // The current bucket is empty: move on (straight to the heap's least bucket
            // when the ring is empty), taking in what the heap holds for the ring.
            let ring_empty = self.ring.iter().all(|bits| bits.count == 0);
            self.base = match (ring_empty, self.far.min_prio()) {
                (true, Some(m)) => m,
                _ => self.base + 1,
            };
            self.low = 0;
            while let Some(m) = self.far.min_prio() {
                if self.is_far(m) {
                    break;
                }
                let (_, id) = self.far.pop()?;
                let r = self.ring_of(m);
                self.ring[r].set(id);
            }
        }
    }
}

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

    /// The smallest priority queued.
    pub fn min_prio(&self) -> Option<u32> {
        self.heap.first().map(|&e| (e >> 32) as u32)
    }

    /// Takes `id` out of the heap if it is in it.
    pub fn remove(&mut self, id: u32) {
        let p = self.pos[id as usize];
        if p == ABSENT {
            return;
        }
        self.pos[id as usize] = ABSENT;
        let Some(last) = self.heap.pop() else {
            return;
        };
        let p = p as usize;
        if p < self.heap.len() {
            // `last` fills the hole: it may need to go up or down.
            self.heap[p] = last;
            self.sift_up(p);
            let q = self.pos[id_of(last) as usize] as usize;
            self.sift_down(q);
        }
    }

    /// The smallest of slot `i`'s children, if it has any.
    #[inline]
    fn min_child(&self, i: usize) -> Option<usize> {
        let n = self.heap.len();
        let first = D * i + 1;
        if first >= n {
            return None;
        }
        let mut best = first;
        for c in first + 1..(first + D).min(n) {
            if self.heap[c] < self.heap[best] {
                best = c;
            }
        }
        Some(best)
    }

    fn sift_down(&mut self, mut i: usize) {
        let item = self.heap[i];
        while let Some(best) = self.min_child(i) {
            if self.heap[best] >= item {
                break;
            }
            self.heap[i] = self.heap[best];
            self.pos[id_of(self.heap[i]) as usize] = i as u32;
            i = best;
        }
        self.heap[i] = item;
        self.pos[id_of(item) as usize] = i as u32;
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
        let mut i = 0;
        while let Some(best) = self.min_child(i) {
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

    /// What the tests drive of either queue.
    trait Queue: Default {
        fn reset(&mut self, n: usize);
        fn push_or_decrease(&mut self, id: u32, prio: u32);
        fn pop(&mut self) -> Option<(u32, u32)>;
    }

    impl Queue for BucketQueue {
        fn reset(&mut self, n: usize) {
            BucketQueue::reset(self, n)
        }
        fn push_or_decrease(&mut self, id: u32, prio: u32) {
            BucketQueue::push_or_decrease(self, id, prio)
        }
        fn pop(&mut self) -> Option<(u32, u32)> {
            BucketQueue::pop(self)
        }
    }

    impl Queue for IndexedHeap {
        fn reset(&mut self, n: usize) {
            IndexedHeap::reset(self, n)
        }
        fn push_or_decrease(&mut self, id: u32, prio: u32) {
            IndexedHeap::push_or_decrease(self, id, prio)
        }
        fn pop(&mut self) -> Option<(u32, u32)> {
            IndexedHeap::pop(self)
        }
    }

    /// Queues `pushes` (id, priority) in order, then pops everything, queuing `requeue`
    /// right after id `after` pops; returns the pops.
    fn scripted<Q: Queue>(
        q: &mut Q,
        n: usize,
        pushes: &[(u32, u32)],
        after: u32,
        requeue: (u32, u32),
    ) -> Vec<(u32, u32)> {
        q.reset(n);
        for &(id, p) in pushes {
            q.push_or_decrease(id, p);
        }
        let mut out = Vec::new();
        while let Some(e) = q.pop() {
            out.push(e);
            if e.1 == after {
                q.push_or_decrease(requeue.0, requeue.1);
            }
        }
        out
    }

    /// Queues `count` random (id, priority) pairs, priorities below `prios` (few, so that
    /// ties by id are exercised), then checks that the pops come sorted by (priority, id),
    /// each queued id once, under its least priority.
    fn random_pops_sorted_each_id_once_under_its_least<Q: Queue>(
        n: usize,
        count: usize,
        prios: u32,
        seed: u64,
    ) {
        let mut q = Q::default();
        q.reset(n);
        let mut state = seed;
        let mut best = vec![u32::MAX; n];
        for _ in 0..count {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let id = (state >> 33) as u32 % n as u32;
            let prio = (state >> 20) as u32 % prios;
            q.push_or_decrease(id, prio);
            best[id as usize] = best[id as usize].min(prio);
        }
        let mut last = (0, 0);
        let mut popped = 0;
        let mut seen = vec![false; n];
        while let Some(e) = q.pop() {
            assert!(e >= last, "{e:?} after {last:?}");
            assert_eq!(e.0, best[e.1 as usize]);
            assert!(!seen[e.1 as usize], "{} popped twice", e.1);
            seen[e.1 as usize] = true;
            last = e;
            popped += 1;
        }
        assert_eq!(popped, best.iter().filter(|&&b| b != u32::MAX).count());
    }

    #[test]
    fn buckets_pop_in_order_least_id_first_and_far_buckets_come_back() {
        let mut q = BucketQueue::default();
        // Moving to a smaller bucket works (from the heap and within the ring), to a
        // larger one is ignored; 1 queued below the current bucket (once 70 popped) joins
        // it and is its least id then.
        let pushes = [
            (200, 0),
            (5, 0),
            (70, 1),
            (9, 1),
            (250, 9),
            (3, 100),
            (130, 2),
            (250, 1),
            (3, 50),
            (5, 7),
        ];
        let out = scripted(&mut q, 300, &pushes, 70, (1, 0));
        let want = [
            (0, 5),
            (0, 200),
            (1, 9),
            (1, 70),
            (0, 1),
            (1, 250),
            (2, 130),
            (50, 3),
        ];
        assert_eq!(out, want);
        q.push_or_decrease(7, 3);
        q.push_or_decrease(8, 1000);
        q.reset(300);
        assert_eq!(q.pop(), None);
        q.push_or_decrease(7, 2);
        assert_eq!(q.pop(), Some((2, 7)));
        assert_eq!(q.pop(), None);
    }

    /// Interleaved pushes and pops against a model: queued ids in a sorted set by
    /// (effective bucket, id), where an id queued below the bucket last popped takes that
    /// bucket (it joins the current one), buckets above [`LAST`] are `LAST`, and a pop
    /// returns the id's own bucket. Buckets below, near and far beyond the current one, and
    /// (one run in four) at the very top of the range, `u32::MAX` included.
    #[test]
    fn interleaved_pushes_and_pops_match_a_sorted_set_model() {
        use std::collections::BTreeSet;
        for seed in 0..400u64 {
            let n = [1usize, 63, 64, 65, 300, 4097][seed as usize % 6];
            let top = seed % 4 == 0;
            let mut q = BucketQueue::default();
            q.reset(n);
            let mut raw = vec![ABSENT; n];
            let mut set = BTreeSet::new();
            let mut cur = 0u32;
            let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
            let mut next = move || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state
            };
            for _ in 0..4000 {
                let r = next();
                if r % 100 < 55 {
                    let id = (next() % n as u64) as u32;
                    let base = if top { u32::MAX - 12 } else { cur };
                    let base = base.max(cur);
                    let b = match next() % 10 {
                        0 => base.saturating_sub((next() % 6) as u32),
                        1..=5 => base.saturating_add((next() % 8) as u32),
                        6 | 7 => base.saturating_add((next() % 200) as u32),
                        _ => base.saturating_add((next() % (1 << 20)) as u32),
                    };
                    q.push_or_decrease(id, b);
                    let b = b.min(LAST);
                    let old = raw[id as usize];
                    if old == ABSENT || b < old {
                        if old != ABSENT {
                            set.remove(&(old.max(cur), id));
                        }
                        raw[id as usize] = b;
                        set.insert((b.max(cur), id));
                    }
                } else {
                    let want = set.pop_first().map(|(e, id)| {
                        cur = e;
                        (std::mem::replace(&mut raw[id as usize], ABSENT), id)
                    });
                    assert_eq!(q.pop(), want, "seed {seed}");
                }
            }
            while let Some((_, id)) = set.pop_first() {
                let b = std::mem::replace(&mut raw[id as usize], ABSENT);
                assert_eq!(q.pop(), Some((b, id)), "seed {seed}, draining");
            }
            assert_eq!(q.pop(), None);
        }
    }

    #[test]
    fn buckets_at_the_top_of_the_range_pop_and_a_lowered_one_is_not_counted_twice() {
        let mut q = BucketQueue::default();
        q.reset(4);
        q.push_or_decrease(0, u32::MAX);
        assert_eq!(q.pop(), Some((LAST, 0)));
        assert_eq!(q.pop(), None);
        q.push_or_decrease(0, u32::MAX);
        q.push_or_decrease(0, 2);
        assert_eq!(q.pop(), Some((2, 0)));
        assert_eq!(q.pop(), None);
        // The ring's end past u32::MAX: lowering within the ring there.
        q.reset(4);
        q.push_or_decrease(1, u32::MAX - 2);
        assert_eq!(q.pop(), Some((u32::MAX - 2, 1)));
        q.push_or_decrease(0, u32::MAX - 1);
        q.push_or_decrease(0, u32::MAX - 2);
        assert_eq!(q.pop(), Some((u32::MAX - 2, 0)));
        q.push_or_decrease(3, u32::MAX - 1);
        assert_eq!(q.pop(), Some((u32::MAX - 1, 3)));
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn random_buckets_pop_sorted_each_id_once_under_its_least() {
        random_pops_sorted_each_id_once_under_its_least::<BucketQueue>(5000, 20000, 40, 11);
    }

    #[test]
    fn heap_removal_keeps_the_heap_order() {
        let mut q = IndexedHeap::default();
        q.reset(100);
        for id in 0..100u32 {
            q.push_or_decrease(id, (id * 37) % 101);
        }
        for id in (0..100u32).step_by(3) {
            q.remove(id);
        }
        q.remove(1000 % 100);
        let mut out = Vec::new();
        while let Some(e) = q.pop() {
            out.push(e);
        }
        let mut want: Vec<(u32, u32)> = (0..100u32)
            .filter(|id| id % 3 != 0 && *id != 0)
            .map(|id| ((id * 37) % 101, id))
            .collect();
        want.sort();
        assert_eq!(out, want);
    }

    #[test]
    fn pops_by_priority_then_id_and_a_requeued_id_keeps_its_smallest_priority() {
        let mut q = IndexedHeap::default();
        // Lowering works, raising is ignored; an id popped before can be queued again
        // (1, once 2 popped).
        let pushes = [
            (3, 30),
            (1, 10),
            (2, 20),
            (4, 10),
            (9, 100),
            (5, 0),
            (6, 25),
            (9, 5),
            (5, 70),
        ];
        let out = scripted(&mut q, 10, &pushes, 2, (1, 22));
        let want = [
            (0, 5),
            (5, 9),
            (10, 1),
            (10, 4),
            (20, 2),
            (22, 1),
            (25, 6),
            (30, 3),
        ];
        assert_eq!(out, want);
        // Reset clears whatever was left.
        q.push_or_decrease(7, 1);
        q.reset(10);
        assert_eq!(q.pop(), None);
    }

    #[test]
    fn random_priorities_pop_sorted_each_id_once_under_its_least() {
        random_pops_sorted_each_id_once_under_its_least::<IndexedHeap>(1000, 5000, 64, 7);
    }
}
