//! Cell-list neighbour search with a Verlet skin.
//!
//! Candidate pairs are all (i < j) with `d < r_i + r_j + skin`. The list is rebuilt when any
//! particle has moved more than skin/2 since the last build, so a pair that is not listed
//! cannot touch before the next rebuild, and a live contact (which breaks at most one break
//! distance beyond touching) stays listed as long as `skin > break distance`.
//! Pairs are produced sorted by (i, j), independent of thread count.

use nalgebra::Vector3;

/// Candidate pairs and the positions they were built from.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    /// Verlet skin (m).
    pub skin: f64,
    /// First particle of each pair (i < j).
    pub i: Vec<u32>,
    /// Second particle of each pair.
    pub j: Vec<u32>,
    /// Positions at the last build (m).
    reference: Vec<Vector3<f64>>,
    /// Number of builds so far.
    pub builds: u64,
    // reusable buffers
    /// (cell key, particle), sorted.
    cell_of: Vec<(u128, u32)>,
    /// Distinct cell keys, sorted, and where each cell's particles start in `cell_of`.
    cell_keys: Vec<u128>,
    cell_start: Vec<u32>,
    /// Cell index of each particle.
    cell_index: Vec<u32>,
    /// Per cell: the 9 ranges of `cell_of` of its neighbour columns (dx, dy ∈ {−1, 0, 1}, z from
    /// cz − 1 to cz + 1, consecutive in the sorted order), as (start, end).
    columns: Vec<[(u32, u32); 9]>,
    scratch: Vec<u32>,
}

impl NeighborList {
    /// Empty list with a skin (m).
    pub fn new(skin: f64) -> Self {
        NeighborList {
            skin,
            ..Default::default()
        }
    }

    /// A list with the given pairs (sorted by (i, j)), positions of the last build (m) and
    /// build count, as [`NeighborList::build`] left it: a checkpoint's (the build buffers are
    /// scratch, refilled by the next build).
    pub(crate) fn restored(
        skin: f64,
        i: Vec<u32>,
        j: Vec<u32>,
        reference: Vec<Vector3<f64>>,
        builds: u64,
    ) -> Self {
        NeighborList {
            skin,
            i,
            j,
            reference,
            builds,
            ..Default::default()
        }
    }

    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Heap bytes held by the list: (pair arrays, per-particle arrays and build buffers).
    pub fn heap_bytes(&self) -> (usize, usize) {
        use crate::mem::vec_bytes;
        (
            vec_bytes(&self.i) + vec_bytes(&self.j),
            vec_bytes(&self.reference)
                + vec_bytes(&self.cell_of)
                + vec_bytes(&self.cell_keys)
                + vec_bytes(&self.cell_start)
                + vec_bytes(&self.cell_index)
                + vec_bytes(&self.columns)
                + vec_bytes(&self.scratch),
        )
    }

    /// Positions of the last build (empty before the first).
    pub fn reference(&self) -> &[Vector3<f64>] {
        &self.reference
    }

    /// Squared displacement since the last build above which the list must be rebuilt (m²).
    pub fn rebuild_limit2(&self) -> f64 {
        0.25 * self.skin * self.skin
    }

    /// True when some particle moved more than skin/2 since the last build (or never built).
    pub fn needs_rebuild(&self, position: &[Vector3<f64>]) -> bool {
        if self.reference.len() != position.len() {
            return true;
        }
        let limit = self.rebuild_limit2();
        position
            .iter()
            .zip(&self.reference)
            .any(|(x, x0)| (x - x0).norm_squared() > limit)
    }

