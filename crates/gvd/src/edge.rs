//! The bisector points on one mesh edge, from the candidate paths restricted to it
//! ([`ich::EdgePath`]): the lower envelope of the pieces `σ + sqrt((t − p)² + q²)` over the
//! edge's arc length, and every point where the site of the envelope changes. Two pieces
//! cross where a quadratic vanishes (the equation squared twice), polished by Newton steps
//! on the unsquared difference; so the points are exact to rounding and none is missed,
//! however small the stretch of a cell on the edge (no sampling).

use ich::EdgePath;

/// Work space of [`switches`], kept per worker between edges.
#[derive(Default)]
pub(crate) struct Scratch {
    pieces: Vec<EdgePath>,
    breaks: Vec<f64>,
    events: Vec<(f64, usize, usize)>,
    active: Vec<usize>,
    sites: Vec<usize>,
    /// Per site of a cut: its least piece's (distance, slope) at the cut's start.
    values: Vec<((f64, f64), usize)>,
    /// Give up (leaving the output empty) once this instant has passed: the caller then
    /// discards the whole diagram. Checked every few thousand steps.
    pub deadline: Option<std::time::Instant>,
    /// Give up the same way once this token is triggered (looked at as often).
    pub interrupt: Option<ich::Interrupt>,
}

/// Steps of [`switches`] between two looks at the clock.
const DEADLINE_STRIDE: usize = 4096;

