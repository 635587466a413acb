//! Which cells of a diagram touch ([`Diagram::cell_adjacency`]), and a colouring in which
//! touching cells differ ([`greedy_coloring`]), for pictures and cell files.

use crate::Diagram;
use rustc_hash::FxHashMap;
use std::collections::BTreeSet;

impl Diagram {
    /// Per cell (site order), the cells it touches, sorted: along a bisector (its left and
    /// right cells), or where two pieces of different cells share a side (this also
    /// catches a bisector running exactly along a mesh edge). Unreached labels are left
    /// out.
    pub fn cell_adjacency(&self) -> Vec<Vec<u32>> {
        let n = self.sites.len();
        let mut adj = vec![BTreeSet::new(); n];
        let mut link = |a: u32, b: u32| {
            if a != b && (a as usize) < n && (b as usize) < n {
                adj[a as usize].insert(b);
                adj[b as usize].insert(a);
            }
        };
        for b in &self.bisectors {
            link(b.left, b.right);
        }
        let mut side_cell: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        for p in &self.pieces {
            for k in 0..3 {
                let (a, b) = (p.points[k], p.points[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                match side_cell.entry((a.min(b), a.max(b))) {
                    std::collections::hash_map::Entry::Occupied(e) => link(*e.get(), p.cell),
                    std::collections::hash_map::Entry::Vacant(e) => {
                        e.insert(p.cell);
                    }
                }
            }
        }
        adj.into_iter().map(|s| s.into_iter().collect()).collect()
    }
}

/// A colouring of a graph given by its adjacency lists (as from
/// [`Diagram::cell_adjacency`]) with colours `0..palette` where possible.
///
/// Greedy in index order: each node takes, among the palette colours none of its already
/// coloured neighbours has, the one used least so far (the lowest on ties), so that the
/// palette is spread evenly; only a node whose neighbours took every palette colour goes
/// beyond it (the first index none of them has). Deterministic, and neighbours never
/// share a colour. Neighbour indices out of range are ignored.
pub fn greedy_coloring(adj: &[Vec<u32>], palette: usize) -> Vec<usize> {
    let mut colors = vec![usize::MAX; adj.len()];
    let mut used = vec![0usize; palette];
    for i in 0..adj.len() {
        let taken: BTreeSet<usize> = adj[i]
            .iter()
            .filter_map(|&j| colors.get(j as usize).copied())
            .filter(|&c| c != usize::MAX)
            .collect();
        let pick = (0..palette)
            .filter(|c| !taken.contains(c))
            .min_by_key(|&c| (used[c], c))
            .unwrap_or_else(|| (0..).find(|c| !taken.contains(c)).unwrap_or(0));
        if pick < palette {
            used[pick] += 1;
        }
        colors[i] = pick;
    }
    colors
}

#[cfg(test)]
mod tests {
    use super::greedy_coloring;

    #[test]
    fn greedy_coloring_never_gives_neighbours_one_colour_and_spreads_the_palette() {
        // A wheel: hub 0 and a rim of 7 (odd: the rim alone needs three colours).
        let n = 8;
        let mut adj = vec![Vec::new(); n];
        for i in 1..n as u32 {
            let j = if i == 7 { 1 } else { i + 1 };
            for (a, b) in [(0, i), (i, j)] {
                adj[a as usize].push(b);
                adj[b as usize].push(a);
            }
        }
        let c = greedy_coloring(&adj, 4);
        for (i, nb) in adj.iter().enumerate() {
            for &j in nb {
                assert_ne!(c[i], c[j as usize], "nodes {i} and {j}");
            }
        }
        assert!(c.iter().all(|&k| k < 4), "{c:?}");
        // With a palette of 2 the odd rim forces a colour beyond it.
        let c2 = greedy_coloring(&adj, 2);
        assert!(c2.iter().any(|&k| k >= 2), "{c2:?}");
        for (i, nb) in adj.iter().enumerate() {
            for &j in nb {
                assert_ne!(c2[i], c2[j as usize]);
            }
        }
    }
}