    /// Rebuild the pair list from positions and radii.
    ///
    /// Cells of edge 2 r_max + skin, keyed by their integer coordinates packed into one `u128`
    /// (42 bits each, offset to be non-negative: lexicographic order of (x, y, z)); particles are
    /// sorted by cell, and the 27 neighbour cells of a cell are 9 runs of consecutive cells
    /// (the z-columns), found by binary search once per cell.
    pub fn build(&mut self, position: &[Vector3<f64>], radius: &[f64]) {
        let n = position.len();
        self.i.clear();
        self.j.clear();
        self.reference.clear();
        self.reference.extend_from_slice(position);
        self.builds += 1;
        if n < 2 {
            return;
        }
        let r_max = radius.iter().cloned().fold(0.0, f64::max);
        let h = 2.0 * r_max + self.skin;
        let inv_h = 1.0 / h;
        let cell = |v: f64| (v * inv_h).floor() as i64;
        let mut lo = [i64::MAX; 3];
        for x in position {
            for (l, v) in lo.iter_mut().zip([x.x, x.y, x.z]) {
                *l = (*l).min(cell(v));
            }
        }
        // offset + 1, so that the neighbour cell below the lowest one still has a key
        const FIELD: u32 = 42;
        const MASK: i64 = (1 << FIELD) - 1;
        let field = |c: i64, l: i64| (c.saturating_sub(l).saturating_add(1)).clamp(0, MASK) as u128;
        let key = |c: [i64; 3]| {
            (field(c[0], lo[0]) << (2 * FIELD)) | (field(c[1], lo[1]) << FIELD) | field(c[2], lo[2])
        };
        self.cell_of.clear();
        for (k, x) in position.iter().enumerate() {
            self.cell_of
                .push((key([cell(x.x), cell(x.y), cell(x.z)]), k as u32));
        }
        self.cell_of.sort_unstable();
        self.cell_keys.clear();
        self.cell_start.clear();
        self.cell_index.clear();
        self.cell_index.resize(n, 0);
        for (k, &(key, p)) in self.cell_of.iter().enumerate() {
            if self.cell_keys.last() != Some(&key) {
                self.cell_keys.push(key);
                self.cell_start.push(k as u32);
            }
            self.cell_index[p as usize] = (self.cell_keys.len() - 1) as u32;
        }
        self.cell_start.push(n as u32);
        // neighbour columns of every cell
        let unit_z: u128 = 1;
        let unit_y: u128 = 1 << FIELD;
        let unit_x: u128 = 1 << (2 * FIELD);
        self.columns.clear();
        for &c in &self.cell_keys {
            let mut cols = [(0u32, 0u32); 9];
            let mut m = 0;
            for dx in [0u128, 1, 2] {
                for dy in [0u128, 1, 2] {
                    // (cx + dx − 1, cy + dy − 1, cz − 1) … (…, cz + 1); keys of existing cells
                    // are ≥ 1 in every field, so the subtractions cannot wrap for those
                    let base = c + dx * unit_x + dy * unit_y;
                    let (first, last) = (
                        base.wrapping_sub(unit_x + unit_y + unit_z),
                        base.wrapping_sub(unit_x + unit_y) + unit_z,
                    );
                    let a = self.cell_keys.partition_point(|&k| k < first);
                    let b = a + self.cell_keys[a..].partition_point(|&k| k <= last);
                    cols[m] = (self.cell_start[a], self.cell_start[b]);
                    m += 1;
                }
            }
            self.columns.push(cols);
        }
        for a in 0..n {
            self.scratch.clear();
            let cols = &self.columns[self.cell_index[a] as usize];
            for &(s, e) in cols {
                for entry in &self.cell_of[s as usize..e as usize] {
                    let b = entry.1 as usize;
                    if b <= a {
                        continue;
                    }
                    let cut = radius[a] + radius[b] + self.skin;
                    if (position[a] - position[b]).norm_squared() < cut * cut {
                        self.scratch.push(b as u32);
                    }
                }
            }
            self.scratch.sort_unstable();
            for &b in &self.scratch {
                self.i.push(a as u32);
                self.j.push(b);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_brute_force_pairs() {
        // pseudo-random cloud
        let mut s: u64 = 12345;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 400;
        let pos: Vec<Vector3<f64>> = (0..n)
            .map(|_| Vector3::new(rnd(), rnd(), rnd()) * 2e-5 - Vector3::repeat(1e-5))
            .collect();
        let rad: Vec<f64> = (0..n)
            .map(|k| 0.6e-6 * (1.0 + 0.5 * (k % 3) as f64))
            .collect();
        let mut nl = NeighborList::new(1e-7);
        nl.build(&pos, &rad);
        let mut brute = vec![];
        for a in 0..n {
            for b in a + 1..n {
                let cut = rad[a] + rad[b] + 1e-7;
                if (pos[a] - pos[b]).norm() < cut {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        let got: Vec<(u32, u32)> = nl.i.iter().cloned().zip(nl.j.iter().cloned()).collect();
        assert!(!brute.is_empty());
        assert_eq!(got, brute);
        assert!(!nl.needs_rebuild(&pos));
        let mut moved = pos.clone();
        moved[7].x += 0.6e-7;
        assert!(nl.needs_rebuild(&moved));
    }

    #[test]
    fn brute_force_pairs_for_dense_sparse_and_split_clouds() {
        let mut s: u64 = 777;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // (box edge, offset of the second half of the particles, skin)
        for &(edge, split, skin) in &[
            (5e-6, 0.0, 1e-7),
            (3e-5, 0.0, 4e-7),
            (8e-6, 1e-3, 1e-7),
            (8e-6, -2.5e-2, 3e-8),
        ] {
            let n = 500;
            let pos: Vec<Vector3<f64>> = (0..n)
                .map(|k| {
                    let x = Vector3::new(rnd(), rnd(), rnd()) * edge - Vector3::repeat(0.5 * edge);
                    if k >= n / 2 {
                        x + Vector3::new(split, -0.5 * split, 0.25 * split)
                    } else {
                        x
                    }
                })
                .collect();
            let rad: Vec<f64> = (0..n).map(|k| 0.3e-6 + 0.1e-6 * (k % 4) as f64).collect();
            let mut nl = NeighborList::new(skin);
            nl.build(&pos, &rad);
            let mut brute = vec![];
            for a in 0..n {
                for b in a + 1..n {
                    let cut = rad[a] + rad[b] + skin;
                    if (pos[a] - pos[b]).norm_squared() < cut * cut {
                        brute.push((a as u32, b as u32));
                    }
                }
            }
            let got: Vec<(u32, u32)> = nl.i.iter().cloned().zip(nl.j.iter().cloned()).collect();
            assert!(!brute.is_empty());
            assert_eq!(got, brute, "edge {edge}, split {split}");
        }
    }
}