/// Appends to `out` the site changes `(s, before, after)` of the lower envelope of `paths`
/// along an edge of length `length`, `s` the arc length over `length` (in `[0, 1]`), in
/// order, from the tail vertex's label `first` to the tip's `last` (a change at an end where
/// the vertex's label ties with the envelope's). Stretches no path reaches carry the label
/// `unreached`. Pieces of one site whose parameters agree within `tol` are one function; a
/// crossing counts where the two pieces are their sites' least and equal to rounding
/// (1e-13 relative).
///
/// Returns whether two sites have pieces of the same function (to `tol`) over a common
/// stretch: sources that are mirror images across the edge's line, whose bisector runs
/// along the edge there (the faces resolve such ties, `FaceCtx::resolve_edge_ties`).
///
/// Pieces that cannot reach the envelope are dropped first: a piece's least value on its
/// stretch (`σ` plus the distance from its point to the stretch) above an upper bound of
/// the envelope (from the pieces reaching the whole edge, each 1-Lipschitz along it).
/// Pieces of one site with the same function (one geodesic seen from both faces, or split
/// into windows) are merged. Every crossing of two sites' pieces is computed once; then
/// the edge is cut where pieces start and end, on each cut the current site is the least
/// (then the one falling faster), and a crossing changes it where both pieces are their
/// site's least and the other site falls below; pieces of one site trading places (at a
/// shadow boundary they touch) change nothing.
pub(crate) fn switches(
    paths: &[EdgePath],
    length: f64,
    [first, last]: [u32; 2],
    tol: f64,
    unreached: u32,
    scratch: &mut Scratch,
    out: &mut Vec<(f64, u32, u32)>,
) -> bool {
    out.clear();
    if !(length > 0.0) {
        return false;
    }
    let Scratch {
        pieces,
        breaks,
        events,
        active,
        sites,
        values,
        deadline,
        interrupt,
    } = scratch;
    let deadline = *deadline;
    let interrupt = interrupt.as_ref();
    let mut steps = 0usize;
    // Counts one step; true once the deadline has passed or the interrupt was triggered
    // (looked at every few thousand).
    let mut late = move || {
        if deadline.is_none() && interrupt.is_none() {
            return false;
        }
        steps += 1;
        steps.is_multiple_of(DEADLINE_STRIDE)
            && (interrupt.is_some_and(ich::Interrupt::is_triggered)
                || deadline.is_some_and(|d| std::time::Instant::now() >= d))
    };
    // An upper bound of the envelope: the least whole-edge piece at each end, continued
    // 1-Lipschitz towards the other.
    let whole = |p: &EdgePath| p.lo <= 0.0 && p.hi >= length;
    let least = |t: f64| {
        paths
            .iter()
            .filter(|p| whole(p))
            .map(|p| p.distance_at(t))
            .fold(f64::INFINITY, f64::min)
    };
    let upper = 0.5 * (least(0.0) + least(length) + length);
    pieces.clear();
    pieces.extend(paths.iter().copied().filter(|p| {
        let gap = (p.lo - p.p).max(p.p - p.hi).max(0.0);
        !(p.sigma + (gap * gap + p.q * p.q).sqrt() > upper + tol) && p.lo <= p.hi
    }));
    for p in pieces.iter_mut() {
        p.q = p.q.abs();
    }
    // Merge one site's pieces of one function whose stretches overlap or touch.
    pieces.sort_by(|a, b| {
        (a.source, a.sigma, a.p, a.q, a.lo)
            .partial_cmp(&(b.source, b.sigma, b.p, b.q, b.lo))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    pieces.dedup_by(|p, m| {
        let same = m.source == p.source
            && (m.sigma - p.sigma).abs() <= tol
            && (m.p - p.p).abs() <= tol
            && (m.q - p.q).abs() <= tol
            && p.lo <= m.hi + tol
            && m.lo <= p.hi + tol;
        if same {
            m.lo = m.lo.min(p.lo);
            m.hi = m.hi.max(p.hi);
        }
        same
    });
    let pieces = &pieces[..];
    breaks.clear();
    breaks.extend([0.0, length]);
    for p in pieces {
        for t in [p.lo, p.hi] {
            if t > 0.0 && t < length {
                breaks.push(t);
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    // Every crossing of two sites' pieces inside both stretches.
    events.clear();
    let mut tied = false;
    for i in 0..pieces.len() {
        for j in i + 1..pieces.len() {
            if late() {
                out.clear();
                return false;
            }
            let (a, b) = (&pieces[i], &pieces[j]);
            if a.source == b.source {
                continue;
            }
            let (lo, hi) = (a.lo.max(b.lo), a.hi.min(b.hi));
            if !(lo < hi) {
                continue;
            }
            tied |= (a.sigma - b.sigma).abs() <= tol
                && (a.p - b.p).abs() <= tol
                && (a.q - b.q).abs() <= tol;
            // The difference is 2-Lipschitz: of one sign at both ends and farther from 0
            // than it can travel between them, it has no root.
            let (hl, hh) = (
                b.distance_at(lo) - a.distance_at(lo),
                b.distance_at(hi) - a.distance_at(hi),
            );
            if (hl > tol && hh > tol || hl < -tol && hh < -tol)
                && hl.abs() + hh.abs() > 2.0 * (hi - lo) + tol
            {
                continue;
            }
            for r in roots(a, b, tol) {
                if r > lo && r < hi {
                    events.push((r, i, j));
                }
            }
        }
    }
    events.sort_by(|x, y| x.0.total_cmp(&y.0));
    // The label so far: the tail vertex's at the start.
    let mut label: Option<u32> = Some(first);
    let change = |label: &mut Option<u32>, t: f64, site: u32, out: &mut Vec<(f64, u32, u32)>| {
        if let Some(before) = *label
            && before != site
        {
            out.push(((t / length).clamp(0.0, 1.0), before, site));
        }
        *label = Some(site);
    };
    let mut e = 0;
    for w in 0..breaks.len() - 1 {
        if late() {
            out.clear();
            return false;
        }
        let (t0, t1) = (breaks[w], breaks[w + 1]);
        while e < events.len() && events[e].0 <= t0 {
            e += 1;
        }
        active.clear();
        active.extend((0..pieces.len()).filter(|&k| pieces[k].lo <= t0 && pieces[k].hi >= t1));
        sites.clear();
        sites.extend(active.iter().map(|&k| pieces[k].source));
        sites.sort_unstable();
        sites.dedup();
        // A site's least piece at x: (distance, slope).
        let site_min = |site: usize, x: f64| {
            let mut best = (f64::INFINITY, f64::INFINITY);
            for &k in active.iter() {
                let p = &pieces[k];
                if p.source == site {
                    let v = distance_and_slope(p, x);
                    if v.0 < best.0 || (v.0 == best.0 && v.1 < best.1) {
                        best = v;
                    }
                }
            }
            best
        };
        // The least site just after t0: least distance, then the one falling fastest, each
        // to rounding; among sites tied on both the current label (no change where two
        // cells run along the edge together), then the smaller index.
        // One pass over the active pieces (the same values as `site_min` per site, whose
        // ties it breaks in the same order).
        values.clear();
        values.extend(sites.iter().map(|&k| ((f64::INFINITY, f64::INFINITY), k)));
        for &k in active.iter() {
            let p = &pieces[k];
            let Ok(at) = sites.binary_search(&p.source) else {
                continue;
            };
            let v = distance_and_slope(p, t0);
            let best = &mut values[at].0;
            if v.0 < best.0 || (v.0 == best.0 && v.1 < best.1) {
                *best = v;
            }
        }
        let Some(low) = values.iter().map(|(v, _)| v.0).min_by(f64::total_cmp) else {
            change(&mut label, t0, unreached, out);
            continue;
        };
        let eps = 1e-13 * (low.abs() + length);
        let fall = values
            .iter()
            .filter(|(v, _)| v.0 <= low + eps)
            .map(|(v, _)| v.1)
            .fold(f64::INFINITY, f64::min);
        let tied = values
            .iter()
            .copied()
            .filter(|(v, _)| v.0 <= low + eps && v.1 <= fall + 1e-9);
        let mut cur = usize::MAX;
        for (_, k) in tied {
            if label == Some(k as u32) {
                cur = k;
                break;
            }
            cur = cur.min(k);
        }
        change(&mut label, t0, cur as u32, out);
        if sites.len() == 1 {
            continue;
        }
        while e < events.len() && events[e].0 < t1 {
            let (r, i, j) = events[e];
            e += 1;
            let (pi, pj) = if pieces[i].source == cur {
                (&pieces[i], &pieces[j])
            } else if pieces[j].source == cur {
                (&pieces[j], &pieces[i])
            } else {
                continue;
            };
            let (va, sa) = site_min(cur, r);
            let (vb, sb) = site_min(pj.source, r);
            // Equal to rounding: the two pieces are their sites' least, and tie.
            let eps = (1e-13 * (va.abs() + length)).min(tol);
            if (va - vb).abs() <= eps
                && (pi.distance_at(r) - va).abs() <= eps
                && (pj.distance_at(r) - vb).abs() <= eps
                && sb < sa - 1e-9
            {
                cur = pj.source;
                change(&mut label, r, cur as u32, out);
            }
        }
    }
    // The tip vertex's label at the end (a tie there, resolved the other way).
    change(&mut label, length, last, out);
    // Changes a rounding apart (pieces of two sites touching where a third piece takes
    // over) collapse into one, or into none when they undo each other.
    let mut k = 0;
    while k + 1 < out.len() {
        if out[k + 1].0 - out[k].0 <= 1e-12 {
            let (s, before, _) = out[k];
            let after = out[k + 1].2;
            out.remove(k + 1);
            if before == after {
                out.remove(k);
                k = k.saturating_sub(1);
            } else {
                out[k] = (s, before, after);
            }
        } else {
            k += 1;
        }
    }
    tied
}

/// A piece's distance and its derivative along the edge at `t`, with one square root (the
/// value of `EdgePath::distance_at` and its derivative).
fn distance_and_slope(p: &EdgePath, t: f64) -> (f64, f64) {
    let d = t - p.p;
    let r = (d * d + p.q * p.q).sqrt();
    (p.sigma + r, if r > 0.0 { d / r } else { 0.0 })
}

/// The arc lengths where pieces `c` and `j` are equal (to `tol`): at most two, `NaN` for
/// none.
fn roots(c: &EdgePath, j: &EdgePath, tol: f64) -> [f64; 2] {
    let mut roots = [f64::NAN; 2];
    // sqrt(Rj) = Δ + sqrt(Rc) with Δ = σc − σj; Rj − Rc = a1·x + a0 is linear, so
    // (a1·x + a0 − Δ²)² = 4Δ²·Rc is a quadratic A·x² + B·x + C = 0.
    let delta = c.sigma - j.sigma;
    let a1 = -2.0 * (j.p - c.p);
    let a0 = j.p * j.p + j.q * j.q - c.p * c.p - c.q * c.q;
    let b0 = a0 - delta * delta;
    let d2 = 4.0 * delta * delta;
    let qa = a1 * a1 - d2;
    let qb = 2.0 * a1 * b0 + 2.0 * d2 * c.p;
    let qc = b0 * b0 - d2 * (c.p * c.p + c.q * c.q);
    // The size of the leading coefficient's two terms (both lengths squared: comparing
    // coefficients of different degrees would make the test depend on the mesh's scale).
    let lead = a1 * a1 + d2;
    if !(lead > 0.0) {
        return roots;
    }
    if delta == 0.0 {
        // Equal offsets: the straight bisector, a1·x + a0 = 0 (the quadratic would have a
        // double root there, which rounding can turn complex).
        if a1 != 0.0 {
            roots[0] = -a0 / a1;
        }
    } else if qa.abs() <= 1e-14 * lead {
        if qb != 0.0 {
            roots[0] = -qc / qb;
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            // Two roots closer than rounding can tell, or none: Newton from the vertex of
            // the parabola finds them if they are there.
            roots[0] = -qb / (2.0 * qa);
        } else {
            let sq = disc.sqrt();
            let m = -0.5 * (qb + sq.copysign(qb));
            roots = [m / qa, if m != 0.0 { qc / m } else { f64::NAN }];
        }
    }
    for x in &mut roots {
        if !x.is_finite() {
            continue;
        }
        // Newton on the unsquared difference (the squared equation's roots include
        // spurious ones, where sqrt(Rj) = Δ − sqrt(Rc)).
        for _ in 0..4 {
            let ((vj, sj), (vc, sc)) = (distance_and_slope(j, *x), distance_and_slope(c, *x));
            let (v, s) = (vj - vc, sj - sc);
            if v == 0.0 || s == 0.0 || !s.is_finite() {
                break;
            }
            let step = v / s;
            *x -= step;
            if step.abs() <= 1e-16 * x.abs() {
                break;
            }
        }
        // A root to rounding (Newton converges to a few ulps at a crossing; a near touch
        // that is no crossing stalls farther from 0).
        let (vc, vj) = (c.distance_at(*x), j.distance_at(*x));
        let size = vc.abs() + (*x).abs();
        if !((vj - vc).abs() <= (1e-14 * size).min(tol)) {
            *x = f64::NAN;
        }
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(source: usize, sigma: f64, p: f64, q: f64, lo: f64, hi: f64) -> EdgePath {
        EdgePath {
            source,
            sigma,
            p,
            q,
            lo,
            hi,
        }
    }

    #[test]
    fn two_sites_on_a_line_switch_at_the_midpoint_of_their_feet_shifted_by_sigma() {
        let mut out = Vec::new();
        let mut scratch = Scratch::default();
        // Sources straight above t = 0.2 and t = 0.8 at the same height: the bisector is
        // at 0.5.
        let paths = [
            path(3, 0.0, 0.2, 0.3, 0.0, 1.0),
            path(7, 0.0, 0.8, 0.3, 0.0, 1.0),
        ];
        switches(&paths, 1.0, [3, 7], 1e-12, u32::MAX, &mut scratch, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].0 - 0.5).abs() < 1e-15, "{out:?}");
        assert_eq!((out[0].1, out[0].2), (3, 7));
        // A head start of sigma on the second: where sqrt((t−.2)²+.09) = .1 + sqrt((t−.8)²+.09).
        let paths = [
            path(3, 0.0, 0.2, 0.3, 0.0, 1.0),
            path(7, 0.1, 0.8, 0.3, 0.0, 1.0),
        ];
        switches(&paths, 1.0, [3, 7], 1e-12, u32::MAX, &mut scratch, &mut out);
        assert_eq!(out.len(), 1);
        let t = out[0].0;
        let gap = paths[0].distance_at(t) - paths[1].distance_at(t);
        assert!(gap.abs() < 1e-15, "{t} {gap}");
        assert!(t > 0.5);
    }

    #[test]
    fn mirror_sources_across_the_edge_are_reported_as_tied_and_others_are_not() {
        let mut out = Vec::new();
        let mut scratch = Scratch::default();
        // The same foot and height on both sides of the edge (q of either sign).
        let paths = [
            path(3, 0.0, 0.4, 0.3, 0.0, 1.0),
            path(7, 0.0, 0.4, -0.3, 0.0, 1.0),
        ];
        assert!(switches(
            &paths,
            1.0,
            [3, 3],
            1e-12,
            u32::MAX,
            &mut scratch,
            &mut out
        ));
        // A foot 1e-9 along, or the same site twice: no tie.
        let paths = [
            path(3, 0.0, 0.4, 0.3, 0.0, 1.0),
            path(7, 0.0, 0.4 + 1e-9, -0.3, 0.0, 1.0),
        ];
        assert!(!switches(
            &paths,
            1.0,
            [3, 7],
            1e-12,
            u32::MAX,
            &mut scratch,
            &mut out
        ));
        let paths = [
            path(3, 0.0, 0.4, 0.3, 0.0, 1.0),
            path(3, 0.0, 0.4, -0.3, 0.0, 1.0),
        ];
        assert!(!switches(
            &paths,
            1.0,
            [3, 3],
            1e-12,
            u32::MAX,
            &mut scratch,
            &mut out
        ));
    }

    #[test]
    fn a_small_cell_between_two_samples_of_another_is_found() {
        // Site 1 (a path along the edge from t = 0.3) dips below site 0 over about 1e-5 of
        // the edge, far from any sample a sampling search would take.
        let mut out = Vec::new();
        let mut scratch = Scratch::default();
        let a = path(0, 0.0, 0.5, 0.2, 0.0, 1.0);
        let sigma = a.distance_at(0.3) - 1e-6;
        let paths = [a, path(1, sigma, 0.3, 0.0, 0.0, 1.0)];
        switches(&paths, 1.0, [0, 0], 1e-14, u32::MAX, &mut scratch, &mut out);
        let sites: Vec<(u32, u32)> = out.iter().map(|s| (s.1, s.2)).collect();
        assert_eq!(sites, [(0, 1), (1, 0)], "{out:?}");
        assert!(
            out[0].0 < 0.3 && out[1].0 > 0.3 && out[1].0 - out[0].0 < 1e-5,
            "{out:?}"
        );
        for s in &out {
            let gap = paths[0].distance_at(s.0) - paths[1].distance_at(s.0);
            assert!(gap.abs() < 1e-15, "{s:?}: {gap}");
        }
    }

    #[test]
    fn a_window_ending_hands_the_edge_to_the_next_path_at_its_end() {
        let mut out = Vec::new();
        let mut scratch = Scratch::default();
        // Site 2's window lights [0, 0.4] only; behind it site 5's longer path.
        let paths = [
            path(2, 0.0, 0.2, 0.1, 0.0, 0.4),
            path(5, 1.0, 0.5, 0.1, 0.0, 2.0),
        ];
        switches(&paths, 2.0, [2, 5], 1e-12, u32::MAX, &mut scratch, &mut out);
        assert_eq!(out, [(0.2, 2, 5)]);
        // Nothing reaches the edge beyond 0.4: the unreached label there.
        let paths = [path(2, 0.0, 0.2, 0.1, 0.0, 0.4)];
        switches(
            &paths,
            1.0,
            [2, u32::MAX],
            1e-12,
            u32::MAX,
            &mut scratch,
            &mut out,
        );
        assert_eq!(out, [(0.4, 2, u32::MAX)]);
    }
}
