//! The persistent contact list: one entry per candidate pair of the neighbour list, holding
//! whether the pair is in contact and the history of the enabled slots. Survives neighbour
//! rebuilds (entries are carried over by merging the sorted pair lists).

use crate::contact::{History, HistoryLayout};
use crate::engine::neighbor::NeighborList;
use crate::mem::vec_bytes;
use std::sync::atomic::{AtomicU64, Ordering};

/// Source of [`ContactList::generation`] values (unique over the process).
static GENERATIONS: AtomicU64 = AtomicU64::new(1);

/// Heap bytes of a contact list, split by what the arrays are indexed by.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct ContactListBytes {
    /// Per-pair state (i, j, active, energies, solver, adjacency).
    pub pairs: usize,
    /// Slot histories.
    pub history: usize,
    /// Per-particle arrays (CSR offsets).
    pub particles: usize,
    /// The recycled list of the previous neighbour build (kept to avoid allocations).
    pub recycled: usize,
}

/// Contact state, structure of arrays, indexed like the neighbour list.
#[derive(Debug, Clone, Default)]
pub struct ContactList {
    /// Particle i of each pair (i < j); not public: every index is checked against the particle
    /// count by `adopt`, which the force pass relies on (unchecked particle indexing).
    pub(crate) i: Vec<u32>,
    /// Particle j of each pair.
    pub(crate) j: Vec<u32>,
    /// Particle count the indices were checked against (at the last `adopt`).
    n_particles: usize,
    /// In contact.
    pub active: Vec<bool>,
    /// Tangential spring energy after the last evaluation (J), booked on break.
    pub spring_energy: Vec<f64>,
    /// JKR solver variable u = sqrt(a/a0) of the last two evaluations, [last, the one before]
    /// (0 = none): the solver starts from their linear extrapolation 2u − u_prev (or from u).
    pub solver_u: Vec<[f64; 2]>,
    /// Slot histories.
    pub history: History,
    /// CSR adjacency: pairs of particle p are `adjacency[offsets[p]..offsets[p+1]]`,
    /// each `pair << 1 | side` (side 0: p is i, 1: p is j), sorted by pair index.
    /// Filled by `adopt`; must not be edited (the force pass caches what it derives from them
    /// under [`ContactList::generation`]).
    pub offsets: Vec<u32>,
    pub adjacency: Vec<u32>,
    /// Changes (to a value unique over the process) whenever `adopt` installs a different pair
    /// list; 0 for a list never adopted.
    generation: u64,
    old: Option<Box<ContactList>>,
    /// Scratch of `adopt` (CSR fill positions), kept to avoid an allocation per rebuild.
    fill: Vec<u32>,
}

impl ContactList {
    /// Empty list for a history layout.
    pub fn new(layout: HistoryLayout) -> Self {
        ContactList {
            history: History::new(layout),
            ..Default::default()
        }
    }

    /// The list `adopt` would hold for the pairs of `nl` with the given per-pair state (a
    /// checkpoint's), adjacency included. The caller has checked that every array has one entry
    /// per pair of `nl` (per enabled history slot) and that the pairs are sorted, i < j <
    /// `n_particles`.
    pub(crate) fn restored(
        nl: &NeighborList,
        active: Vec<bool>,
        spring_energy: Vec<f64>,
        solver_u: Vec<[f64; 2]>,
        history: History,
        n_particles: usize,
    ) -> Self {
        let mut list = ContactList {
            i: nl.i.clone(),
            j: nl.j.clone(),
            active,
            spring_energy,
            solver_u,
            history,
            ..Default::default()
        };
        // adopted for no particles so far: `adopt` carries every entry over (all are found)
        // and builds the adjacency and the index checks
        let lost = list.adopt(nl, n_particles);
        debug_assert_eq!(lost, 0);
        list
    }

    /// Particle i of each pair (i < j).
    pub fn i(&self) -> &[u32] {
        &self.i
    }

    /// Particle j of each pair.
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// Particle count every index of `i` and `j` is below (checked by `adopt`).
    pub fn n_particles(&self) -> usize {
        self.n_particles
    }

