//! Interval maths of the propagation: sorting a batch along its edge, where two windows
//! beat each other ([`Cover`]), trimming a window to what no neighbour beats, and
//! subtracting arc lists.

use crate::propagate::PAIR_SCAN;
use crate::window::Window;

/// The parts of a window's interval where its neighbours along the edge are strictly
/// shorter: at most three per neighbour (two crossings), [`PAIR_SCAN`] neighbours a side.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Cover {
    pub(crate) n: u8,
    pub(crate) parts: [(f64, f64); 6 * PAIR_SCAN],
}

impl Cover {
    fn push(&mut self, a: f64, b: f64) {
        if (self.n as usize) < self.parts.len() {
            self.parts[self.n as usize] = (a, b);
            self.n += 1;
        }
    }
}

/// The parts of `a` outside `b` (both sorted, disjoint interval lists), into `out`.
pub(crate) fn subtract(a: &[(f64, f64)], b: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    out.clear();
    let mut j = 0;
    for &(mut lo, hi) in a {
        while j < b.len() && b[j].1 <= lo {
            j += 1;
        }
        let mut i = j;
        while i < b.len() && b[i].0 < hi {
            if b[i].0 > lo {
                out.push((lo, b[i].0));
            }
            lo = lo.max(b[i].1);
            i += 1;
        }
        if lo < hi {
            out.push((lo, hi));
        }
    }
}

/// Sorts a batch along the edge (by interval start, then end). Windows reach a half-edge
/// mostly in order along it (the list holds them newest first), so an insertion sort over
/// the reversed list does little work; a long batch goes to the library sort.
pub(crate) fn sort_batch(batch: &mut [(f64, f64, u32)]) {
    if batch.len() > 48 {
        batch.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        return;
    }
    batch.reverse();
    insertion_sort(batch, |a, b| interval_less((a.0, a.1), (b.0, b.1)));
}

/// Intervals in order of start, then end.
#[inline]
pub(crate) fn interval_less(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// Sorts a short or nearly sorted slice (the library sort's set-up costs more there).
pub(crate) fn insertion_sort<T: Copy>(v: &mut [T], less: impl Fn(&T, &T) -> bool) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && less(&x, &v[j - 1]) {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// Whether the intervals `covered` (where other windows beat `w`) cover all of `w`'s
/// interval; trims the covered ends of `w` otherwise.
pub(crate) fn trim_covered(w: &mut Window, covered: &mut [(f64, f64)]) -> bool {
    if covered.is_empty() {
        return false;
    }
    covered.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    // Merge in place, then see what is left of [b0, b1].
    let mut m = 0;
    for i in 0..covered.len() {
        let (a, b) = covered[i];
        if m > 0 && a <= covered[m - 1].1 {
            covered[m - 1].1 = covered[m - 1].1.max(b);
        } else {
            covered[m] = (a, b);
            m += 1;
        }
    }
    let merged = &covered[..m];
    if merged.iter().any(|&(a, b)| a <= w.b0 && b >= w.b1) {
        return true;
    }
    if let Some(&(a, b)) = merged.first()
        && a <= w.b0
        && b > w.b0
    {
        w.b0 = b;
    }
    if let Some(&(a, b)) = merged.last()
        && b >= w.b1
        && a < w.b1
    {
        w.b1 = a;
    }
    !(w.b1 > w.b0)
}

/// Compares two windows on the same half-edge over their common interval: appends to
/// `ca` the parts where `b` is strictly shorter than `a`, and to `cb` those where `a` is.
/// The two distance functions cross where `|S − X| − |S' − X| = σ' − σ`, at most two points
/// of the edge (a hyperbola meets a line); between crossings the sign is read at the
/// midpoint, and the ends must agree (not strictly), so rounding in a root cannot hand a
/// part to the wrong window.
pub(crate) fn compare_pair(a: &Window, b: &Window, ca: &mut Cover, cb: &mut Cover) {
    let lo = a.b0.max(b.b0);
    let hi = a.b1.min(b.b1);
    if !(hi > lo) {
        return;
    }
    let (w, other) = (a, b);
    let k = other.sigma - w.sigma;
    let alpha = -2.0 * (w.sx - other.sx);
    let beta = w.sx * w.sx + w.sy * w.sy - other.sx * other.sx - other.sy * other.sy;
    let bk = beta - k * k;
    let qa = alpha * alpha - 4.0 * k * k;
    let qb = 2.0 * alpha * bk + 8.0 * k * k * other.sx;
    let qc = bk * bk - 4.0 * k * k * (other.sx * other.sx + other.sy * other.sy);
    // The roots, in order (NaN when absent).
    let (mut r0, mut r1) = (f64::NAN, f64::NAN);
    if qa.abs() > 1e-300 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            // Numerically stable pair of roots.
            let q = -0.5 * (qb + qb.signum() * sq);
            if q != 0.0 {
                (r0, r1) = (q / qa, qc / q);
            } else {
                r0 = -qb / (2.0 * qa);
            }
        }
    } else if qb != 0.0 {
        r0 = -qc / qb;
    }
    if r1 < r0 {
        (r0, r1) = (r1, r0);
    }
    let mut cuts = [lo; 4];
    let mut n = 1;
    for r in [r0, r1] {
        if r > lo && r < hi && r > cuts[n - 1] {
            cuts[n] = r;
            n += 1;
        }
    }
    cuts[n] = hi;
    n += 1;
    // Distances at the cuts, each computed once for both directions.
    let mut da = [0.0; 4];
    let mut db = [0.0; 4];
    for i in 0..n {
        da[i] = a.distance_at(cuts[i], 0.0);
        db[i] = b.distance_at(cuts[i], 0.0);
    }
    for i in 0..n - 1 {
        let m = 0.5 * (cuts[i] + cuts[i + 1]);
        let (ma, mb) = (a.distance_at(m, 0.0), b.distance_at(m, 0.0));
        if mb < ma && db[i] <= da[i] && db[i + 1] <= da[i + 1] {
            ca.push(cuts[i], cuts[i + 1]);
        } else if ma < mb && da[i] <= db[i] && da[i + 1] <= db[i + 1] {
            cb.push(cuts[i], cuts[i + 1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtract_keeps_the_parts_of_a_outside_b() {
        let mut out = Vec::new();
        subtract(
            &[(0.0, 10.0), (20.0, 30.0)],
            &[(2.0, 3.0), (9.0, 21.0)],
            &mut out,
        );
        assert_eq!(out, vec![(0.0, 2.0), (3.0, 9.0), (21.0, 30.0)]);
        subtract(&[(0.0, 1.0)], &[(-1.0, 2.0)], &mut out);
        assert!(out.is_empty());
        subtract(
            &[(f64::NEG_INFINITY, f64::INFINITY)],
            &[(0.0, 1.0), (2.0, 3.0)],
            &mut out,
        );
        assert_eq!(
            out,
            vec![(f64::NEG_INFINITY, 0.0), (1.0, 2.0), (3.0, f64::INFINITY)]
        );
        subtract(&[(0.0, 1.0)], &[], &mut out);
        assert_eq!(out, vec![(0.0, 1.0)]);
    }
}