    /// Identifies the current pair list (and its adjacency): equal generations mean equal
    /// pairs, also across clones.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Heap bytes held by this list (capacities), including the recycled previous list.
    pub fn heap_bytes(&self) -> ContactListBytes {
        ContactListBytes {
            pairs: vec_bytes(&self.i)
                + vec_bytes(&self.j)
                + vec_bytes(&self.active)
                + vec_bytes(&self.spring_energy)
                + vec_bytes(&self.solver_u)
                + vec_bytes(&self.adjacency),
            history: self.history.heap_bytes(),
            particles: vec_bytes(&self.offsets),
            recycled: self.old.as_ref().map_or(0, |o| {
                let b = o.heap_bytes();
                b.pairs + b.history + b.particles + b.recycled
            }),
        }
    }

    /// Number of live contacts.
    pub fn active_count(&self) -> usize {
        self.active.iter().filter(|&&a| a).count()
    }

    /// Adopt a freshly built neighbour list, carrying over the state of pairs present in both.
    /// Returns the number of live contacts that were not found in the new list (0 unless the
    /// skin guarantee was violated).
    pub fn adopt(&mut self, nl: &NeighborList, n_particles: usize) -> usize {
        // the same pairs as now (a rebuild triggered by displacement often finds them): every
        // entry, the adjacency and the index checks stay valid
        if n_particles == self.n_particles && !self.i.is_empty() && nl.i == self.i && nl.j == self.j
        {
            return 0;
        }
        let layout = self.history.layout;
        let mut old = self
            .old
            .take()
            .unwrap_or_else(|| Box::new(ContactList::new(layout)));
        std::mem::swap(&mut *old, self);
        // `self` is now the recycled buffer, `old` holds the previous state
        self.old = None;
        self.i.clear();
        self.j.clear();
        self.active.clear();
        self.spring_energy.clear();
        self.solver_u.clear();
        self.history.clear();
        self.history.layout = layout;
        let mut lost = 0usize;
        let mut k_old = 0usize;
        let n_old = old.i.len();
        for (&a, &b) in nl.i.iter().zip(&nl.j) {
            while k_old < n_old && (old.i[k_old], old.j[k_old]) < (a, b) {
                lost += old.active[k_old] as usize;
                k_old += 1;
            }
            self.i.push(a);
            self.j.push(b);
            if k_old < n_old && (old.i[k_old], old.j[k_old]) == (a, b) {
                self.active.push(old.active[k_old]);
                self.spring_energy.push(old.spring_energy[k_old]);
                self.solver_u.push(old.solver_u[k_old]);
                self.history.push_from(&old.history, k_old);
                k_old += 1;
            } else {
                self.active.push(false);
                self.spring_energy.push(0.0);
                self.solver_u.push([0.0; 2]);
                self.history.push_zero();
            }
        }
        while k_old < n_old {
            lost += old.active[k_old] as usize;
            k_old += 1;
        }
        let n = self.i.len();
        // adjacency; also checks every particle index (the force pass indexes without checks)
        self.offsets.clear();
        self.offsets.resize(n_particles + 1, 0);
        for k in 0..n {
            let (a, b) = (self.i[k] as usize, self.j[k] as usize);
            assert!(
                a < b && b < n_particles,
                "pair ({a}, {b}) of {n_particles} particles"
            );
            self.offsets[a + 1] += 1;
            self.offsets[b + 1] += 1;
        }
        self.n_particles = n_particles;
        for p in 0..n_particles {
            self.offsets[p + 1] += self.offsets[p];
        }
        self.adjacency.clear();
        self.adjacency.resize(2 * n, 0);
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&self.offsets[..n_particles]);
        for k in 0..n {
            let a = self.i[k] as usize;
            let b = self.j[k] as usize;
            self.adjacency[fill[a] as usize] = (k as u32) << 1;
            fill[a] += 1;
            self.adjacency[fill[b] as usize] = ((k as u32) << 1) | 1;
            fill[b] += 1;
        }
        self.fill = fill;
        self.old = Some(old);
        self.generation = GENERATIONS.fetch_add(1, Ordering::Relaxed);
        lost
    }
}
