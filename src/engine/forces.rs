//! One force evaluation over the contact list: contact creation and breaking, the per-contact
//! kernel, energy bookings, and the deterministic accumulation onto particles.
//!
//! Pairs are processed in fixed chunks of [`CHUNK`] pairs; each chunk keeps its own partial
//! sums, which are then added in chunk order, and each particle sums its pairs in pair order.
//! The result is therefore bit-identical for any number of threads.
//!
//! The parallel path splits the chunks into one contiguous range per thread ("owner ranges",
//! [`OwnerRanges`]). Each particle is accumulated directly, in pair order from zero as on the
//! serial path, by the thread of the range of its first pair (its home range); only the pairs
//! of a particle beyond its home range ("split" particles, about one lattice layer per range
//! boundary) write force records, added in pair order to the home thread's partial sum after
//! the parallel section.

use crate::channel::{Channel, Channels};
use crate::contact::damping::{DampingModel, DampingPairs, DampingVisitor};
use crate::contact::kernel::{self, HistoryRefs, TangentialPlan};
use crate::contact::normal::{NormalModel, NormalState, NormalVisitor};
use crate::contact::twisting::{
    TwistFamily, TwistInput, TwistingModel, TwistingPairs, TwistingVisitor,
};
use crate::contact::wada::{self, WadaSlots};
use crate::contact::{
    lammps_tangential, ContactEnergy, ContactForces, ContactKinematics, PairParams,
};
use crate::engine::backend::Backend;
use crate::engine::contact_list::ContactList;
use crate::engine::system::System;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
pub mod lanes;

/// Pairs per work chunk (fixed: the summation order must not depend on the thread count).
pub const CHUNK: usize = 256;

/// Fewest chunks for which the parallel path runs: below, a rayon fork-join per step costs more
/// CPU than it saves (measured: 1.7× the serial CPU time for 21 chunks on 2 threads). Either
/// path gives the same bits.
pub const PARALLEL_MIN_CHUNKS: usize = 32;

/// Sums over one force evaluation (J for energies, N for forces, m for lengths).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepTotals {
    /// Normal (JKR/Hertz) energy stored in live contacts.
    pub stored_normal: f64,
    /// Tangential spring energy stored in live contacts.
    pub stored_springs: f64,
    /// Dissipated this step, per channel (hysteresis includes Thornton–Ning plastic work).
    pub dissipated: Channels,
    /// Largest tensile normal force (elastic + damping) of any contact, N (≥ 0 if any tension).
    pub max_tension: f64,
    /// Largest overlap of any live contact (m).
    pub max_overlap: f64,
    /// Contacts created / broken in this evaluation.
    pub made: u32,
    pub broken: u32,
    /// Live contacts after this evaluation.
    pub active: u32,
    /// Of those, evaluated by the lane kernel ([`lanes`]); the others by the scalar kernel.
    pub lane_contacts: u32,
}

impl StepTotals {
    fn empty() -> Self {
        StepTotals {
            max_tension: f64::NEG_INFINITY,
            max_overlap: f64::NEG_INFINITY,
            ..Default::default()
        }
    }

    fn add(&mut self, o: &StepTotals) {
        self.stored_normal += o.stored_normal;
        self.stored_springs += o.stored_springs;
        self.dissipated.add(&o.dissipated);
        self.max_tension = self.max_tension.max(o.max_tension);
        self.max_overlap = self.max_overlap.max(o.max_overlap);
        self.made += o.made;
        self.broken += o.broken;
        self.active += o.active;
        self.lane_contacts += o.lane_contacts;
    }
}

/// Raw view of a slice for disjoint parallel writes.
#[derive(Clone, Copy)]
struct Raw<T> {
    ptr: *mut T,
    len: usize,
}
unsafe impl<T: Send> Send for Raw<T> {}
unsafe impl<T: Send> Sync for Raw<T> {}

impl<T> Raw<T> {
    fn new(v: &mut [T]) -> Self {
        Raw {
            ptr: v.as_mut_ptr(),
            len: v.len(),
        }
    }
    /// # Safety
    /// Index `k` must be touched by one thread only while this view lives.
    #[inline]
    unsafe fn at<'a>(self, k: usize) -> &'a mut T {
        debug_assert!(k < self.len);
        &mut *self.ptr.add(k)
    }
    /// # Safety
    /// As [`Raw::at`]; `None` for an empty (disabled) array.
    #[inline]
    unsafe fn opt<'a>(self, k: usize) -> Option<&'a mut T> {
        if self.len == 0 {
            None
        } else {
            Some(self.at(k))
        }
    }
}

/// Which compiled kernel runs the pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// The kernel specialised to the model's non-empty slots (production).
    #[default]
    Specialized,
    /// The specialised kernel without the energy booking: forces, torques, histories and
    /// contact events are bit-identical to [`KernelChoice::Specialized`], but no energy channel,
    /// stored energy or spring energy is accumulated (they stay zero), so the energy budget of
    /// the run is not available. For runs that report no energies (benchmarks against codes
    /// that book none). Compiled for the full Wada and LAMMPS-family slot sets and for the
    /// normal-only kernels; other slot sets fall back to the booking kernel.
    Unbooked,
    /// The kernel with every tangential slot group compiled in, branching on the (empty) slots
    /// at run time: used by the benchmark to show what an empty slot would cost. (The normal
    /// and damping laws are compiled per law as in [`KernelChoice::Specialized`]; an empty
    /// damping slot stays compiled out.)
    Generic,
}

/// The particle values the lane kernel reads per endpoint, packed in one record (2–3 cache
/// lines instead of the 6 of the separate arrays): copies, so the same bits.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub(crate) struct Endpoint {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub omega: Vector3<f64>,
    pub radius: f64,
    /// Body → world rotation matrix (the Wada family only; left as it is otherwise).
    pub rotation: Matrix3<f64>,
}

/// Force and torques of one pair, written by the parallel path and gathered per particle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on i (N); the force on j is its negative.
    pub force_i: Vector3<f64>,
    /// Torque on i (N m).
    pub torque_i: Vector3<f64>,
    /// Torque on j (N m).
    pub torque_j: Vector3<f64>,
}

/// Shared read-only inputs and per-pair state views of one evaluation (disjoint writes per
/// chunk), for normal law `N`, damping law `D` and twisting law `Tw`.
struct Views<'a, N: NormalModel, D: DampingModel, Tw: TwistingModel> {
    /// The slot laws and their pair-type tables (indexed as `params`).
    laws: Laws<'a, N, D, Tw>,
    plan: TangentialPlan,
    params: &'a [PairParams],
    n_types: usize,
    kind: &'a [u32],
    position: &'a [Vector3<f64>],
    velocity: &'a [Vector3<f64>],
    omega: &'a [Vector3<f64>],
    /// Body → world rotation matrices of the particles (empty unless Wada pointers are used).
    rotation: &'a [Matrix3<f64>],
    radius: &'a [f64],
    i: &'a [u32],
    j: &'a [u32],
    active: Raw<bool>,
    spring: Raw<f64>,
    solver: Raw<[f64; 2]>,
    pointer_i: Raw<Vector3<f64>>,
    pointer_j: Raw<Vector3<f64>>,
    twist: Raw<f64>,
    sliding: Raw<Vector3<f64>>,
    rolling: Raw<Vector3<f64>>,
    normal: Raw<NormalState>,
    n_pairs: usize,
    dt: f64,
    book_events: bool,
    /// The lane kernel runs the pairs of the kernels that have one ([`Tangential::LANES`]).
    lanes: bool,
    /// The particles packed for the lane kernel (empty unless it runs).
    endpoints: &'a [Endpoint],
}

impl<N: NormalModel, D: DampingModel, Tw: TwistingModel> Views<'_, N, D, Tw> {
    /// Pair-type index of particles i and j.
    #[inline(always)]
    fn pair_type(&self, i: usize, j: usize) -> usize {
        if self.n_types == 1 {
            0
        } else {
            self.kind[i] as usize * self.n_types + self.kind[j] as usize
        }
    }

    /// # Safety
    /// Pair `k` must be touched by one thread only while the views live.
    #[inline(always)]
    unsafe fn history(&self, k: usize) -> HistoryRefs<'_> {
        HistoryRefs {
            pointer_i: self.pointer_i.opt(k),
            pointer_j: self.pointer_j.opt(k),
            twist: self.twist.opt(k),
            sliding: self.sliding.opt(k),
            rolling: self.rolling.opt(k),
            normal: self.normal.opt(k),
        }
    }
}

/// Where the force of a live pair goes.
trait Sink {
    /// Pair k (particles i < j) exerts `f` on i (−f on j) and the torques `ti`, `tj`.
    fn emit(
        &mut self,
        k: usize,
        i: usize,
        j: usize,
        f: Vector3<f64>,
        ti: Vector3<f64>,
        tj: Vector3<f64>,
    );
    /// As `emit` for a pair without torques (the particles' torques stay untouched).
    fn emit_force(&mut self, k: usize, i: usize, j: usize, f: Vector3<f64>);
}

/// Serial path: add straight onto the particles, in pair order. Particle p receives its
/// contributions in increasing pair index, exactly the order of the owner ranges and of the
/// gather of split particles on the parallel path, so both give the same bits. The running
/// sums of the current i (pairs are
/// sorted by i, and every pair with p as j comes before the pairs with p as i) stay in
/// registers: loading force[i] once at the start of its block and storing it at the end does
/// the same additions as adding into memory each time.
struct Direct<'a> {
    force: &'a mut [Vector3<f64>],
    torque: &'a mut [Vector3<f64>],
    current: usize,
    f: Vector3<f64>,
    t: Vector3<f64>,
}

impl<'a> Direct<'a> {
    fn new(force: &'a mut [Vector3<f64>], torque: &'a mut [Vector3<f64>]) -> Self {
        Direct {
            force,
            torque,
            current: usize::MAX,
            f: Vector3::zeros(),
            t: Vector3::zeros(),
        }
    }

    #[inline(always)]
    fn switch_to(&mut self, i: usize) {
        if i != self.current {
            self.flush();
            self.current = i;
            // SAFETY: particle indices are checked (see `get`)
            unsafe {
                self.f = get(self.force, i);
                self.t = get(self.torque, i);
            }
        }
    }

    fn flush(&mut self) {
        if self.current != usize::MAX {
            self.force[self.current] = self.f;
            self.torque[self.current] = self.t;
        }
    }
}

impl Sink for Direct<'_> {
    #[inline(always)]
    fn emit(
        &mut self,
        _k: usize,
        i: usize,
        j: usize,
        f: Vector3<f64>,
        ti: Vector3<f64>,
        tj: Vector3<f64>,
    ) {
        self.switch_to(i);
        self.f += f;
        self.t += ti;
        // SAFETY: particle indices are checked (see `get`)
        unsafe {
            *self.force.get_unchecked_mut(j) -= f;
            *self.torque.get_unchecked_mut(j) += tj;
        }
    }

    #[inline(always)]
    fn emit_force(&mut self, _k: usize, i: usize, j: usize, f: Vector3<f64>) {
        self.switch_to(i);
        self.f += f;
        // SAFETY: particle indices are checked (see `get`)
        unsafe {
            *self.force.get_unchecked_mut(j) -= f;
        }
    }
}

/// Shared views of the owner-range parallel path (see [`OwnerRanges`]).
#[derive(Clone, Copy)]
struct OwnerViews<'a> {
    force: Raw<Vector3<f64>>,
    torque: Raw<Vector3<f64>>,
    /// Per pair: bit 0 set when i is foreign to the pair's range, bit 1 for j.
    mode: &'a [u8],
    /// Per-pair records (written for pairs with a foreign endpoint only).
    out: Raw<PairForce>,
    totals: Raw<StepTotals>,
    /// Chunk boundaries of the ranges (one range per thread).
    ranges: &'a [usize],
}

/// Owner-range parallel path: as [`Direct`] for the particles whose home is this thread's
/// range (no other thread writes them, and this thread adds their contributions in pair order
/// from zero, as the serial path, up to the end of its range); a pair with a foreign endpoint
/// (a split particle whose home is an earlier range) writes its record instead, added after
/// the parallel section. The register sum is only used for home i: a foreign i between two
/// blocks of the same thread leaves the current block untouched, and every later pair has
/// j > i, so the pending sum of the current i is never needed in memory before it is flushed.
struct Owner<'a> {
    force: Raw<Vector3<f64>>,
    torque: Raw<Vector3<f64>>,
    mode: &'a [u8],
    out: Raw<PairForce>,
    current: usize,
    f: Vector3<f64>,
    t: Vector3<f64>,
}

impl Owner<'_> {
    /// # Safety
    /// The home range of `i` is the calling thread's.
    #[inline(always)]
    unsafe fn switch_to(&mut self, i: usize) {
        if i != self.current {
            self.flush();
            self.current = i;
            self.f = *self.force.at(i);
            self.t = *self.torque.at(i);
        }
    }

    /// # Safety
    /// As [`Owner::switch_to`].
    #[inline(always)]
    unsafe fn flush(&mut self) {
        if self.current != usize::MAX {
            *self.force.at(self.current) = self.f;
            *self.torque.at(self.current) = self.t;
        }
    }
}

impl Owner<'_> {
    /// A pair with a foreign endpoint (rare): its record, and the direct sums of its home
    /// endpoint. (Inlined: a call taking `&mut self` could force the running sums of the
    /// current i out of registers.)
    ///
    /// # Safety
    /// As [`Sink::emit`] of [`Owner`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn emit_split(
        &mut self,
        m: u8,
        k: usize,
        i: usize,
        j: usize,
        f: Vector3<f64>,
        ti: Vector3<f64>,
        tj: Vector3<f64>,
    ) {
        *self.out.at(k) = PairForce {
            force_i: f,
            torque_i: ti,
            torque_j: tj,
        };
        if m & 1 == 0 {
            self.switch_to(i);
            self.f += f;
            self.t += ti;
        }
        if m & 2 == 0 {
            *self.force.at(j) -= f;
            *self.torque.at(j) += tj;
        }
    }
}

impl Sink for Owner<'_> {
    #[inline(always)]
    fn emit(
        &mut self,
        k: usize,
        i: usize,
        j: usize,
        f: Vector3<f64>,
        ti: Vector3<f64>,
        tj: Vector3<f64>,
    ) {
        // SAFETY: pair k is in the calling thread's range; a particle is written directly by
        // the thread of its home range only, in other ranges only through the records; indices
        // checked (see `get`)
        unsafe {
            let m = get(self.mode, k);
            if m == 0 {
                self.switch_to(i);
                self.f += f;
                self.t += ti;
                *self.force.at(j) -= f;
                *self.torque.at(j) += tj;
            } else {
                self.emit_split(m, k, i, j, f, ti, tj);
            }
        }
    }

    #[inline(always)]
    fn emit_force(&mut self, k: usize, i: usize, j: usize, f: Vector3<f64>) {
        // SAFETY: as `emit`
        unsafe {
            let m = get(self.mode, k);
            if m == 0 {
                self.switch_to(i);
                self.f += f;
                *self.force.at(j) -= f;
            } else {
                // (torques stay zero: zero torques added, zero torque records)
                self.emit_split(m, k, i, j, f, Vector3::zeros(), Vector3::zeros());
            }
        }
    }
}

/// Pairs `start..end` with the kernel for the given slot groups; totals into `tot`.
#[inline(always)]
fn run_pairs<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
    v: &Views<'_, N, D, Tw>,
    start: usize,
    end: usize,
    tot: &mut StepTotals,
    sink: &mut S,
) {
    let mut t = StepTotals::empty();
    #[cfg(target_arch = "x86_64")]
    if T::LANES != LaneKind::None && v.lanes {
        // SAFETY: as below; `v.lanes` is set only where the CPU has AVX2 and the laws have
        // lane forms (`lanes::supported`)
        unsafe { lanes::run_pairs::<N, D, Tw, T, S>(v, start, end, &mut t, sink) };
        *tot = t;
        return;
    }
    for k in start..end {
        // SAFETY: the caller owns pairs start..end exclusively.
        unsafe { pair::<N, D, Tw, T, S>(v, k, &mut t, sink) };
    }
    *tot = t;
}

/// Owner-range parallel path: the chunks of range `r`, in order, on the calling thread.
///
/// # Safety
/// Range `r` is run by one thread only, and the other ranges only by other calls of this
/// function with the same views (force and torque zeroed before).
unsafe fn run_owned<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
    v: &Views<'_, N, D, Tw>,
    o: OwnerViews<'_>,
    r: usize,
) {
    let mut sink = Owner {
        force: o.force,
        torque: o.torque,
        mode: o.mode,
        out: o.out,
        current: usize::MAX,
        f: Vector3::zeros(),
        t: Vector3::zeros(),
    };
    for c in o.ranges[r]..o.ranges[r + 1] {
        let start = c * CHUNK;
        let end = (start + CHUNK).min(v.n_pairs);
        run_pairs::<N, D, Tw, T, _>(v, start, end, o.totals.at(c), &mut sink);
    }
    sink.flush();
}

/// Serial path: every chunk in order, straight onto the particles.
fn run_serial<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
    v: &Views<'_, N, D, Tw>,
    totals: &mut [StepTotals],
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
) {
    force.fill(Vector3::zeros());
    torque.fill(Vector3::zeros());
    let mut sink = Direct::new(force, torque);
    for (c, tot) in totals.iter_mut().enumerate() {
        let start = c * CHUNK;
        let end = (start + CHUNK).min(v.n_pairs);
        run_pairs::<N, D, Tw, T, _>(v, start, end, tot, &mut sink);
    }
    sink.flush();
}

/// The compiled pass `$f` for tangential kernel `$tang`, energy booking `$book` (bool; `false`
/// only changes the full slot sets and the normal-only kernels) and stored-energy sums `$store`
/// (bool; `false` only changes the booked full slot sets and normal-only kernels: the others sum
/// them anyway, which gives the same bits), for the normal law `N`, the damping law `D` and the
/// twisting law `Tw` in scope. The twisting law picks the set (`run_with`): without one the
/// sliding and rolling kernels; with one the full slot set of its family and `Planned`.
macro_rules! select {
    ($f:ident, $tang:expr, $book:expr, $store:expr) => {{
        use TangentialKind as K;
        match ($tang, $book, $store) {
            (K::None, true, false) => $f::<N, D, Tw, Lazy<NoTangential>>,
            (tang, book, _) => select!($f, tang, book),
        }
    }};
    ($f:ident, $tang:expr, $book:expr) => {{
        use TangentialKind as K;
        match ($tang, $book) {
            (K::None, false) => $f::<N, D, Tw, Unbooked<NoTangential>>,
            (tang, _) => select!($f, tang),
        }
    }};
    ($f:ident, $tang:expr) => {{
        use TangentialKind as K;
        match $tang {
            K::None => $f::<N, D, Tw, NoTangential>,
            K::Wada(1) => $f::<N, D, Tw, Wada<true, false, false>>,
            K::Wada(2) => $f::<N, D, Tw, Wada<true, true, false>>,
            K::Lammps(1) => $f::<N, D, Tw, Lammps<true, false, false>>,
            K::Lammps(2) => $f::<N, D, Tw, Lammps<true, true, false>>,
            // (the full slot sets need a twisting law: `select_twisting`)
            K::Planned | K::Wada(_) | K::Lammps(_) => $f::<N, D, Tw, Planned>,
        }
    }};
}

/// As [`select!`] with a twisting law of family `$fam` (`Wada` or `Lammps`, the kernel type) in
/// scope: its full slot set `$full` (sliding + rolling + twisting), else `Planned`.
macro_rules! select_twisting {
    ($f:ident, $fam:ident, $full:pat, $tang:expr, $book:expr, $store:expr) => {{
        match ($tang, $book, $store) {
            ($full, true, false) => $f::<N, D, Tw, Lazy<$fam<true, true, true>>>,
            ($full, false, _) => $f::<N, D, Tw, Unbooked<$fam<true, true, true>>>,
            ($full, true, true) => $f::<N, D, Tw, $fam<true, true, true>>,
            _ => $f::<N, D, Tw, Planned>,
        }
    }};
}

/// The compiled pass `$f` for a plan (see [`select!`]): the kernel sets of the twisting law
/// `Tw` only (the branches on its constants are resolved at compile time, so the other sets are
/// not compiled for it).
macro_rules! run_with {
    ($f:ident, $tang:expr, $book:expr, $store:expr) => {{
        if !Tw::ACTIVE {
            select!($f, $tang, $book, $store)
        } else if Tw::WADA_FAMILY {
            select_twisting!($f, Wada, TangentialKind::Wada(3), $tang, $book, $store)
        } else {
            select_twisting!($f, Lammps, TangentialKind::Lammps(3), $tang, $book, $store)
        }
    }};
}

/// The serial pass of one kernel specialisation.
type SerialFn<N, D, Tw> =
    fn(&Views<'_, N, D, Tw>, &mut [StepTotals], &mut [Vector3<f64>], &mut [Vector3<f64>]);

/// The partition of the pairs of the parallel path: one contiguous range of chunks per thread.
/// A particle's home range is the range of its first pair; the home thread accumulates it
/// directly (from zero, in pair order). A particle with pairs beyond its home range ("split")
/// takes the force records of those pairs, added in pair order after the parallel section,
/// continuing the home thread's partial sum: the serial path's order. Derived from the pair
/// list and the thread count only, so kept until either changes.
#[derive(Debug, Default, Clone)]
pub(crate) struct OwnerRanges {
    /// (contact list generation, pairs, particles, threads) this partition was made for.
    key: Option<(u64, usize, usize, usize)>,
    /// Chunk boundaries: range r is chunks `ranges[r]..ranges[r + 1]`.
    ranges: Vec<usize>,
    /// Per particle: its home range (`u32::MAX` without pairs).
    home: Vec<u32>,
    /// The split particles, increasing.
    split_list: Vec<u32>,
    /// Per pair: bit 0 set when i is foreign to the pair's range (not its home), bit 1 for j.
    mode: Vec<u8>,
}

impl OwnerRanges {
    /// Make the partition for `threads` ranges of the pairs of `contacts` (unless it exists).
    fn prepare(&mut self, contacts: &ContactList, threads: usize) {
        let n_pairs = contacts.len();
        let n = contacts.n_particles();
        let key = (contacts.generation(), n_pairs, n, threads);
        if self.key == Some(key) {
            return;
        }
        self.key = Some(key);
        let n_chunks = n_pairs.div_ceil(CHUNK);
        // equal numbers of chunks (of pairs, up to the last chunk) per range
        self.ranges.clear();
        self.ranges
            .extend((0..=threads).map(|r| r * n_chunks / threads));
        let ranges = &self.ranges;
        let range_of =
            |e: u32| (ranges.partition_point(|&c| c * CHUNK <= (e >> 1) as usize) - 1) as u32;
        let (offsets, adjacency) = (&contacts.offsets, &contacts.adjacency);
        self.home.clear();
        self.split_list.clear();
        for p in 0..n {
            let (a, b) = (offsets[p] as usize, offsets[p + 1] as usize);
            if a == b {
                self.home.push(u32::MAX);
                continue;
            }
            // the adjacency is sorted by pair index: first and last pair suffice
            let home = range_of(adjacency[a]);
            self.home.push(home);
            if range_of(adjacency[b - 1]) != home {
                self.split_list.push(p as u32);
            }
        }
        let home = &self.home;
        self.mode.clear();
        for r in 0..threads {
            let pairs = ranges[r] * CHUNK..(ranges[r + 1] * CHUNK).min(n_pairs);
            let r = r as u32;
            self.mode.extend(
                contacts.i[pairs.clone()]
                    .iter()
                    .zip(&contacts.j[pairs])
                    .map(|(&i, &j)| {
                        (home[i as usize] != r) as u8 | (((home[j as usize] != r) as u8) << 1)
                    }),
            );
        }
        debug_assert_eq!(self.mode.len(), n_pairs);
    }

    /// First pair index beyond the home range of (split) particle `p`.
    fn beyond_home(&self, p: usize) -> usize {
        self.ranges[self.home[p] as usize + 1] * CHUNK
    }

    fn heap_bytes(&self) -> (usize, usize) {
        use crate::mem::vec_bytes;
        (
            vec_bytes(&self.ranges) + vec_bytes(&self.mode),
            vec_bytes(&self.home) + vec_bytes(&self.split_list),
        )
    }
}

impl ForceBuffers {
    /// The lane kernels run (not switched off for this simulation, and the CPU has AVX2 and
    /// `DUSTMD_LANES` does not forbid them).
    pub(crate) fn lanes_on(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            !self.lanes_off && lanes::available()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }
}

/// Reusable buffers of the force pass.
#[derive(Debug, Default, Clone)]
pub struct ForceBuffers {
    chunk_totals: Vec<StepTotals>,
    /// Per-pair records of the parallel path (empty until it runs; only the pairs with a
    /// foreign endpoint are written).
    pub(crate) outputs: Vec<PairForce>,
    /// Rotation matrices of the particles' orientations (Wada pointers only).
    rotation: Vec<Matrix3<f64>>,
    /// The pair partition of the parallel path.
    owners: OwnerRanges,
    /// The spinning thread team that runs the ranges of the parallel path (made on first use;
    /// rayon is the fallback when its threads cannot be spawned).
    team: crate::engine::team::TeamSlot,
    /// The lane kernel is switched off for this simulation (it runs by default where the CPU
    /// and the model allow: the same bits).
    pub(crate) lanes_off: bool,
    /// The last pass ran the lane kernel.
    pub(crate) ran_lanes: bool,
    /// The particles packed for the lane kernel.
    endpoints: Vec<Endpoint>,
}

impl ForceBuffers {
    /// The thread team of the parallel force pass when one runs (made by an earlier parallel
    /// pass of [`Backend::Team`], the size of the current rayon pool): the integrator runs its
    /// halves on it too, so its workers stay awake between force passes.
    pub(crate) fn team(&mut self, backend: Backend) -> Option<&mut crate::engine::team::Team> {
        let size = rayon::current_num_threads();
        self.team
            .0
            .as_mut()
            .filter(|t| t.size() == size && size > 1 && backend.uses_team())
    }

    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        let (pairs, particles) = self.heap_bytes_split();
        pairs + particles
    }

    /// Heap bytes held, split into per-pair (outputs, chunk totals, pair modes) and
    /// per-particle (rotation matrices, home ranges, split list) buffers.
    pub fn heap_bytes_split(&self) -> (usize, usize) {
        use crate::mem::vec_bytes;
        let (op, on) = self.owners.heap_bytes();
        (
            vec_bytes(&self.chunk_totals) + vec_bytes(&self.outputs) + op,
            vec_bytes(&self.rotation) + vec_bytes(&self.endpoints) + on,
        )
    }

    /// The particles the last parallel evaluation completed from per-pair records (their pairs
    /// span several thread ranges), increasing; empty if the parallel path never ran.
    #[doc(hidden)]
    pub fn split_particles(&self) -> &[u32] {
        &self.owners.split_list
    }

    /// True when the spinning thread team of [`Backend::Team`] was spawned.
    #[doc(hidden)]
    pub fn has_team(&self) -> bool {
        self.team.0.is_some()
    }

    /// Number of thread ranges of the last parallel evaluation (0 if it never ran).
    #[doc(hidden)]
    pub fn owner_ranges(&self) -> usize {
        self.owners.ranges.len().saturating_sub(1)
    }
}

/// Evaluate every candidate pair at the current positions (x(t+dt)) and half-step velocities,
/// update contact states and histories, and write total force and torque onto each particle.
/// When `book_events` is false (the set-up evaluation at t = 0) contacts that form are not
/// booked as hysteresis, so the budget starts from the initial K + U. `backend` says how the
/// pairs are run (the same bits on each). With `store_energies` false the totals' stored normal
/// and spring energies may be left zero (when the normal law allows it,
/// [`NormalModel::POTENTIAL_OF_STATE`]); [`stored_energies`] then gives them, to the bit.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    sys: &mut System,
    contacts: &mut ContactList,
    dt: f64,
    book_events: bool,
    store_energies: bool,
    backend: Backend,
    kernel: KernelChoice,
    buffers: &mut ForceBuffers,
) -> (StepTotals, bool) {
    let n_pairs = contacts.len();
    let n_chunks = n_pairs.div_ceil(CHUNK);
    // the pair loop indexes the particle arrays without bounds checks: every index was checked
    // against the particle count by `ContactList::adopt`, and every array has that length
    let p = &sys.particles;
    let n = p.len();
    assert!(
        contacts.n_particles() == n
            && [
                p.velocity.len(),
                p.omega.len(),
                p.orientation.len(),
                p.radius.len(),
                p.kind.len(),
                p.force.len(),
                p.torque.len()
            ]
            .iter()
            .all(|&l| l == n)
            && contacts.active.len() == n_pairs
            && contacts.spring_energy.len() == n_pairs
            && contacts.solver_u.len() == n_pairs,
        "particle or pair arrays out of step with the contact list"
    );
    let h = &contacts.history;
    // lengths of pointer_i, pointer_j, twist, sliding, rolling, normal
    let hl = [
        h.pointer_i.len(),
        h.pointer_j.len(),
        h.twist.len(),
        h.sliding.len(),
        h.rolling.len(),
        h.normal.len(),
    ];
    let full = |l: usize| l == n_pairs;
    assert!(
        hl.iter().all(|&l| l == 0 || full(l)),
        "history arrays out of step with the contact list"
    );
    buffers.chunk_totals.clear();
    buffers.chunk_totals.resize(n_chunks, StepTotals::empty());
    // one range of chunks per thread (a 1-thread pool runs the serial path: the same bits)
    let threads_parallel = backend.is_parallel();
    let threads = if threads_parallel && n_chunks >= PARALLEL_MIN_CHUNKS {
        rayon::current_num_threads().min(n_chunks)
    } else {
        1
    };
    let parallel = threads > 1;
    if parallel {
        buffers.owners.prepare(contacts, threads);
        if buffers.outputs.len() != n_pairs {
            buffers.outputs.clear();
            buffers.outputs.resize(n_pairs, PairForce::default());
        }
    }

    // Wada pointers are rotated with the particles' rotation matrices: one quaternion → matrix
    // conversion per particle instead of two quaternion rotations per contact.
    let plan = TangentialPlan::new(&sys.model.spec);
    if plan.wada.sliding || plan.wada.rolling {
        let q = &sys.particles.orientation;
        let r = &mut buffers.rotation;
        if r.len() != q.len() {
            r.clear();
            r.resize(q.len(), Matrix3::identity());
        }
        let convert = |(m, q): (&mut Matrix3<f64>, &nalgebra::UnitQuaternion<f64>)| {
            *m = q.to_rotation_matrix().into_inner();
        };
        let team = if parallel && backend.uses_team() {
            buffers.team.get(threads)
        } else {
            None
        };
        if let Some(team) = team {
            // one contiguous range per thread of the team (elementwise: the same bits)
            let (n, out) = (q.len(), Raw::new(r));
            team.run(&|t| {
                let range = t * n / threads..(t + 1) * n / threads;
                for (k, q) in q[range.clone()].iter().enumerate() {
                    // SAFETY: the ranges are disjoint and each runs once
                    unsafe { *out.at(range.start + k) = q.to_rotation_matrix().into_inner() };
                }
            });
        } else if threads_parallel && q.len() > 4 * CHUNK {
            r.par_iter_mut().zip(q.par_iter()).for_each(convert);
        } else {
            r.iter_mut().zip(q.iter()).for_each(convert);
        }
    }

    let System { particles, model } = sys;
    let crate::engine::system::Particles {
        position,
        velocity,
        omega,
        radius,
        kind,
        force,
        torque,
        ..
    } = particles;
    // the one dispatch on the normal law: the pass below is monomorphised per law
    model.normal.visit(Pass {
        damping: &model.damping,
        twisting: &model.twisting,
        params: &model.pairs,
        n_types: model.types.len(),
        kind,
        position,
        velocity,
        omega,
        radius,
        force,
        torque,
        contacts,
        buffers,
        plan,
        hl,
        dt,
        book_events,
        store_energies,
        kernel,
        parallel,
        threads,
        backend,
    })
}

/// The inputs of one force pass, run by [`Pass::visit`] with the normal law of the model.
struct Pass<'a> {
    /// The damping law of the model and its pair-type table.
    damping: &'a DampingPairs,
    /// The twisting law of the model (or the empty slot) and its pair-type table.
    twisting: &'a TwistingPairs,
    params: &'a [PairParams],
    n_types: usize,
    kind: &'a [u32],
    position: &'a [Vector3<f64>],
    velocity: &'a [Vector3<f64>],
    omega: &'a [Vector3<f64>],
    radius: &'a [f64],
    force: &'a mut [Vector3<f64>],
    torque: &'a mut [Vector3<f64>],
    contacts: &'a mut ContactList,
    buffers: &'a mut ForceBuffers,
    plan: TangentialPlan,
    /// Lengths of the history arrays pointer_i, pointer_j, twist, sliding, rolling, normal.
    hl: [usize; 6],
    dt: f64,
    book_events: bool,
    store_energies: bool,
    kernel: KernelChoice,
    parallel: bool,
    threads: usize,
    backend: Backend,
}

impl NormalVisitor for Pass<'_> {
    /// The totals, and whether their stored energies were summed.
    type Output = (StepTotals, bool);

    fn visit<N: NormalModel>(self, law: &N, normal_pairs: &[N::Pair]) -> (StepTotals, bool) {
        // the one dispatch on the damping law: the pass is monomorphised per (normal, damping)
        let damping = self.damping;
        damping.visit(Damped {
            pass: self,
            law,
            normal_pairs,
        })
    }
}

/// A force pass with its normal law chosen, run by [`Damped::visit`] with the damping law.
struct Damped<'a, 'n, N: NormalModel> {
    pass: Pass<'a>,
    law: &'n N,
    normal_pairs: &'n [N::Pair],
}

impl<N: NormalModel> DampingVisitor for Damped<'_, '_, N> {
    type Output = (StepTotals, bool);

    fn visit<D: DampingModel>(self, damping: &D, damping_pairs: &[D::Pair]) -> Self::Output {
        // the one dispatch on the twisting law
        let twisting = self.pass.twisting;
        twisting.visit(Twisted {
            pass: self.pass,
            law: self.law,
            normal_pairs: self.normal_pairs,
            damping,
            damping_pairs,
        })
    }
}

/// A force pass with its normal and damping laws chosen, run by [`Twisted::visit`] with the
/// twisting law.
struct Twisted<'a, 'n, N: NormalModel, D: DampingModel> {
    pass: Pass<'a>,
    law: &'n N,
    normal_pairs: &'n [N::Pair],
    damping: &'n D,
    damping_pairs: &'n [D::Pair],
}

impl<N: NormalModel, D: DampingModel> TwistingVisitor for Twisted<'_, '_, N, D> {
    type Output = (StepTotals, bool);

    fn visit<Tw: TwistingModel>(self, twisting: &Tw, twisting_pairs: &[Tw::Pair]) -> Self::Output {
        let laws = Laws {
            law: self.law,
            normal_pairs: self.normal_pairs,
            damping: self.damping,
            damping_pairs: self.damping_pairs,
            twisting,
            twisting_pairs,
        };
        self.pass.run(laws)
    }
}

/// The slot laws of a pass and their pair-type tables (indexed as the shared constants).
struct Laws<'n, N: NormalModel, D: DampingModel, Tw: TwistingModel> {
    law: &'n N,
    normal_pairs: &'n [N::Pair],
    damping: &'n D,
    damping_pairs: &'n [D::Pair],
    twisting: &'n Tw,
    twisting_pairs: &'n [Tw::Pair],
}

impl Pass<'_> {
    /// The pass with normal law `N`, damping law `D` and twisting law `Tw`.
    fn run<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        self,
        laws: Laws<'_, N, D, Tw>,
    ) -> (StepTotals, bool) {
        let Pass {
            damping: _,
            twisting: _,
            params,
            n_types,
            kind,
            position,
            velocity,
            omega,
            radius,
            force,
            torque,
            contacts,
            buffers,
            plan,
            hl,
            dt,
            book_events,
            store_energies,
            kernel,
            parallel,
            threads,
            backend,
        } = self;
        let n_pairs = contacts.len();
        let full = |l: usize| l == n_pairs;
        // (the tables are indexed unchecked in the pair loop)
        assert!(
            laws.damping_pairs.len() == params.len() && laws.twisting_pairs.len() == params.len(),
            "damping or twisting table out of step"
        );
        #[allow(unused_mut)]
        let mut views = Views {
            laws,
            plan,
            params,
            n_types,
            kind,
            position,
            velocity,
            omega,
            rotation: &buffers.rotation,
            radius,
            i: &contacts.i,
            j: &contacts.j,
            active: Raw::new(&mut contacts.active),
            spring: Raw::new(&mut contacts.spring_energy),
            solver: Raw::new(&mut contacts.solver_u),
            pointer_i: Raw::new(&mut contacts.history.pointer_i),
            pointer_j: Raw::new(&mut contacts.history.pointer_j),
            twist: Raw::new(&mut contacts.history.twist),
            sliding: Raw::new(&mut contacts.history.sliding),
            rolling: Raw::new(&mut contacts.history.rolling),
            normal: Raw::new(&mut contacts.history.normal),
            n_pairs,
            dt,
            book_events,
            lanes: false,
            endpoints: &[],
        };
        // One monomorphised kernel per (normal law, damping law, twisting law, tangential slot
        // group): an empty damping, twisting or tangential slot is compiled out of the
        // per-contact path.
        let tang = TangentialKind::of(&views.plan, kernel == KernelChoice::Generic);
        #[cfg(target_arch = "x86_64")]
        {
            let family = match tang {
                TangentialKind::Wada(3) => LaneKind::Wada,
                TangentialKind::Lammps(3) => LaneKind::Lammps,
                _ => LaneKind::None,
            };
            views.lanes =
                !buffers.lanes_off && lanes::available() && lanes::supported(&views, family);
            if views.lanes {
                let n = position.len();
                let e = &mut buffers.endpoints;
                if e.len() != n {
                    e.clear();
                    e.resize(
                        n,
                        Endpoint {
                            position: Vector3::zeros(),
                            velocity: Vector3::zeros(),
                            omega: Vector3::zeros(),
                            radius: 0.0,
                            rotation: Matrix3::zeros(),
                        },
                    );
                }
                let (out, rotation) = (Raw::new(e), &buffers.rotation);
                let wada = family == LaneKind::Wada;
                let fill = |range: std::ops::Range<usize>| {
                    for k in range {
                        // SAFETY: k < n, and the ranges of the team's threads are disjoint;
                        // the rotations are full for the Wada family (`lanes::supported`)
                        unsafe {
                            let e = out.at(k);
                            e.position = get(position, k);
                            e.velocity = get(velocity, k);
                            e.omega = get(omega, k);
                            e.radius = get(radius, k);
                            if wada {
                                e.rotation = get(rotation, k);
                            }
                        }
                    }
                };
                let team = if parallel && backend.uses_team() {
                    buffers.team.get(threads)
                } else {
                    None
                };
                match team {
                    // one contiguous range per thread (elementwise copies: the same bits)
                    Some(team) => team.run(&|t| fill(t * n / threads..(t + 1) * n / threads)),
                    None => fill(0..n),
                }
                views.endpoints = &buffers.endpoints;
            }
        }
        buffers.ran_lanes = views.lanes;
        let book = kernel != KernelChoice::Unbooked;
        // the stored energies may be left out only where `stored_energies` can sum them later
        let store = store_energies || !N::POTENTIAL_OF_STATE;
        // the compiled kernels index their history arrays unchecked
        let hist_ok = match tang {
            TangentialKind::Wada(n) => full(hl[0]) && full(hl[1]) && (n < 3 || full(hl[2])),
            TangentialKind::Lammps(n) => {
                full(hl[3]) && (n < 2 || full(hl[4])) && (n < 3 || full(hl[2]))
            }
            TangentialKind::Planned => {
                let w = &views.plan.wada;
                let (l, g) = (&views.plan.lammps, &views.plan.liggghts);
                let s = l.sliding.or(g.sliding).is_some_and(|s| s.has_history());
                let r = l.rolling.or(g.rolling).is_some_and(|r| r.has_history());
                (!(w.sliding || w.rolling) || (full(hl[0]) && full(hl[1])))
                    && (!w.twisting || full(hl[2]))
                    && (!s || full(hl[3]))
                    && (!r || full(hl[4]))
            }
            TangentialKind::None => true,
        };
        assert!(
            hist_ok,
            "the contact list's history layout does not match the model"
        );
        if parallel {
            // every particle is accumulated from zero by the thread of its home range; split ones
            // get the records of their later pairs added below
            force.fill(Vector3::zeros());
            torque.fill(Vector3::zeros());
            let owners = &buffers.owners;
            let o = OwnerViews {
                force: Raw::new(force),
                torque: Raw::new(torque),
                mode: &owners.mode,
                out: Raw::new(&mut buffers.outputs),
                totals: Raw::new(&mut buffers.chunk_totals),
                ranges: &owners.ranges,
            };
            let run: unsafe fn(&Views<'_, N, D, Tw>, OwnerViews<'_>, usize) =
                run_with!(run_owned, tang, book, store);
            // SAFETY: each range runs once, on one thread
            let job = |r: usize| unsafe { run(&views, o, r) };
            let team = if backend.uses_team() {
                buffers.team.get(threads)
            } else {
                None
            };
            match team {
                Some(team) => team.run(&job),
                None => (0..threads).into_par_iter().with_max_len(1).for_each(job),
            }
        } else {
            let run: SerialFn<N, D, Tw> = run_with!(run_serial, tang, book, store);
            run(&views, &mut buffers.chunk_totals, force, torque);
        }
        let mut totals = StepTotals::empty();
        for t in &buffers.chunk_totals {
            totals.add(t);
        }

        if parallel {
            // the split particles: the home thread's partial sum, then their live pairs beyond the
            // home range in pair order (the serial path's order)
            let offsets = &contacts.offsets;
            let adjacency = &contacts.adjacency;
            let active = &contacts.active;
            let outputs = &buffers.outputs;
            let owners = &buffers.owners;
            for &p in &owners.split_list {
                let p = p as usize;
                let beyond = owners.beyond_home(p);
                let mut fs = force[p];
                let mut ts = torque[p];
                for &e in &adjacency[offsets[p] as usize..offsets[p + 1] as usize] {
                    let k = (e >> 1) as usize;
                    if k < beyond || !active[k] {
                        continue;
                    }
                    let o = &outputs[k];
                    if e & 1 == 0 {
                        fs += o.force_i;
                        ts += o.torque_i;
                    } else {
                        fs -= o.force_i;
                        ts += o.torque_j;
                    }
                }
                force[p] = fs;
                torque[p] = ts;
            }
        }
        if totals.max_tension == f64::NEG_INFINITY {
            totals.max_tension = 0.0;
        }
        (totals, store || !book)
    }
}

/// The stored normal and spring energies (J) of the live contacts, summed in the order of the
/// force pass (per chunk in pair order, then the chunks in order): the bits of the sums of the
/// last [`evaluate`] that booked them, when the state (positions, contacts, solver values,
/// per-contact spring energies) is the one it left. `None` when the normal law's potential is
/// not a function of that state ([`NormalModel::POTENTIAL_OF_STATE`]).
pub fn stored_energies(sys: &System, contacts: &ContactList) -> Option<(f64, f64)> {
    struct Stored<'a> {
        sys: &'a System,
        contacts: &'a ContactList,
    }
    impl NormalVisitor for Stored<'_> {
        type Output = Option<(f64, f64)>;
        fn visit<N: NormalModel>(self, law: &N, normal_pairs: &[N::Pair]) -> Self::Output {
            if !N::POTENTIAL_OF_STATE {
                return None;
            }
            let (p, c) = (&self.sys.particles, self.contacts);
            let n_types = self.sys.model.types.len();
            let (mut normal, mut springs) = (0.0, 0.0);
            for start in (0..c.len()).step_by(CHUNK) {
                let (mut sn, mut ss) = (0.0, 0.0);
                for k in start..(start + CHUNK).min(c.len()) {
                    if !c.active[k] {
                        continue;
                    }
                    let (i, j) = (c.i[k] as usize, c.j[k] as usize);
                    // the operations of `pair`
                    let d = (p.position[i] - p.position[j]).norm_squared().sqrt();
                    let overlap = (p.radius[i] + p.radius[j]) - d;
                    let pt = if n_types == 1 {
                        0
                    } else {
                        p.kind[i] as usize * n_types + p.kind[j] as usize
                    };
                    sn += law.stored_potential(&normal_pairs[pt], overlap, c.solver_u[k][0])?;
                    ss += c.spring_energy[k];
                }
                normal += sn;
                springs += ss;
            }
            Some((normal, springs))
        }
    }
    sys.model.normal.visit(Stored { sys, contacts })
}

/// `s[k]` without the bounds check.
///
/// # Safety
/// `k < s.len()`: pair indices are below `n_pairs` (the length of every pair array) and particle
/// indices below the particle count (checked by `ContactList::adopt`, every particle array
/// checked to have that length by [`evaluate`]).
#[inline(always)]
unsafe fn get<T: Copy>(s: &[T], k: usize) -> T {
    debug_assert!(k < s.len());
    *s.get_unchecked(k)
}

/// One candidate pair: life cycle, force, energies.
///
/// # Safety
/// Pair `k` must be touched by one thread only while the views live.
#[inline(always)]
unsafe fn pair<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
    v: &Views<'_, N, D, Tw>,
    k: usize,
    tot: &mut StepTotals,
    sink: &mut S,
) {
    let i = get(v.i, k) as usize;
    let j = get(v.j, k) as usize;
    let dvec = get(v.position, i) - get(v.position, j);
    let d2 = dvec.norm_squared();
    let (radius_i, radius_j) = (get(v.radius, i), get(v.radius, j));
    let rsum = radius_i + radius_j;
    let active = v.active.at(k);
    if !*active && d2 >= rsum * rsum {
        return;
    }
    let pt = v.pair_type(i, j);
    let p = &v.params[pt];
    let np = &v.laws.normal_pairs[pt];
    let d = d2.sqrt();
    let overlap = rsum - d;
    if *active && v.laws.law.breaks(np, overlap) {
        break_contact(v, k, np, overlap, T::BOOK, tot);
        return;
    }
    let n = dvec * (1.0 / d);
    // solver warm start of an iterative law (JKR): the linear extrapolation of the last two
    // roots (one Halley step then nearly always suffices, also for undamped oscillations),
    // else the last root
    let solver = v.solver.at(k);
    let [u_prev, u_prev2] = *solver;
    let mut u = if u_prev2 > 0.0 {
        2.0 * u_prev - u_prev2
    } else {
        u_prev
    };
    let nr = v.laws.law.evaluate(np, overlap, &mut u, v.normal.opt(k));
    *solver = [u, u_prev];
    if !*active {
        *active = true;
        tot.made += 1;
        if T::BOOK && v.book_events {
            tot.dissipated[Channel::Hysteresis] -= nr.potential;
        }
        if T::ANY {
            init_history(v, i, j, n, &mut v.history(k));
        }
    } else if T::BOOK && N::DISSIPATES {
        tot.dissipated[Channel::Hysteresis] += nr.dissipated;
    }
    let rel_velocity = get(v.velocity, i) - get(v.velocity, j);
    let (damping_coefficient, damping_force) = if D::ACTIVE {
        let compression_rate = -rel_velocity.dot(&n);
        let laws = &v.laws;
        let coefficient = laws
            .damping
            .coefficient(&get(laws.damping_pairs, pt), nr.contact_radius);
        let force = coefficient * compression_rate;
        if T::BOOK {
            tot.dissipated[Channel::Damping] += force * compression_rate * v.dt;
        }
        (coefficient, force)
    } else {
        (0.0, 0.0)
    };
    let normal_total = nr.elastic_force + damping_force;
    if T::BOOK && T::STORE {
        tot.stored_normal += nr.potential;
    }
    // (plain comparisons: one instruction each; NaN never replaces the running maximum, as
    // with f64::max)
    if -normal_total > tot.max_tension {
        tot.max_tension = -normal_total;
    }
    if overlap > tot.max_overlap {
        tot.max_overlap = overlap;
    }
    tot.active += 1;
    if T::ANY && T::enabled(&v.plan) {
        let mut forces = ContactForces {
            force_i: n * normal_total,
            torque_i: Vector3::zeros(),
            torque_j: Vector3::zeros(),
        };
        let mut energy = ContactEnergy::default();
        let pointers = T::POINTERS || (T::PLANNED && (v.plan.wada.sliding || v.plan.wada.rolling));
        let kin = ContactKinematics {
            normal: n,
            distance: d,
            overlap,
            rel_velocity,
            omega_i: get(v.omega, i),
            omega_j: get(v.omega, j),
            radius_i,
            radius_j,
            rotation_i: if pointers {
                get(v.rotation, i)
            } else {
                Matrix3::identity()
            },
            rotation_j: if pointers {
                get(v.rotation, j)
            } else {
                Matrix3::identity()
            },
            contact_radius: nr.contact_radius,
            // exact when the law's solver gives it (JKR: its previous root)
            previous_contact_radius: v.laws.law.previous_contact_radius(np, u_prev),
            normal_elastic_force: nr.elastic_force,
            normal_damping_coefficient: damping_coefficient,
            cap_normal_force: v.laws.law.cap_force(np, overlap, &nr) + damping_force,
            // the set-up evaluation (t = 0) increments no history, as LAMMPS `run` set-up
            dt: if v.book_events { v.dt } else { 0.0 },
        };
        let pull_off = v.laws.law.pull_off_force(np);
        let tp = get(v.laws.twisting_pairs, pt);
        T::evaluate(v, k, p, &tp, pull_off, &kin, &mut forces, &mut energy);
        if T::BOOK {
            *v.spring.at(k) = energy.stored;
            if T::STORE {
                tot.stored_springs += energy.stored;
            }
            let d = &mut tot.dissipated;
            d[Channel::Sliding] += energy.sliding;
            d[Channel::Rolling] += energy.rolling;
            d[Channel::Twisting] += energy.twisting;
            d[Channel::StiffnessChange] += energy.stiffness_change;
        }
        sink.emit(k, i, j, forces.force_i, forces.torque_i, forces.torque_j);
    } else if T::ANY {
        // the run-time-branching kernel without tangential slots: zero torques, as before
        sink.emit(
            k,
            i,
            j,
            n * normal_total,
            Vector3::zeros(),
            Vector3::zeros(),
        );
    } else {
        sink.emit_force(k, i, j, n * normal_total);
    }
}

/// Which family of the lane kernel ([`lanes`]) can run a compiled kernel's pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LaneKind {
    None,
    /// The full Wada slot set.
    Wada,
    /// The full LAMMPS slot set (mindlin, sds, marshall).
    Lammps,
}

/// The tangential part of a compiled kernel.
trait Tangential {
    /// Some tangential slot may be enabled (false: compiled out).
    const ANY: bool;
    /// The slots are read from the plan at run time.
    const PLANNED: bool;
    /// Wada pointers are always used.
    const POINTERS: bool;
    /// The energy channels are booked (false: [`KernelChoice::Unbooked`]).
    const BOOK: bool = true;
    /// The stored normal and spring energies are summed into the step totals (false: [`Lazy`],
    /// for steps whose budget is not read; [`stored_energies`] sums them when it is). The
    /// per-contact spring energy is kept either way (a break books it).
    const STORE: bool = true;
    /// The lane kernel ([`lanes`]) family that can run this kernel's pairs (the full Wada and
    /// LAMMPS slot sets).
    const LANES: LaneKind = LaneKind::None;
    /// Some slot is enabled in this run.
    fn enabled(plan: &TangentialPlan) -> bool;
    /// The tangential slots of live pair k: adds forces/torques, fills `energy`.
    ///
    /// # Safety
    /// As [`pair`].
    #[allow(clippy::too_many_arguments)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    );
}

/// No tangential slot.
struct NoTangential;

impl Tangential for NoTangential {
    const ANY: bool = false;
    const PLANNED: bool = false;
    const POINTERS: bool = false;
    fn enabled(_: &TangentialPlan) -> bool {
        false
    }
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        _: &Views<'_, N, D, Tw>,
        _: usize,
        _: &PairParams,
        _: &Tw::Pair,
        _: f64,
        _: &ContactKinematics,
        _: &mut ContactForces,
        _: &mut ContactEnergy,
    ) {
    }
}

/// Kernel `T` without the energy booking.
struct Unbooked<T>(std::marker::PhantomData<T>);

impl<T: Tangential> Tangential for Unbooked<T> {
    const ANY: bool = T::ANY;
    const PLANNED: bool = T::PLANNED;
    const POINTERS: bool = T::POINTERS;
    const BOOK: bool = false;
    const LANES: LaneKind = T::LANES;
    #[inline(always)]
    fn enabled(plan: &TangentialPlan) -> bool {
        T::enabled(plan)
    }
    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        T::evaluate(v, k, p, tp, pull_off, kin, forces, energy)
    }
}

/// Kernel `T` without the stored-energy sums (the dissipation channels are booked as by `T`).
struct Lazy<T>(std::marker::PhantomData<T>);

impl<T: Tangential> Tangential for Lazy<T> {
    const ANY: bool = T::ANY;
    const PLANNED: bool = T::PLANNED;
    const POINTERS: bool = T::POINTERS;
    const BOOK: bool = T::BOOK;
    const STORE: bool = false;
    const LANES: LaneKind = T::LANES;
    #[inline(always)]
    fn enabled(plan: &TangentialPlan) -> bool {
        T::enabled(plan)
    }
    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        T::evaluate(v, k, p, tp, pull_off, kin, forces, energy)
    }
}

/// Any combination of slots, dispatched on the plan per contact.
struct Planned;

impl Tangential for Planned {
    const ANY: bool = true;
    const PLANNED: bool = true;
    const POINTERS: bool = false;
    #[inline(always)]
    fn enabled(plan: &TangentialPlan) -> bool {
        plan.any()
    }
    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        kernel::tangential_planned(
            &v.plan,
            p,
            v.laws.twisting,
            tp,
            pull_off,
            kin,
            v.history(k),
            forces,
            energy,
        );
    }
}

/// Wada slots (sliding S, rolling R, the twisting law `Tw` of the views T) compiled in.
struct Wada<const S: bool, const R: bool, const T: bool>;

impl<const S: bool, const R: bool, const T: bool> Tangential for Wada<S, R, T> {
    const ANY: bool = true;
    const PLANNED: bool = false;
    const POINTERS: bool = S || R;
    const LANES: LaneKind = if S && R && T {
        LaneKind::Wada
    } else {
        LaneKind::None
    };
    #[inline(always)]
    fn enabled(_: &TangentialPlan) -> bool {
        true
    }
    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        _pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        wada::evaluate(
            WadaSlots {
                sliding: S,
                rolling: R,
                twisting: T,
            },
            &p.wada,
            p.props.reduced_radius,
            kin,
            if S || R {
                Some(v.pointer_i.at(k))
            } else {
                None
            },
            if S || R {
                Some(v.pointer_j.at(k))
            } else {
                None
            },
            forces,
            energy,
        );
        if T {
            // the model's (Wada-family) twisting law, after the pointer springs
            let input = TwistInput::default();
            v.laws
                .twisting
                .evaluate(tp, p, kin, &input, v.twist.at(k), forces, energy);
        }
    }
}

/// LAMMPS-family slots (mindlin sliding S, sds rolling R, the twisting law `Tw` of the views T)
/// compiled in.
struct Lammps<const S: bool, const R: bool, const T: bool>;

impl<const S: bool, const R: bool, const T: bool> Tangential for Lammps<S, R, T> {
    const ANY: bool = true;
    const PLANNED: bool = false;
    const POINTERS: bool = false;
    const LANES: LaneKind = if S && R && T {
        LaneKind::Lammps
    } else {
        LaneKind::None
    };
    #[inline(always)]
    fn enabled(_: &TangentialPlan) -> bool {
        true
    }
    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        p: &PairParams,
        tp: &Tw::Pair,
        pull_off: f64,
        kin: &ContactKinematics,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        lammps_tangential::evaluate(
            &v.plan.lammps,
            p,
            pull_off,
            kin,
            if S { Some(v.sliding.at(k)) } else { None },
            if R { Some(v.rolling.at(k)) } else { None },
            v.laws.twisting,
            tp,
            if T { Some(v.twist.at(k)) } else { None },
            forces,
            energy,
        );
    }
}

/// Which compiled tangential kernel runs a plan (`generic`: the run-time dispatching one).
/// Compiled: the cumulative slot sets of each family (sliding; sliding + rolling; all three),
/// the rows of `dustmd bench` and the presets; other combinations run `Planned`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TangentialKind {
    None,
    Planned,
    /// Wada: sliding, + rolling, + twisting (1, 2, 3 slots).
    Wada(u8),
    /// LAMMPS family: a sliding law with a history (mindlin), + a rolling law with a history
    /// (sds), + twisting (1, 2, 3 slots).
    Lammps(u8),
}

impl TangentialKind {
    fn of(plan: &TangentialPlan, generic: bool) -> Self {
        let (w, l) = (&plan.wada, &plan.lammps);
        // (the compiled LAMMPS kernels index the sliding and rolling arrays unchecked: a law
        // without a history runs `Planned`)
        let mindlin = l.sliding.is_some_and(|s| s.has_history());
        let sds = l.rolling.is_some_and(|r| r.has_history());
        let lt = l
            .twisting
            .is_some_and(|t| t.family() == TwistFamily::Lammps);
        if generic {
            TangentialKind::Planned
        } else if !plan.any() {
            TangentialKind::None
        } else if !plan.any_lammps && w.sliding && (w.rolling || !w.twisting) {
            TangentialKind::Wada(1 + w.rolling as u8 + (w.rolling && w.twisting) as u8)
        } else if !plan.any_wada && mindlin && (sds || !lt) {
            TangentialKind::Lammps(1 + sds as u8 + (sds && lt) as u8)
        } else {
            TangentialKind::Planned
        }
    }
}

/// A live contact breaks: book its energies, zero its state and history.
///
/// # Safety
/// As [`pair`].
#[cold]
#[inline(never)]
unsafe fn break_contact<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
    k: usize,
    np: &N::Pair,
    overlap: f64,
    book: bool,
    tot: &mut StepTotals,
) {
    let hist = v.history(k);
    let spring = v.spring.at(k);
    *v.active.at(k) = false;
    tot.broken += 1;
    if book {
        tot.dissipated[Channel::Hysteresis] +=
            v.laws
                .law
                .energy_at_break(np, overlap, hist.normal.as_deref())
                + *spring;
    }
    *spring = 0.0;
    *v.solver.at(k) = [0.0; 2];
    reset(hist);
}

/// Zero the history of a broken contact (LAMMPS zeroes all history on break too).
fn reset(hist: HistoryRefs<'_>) {
    if let Some(v) = hist.pointer_i {
        *v = Vector3::zeros();
    }
    if let Some(v) = hist.pointer_j {
        *v = Vector3::zeros();
    }
    if let Some(v) = hist.twist {
        *v = 0.0;
    }
    if let Some(v) = hist.sliding {
        *v = Vector3::zeros();
    }
    if let Some(v) = hist.rolling {
        *v = Vector3::zeros();
    }
    if let Some(v) = hist.normal {
        *v = Default::default();
    }
}

/// History of a new contact. Pointers: world n_i = −n_c, n_j = +n_c, stored in body frames.
#[cold]
#[inline(never)]
fn init_history<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
    i: usize,
    j: usize,
    n: Vector3<f64>,
    hist: &mut HistoryRefs<'_>,
) {
    let r = v.rotation;
    if let Some(v) = hist.pointer_i.as_deref_mut() {
        *v = r[i].tr_mul(&(-n));
    }
    if let Some(v) = hist.pointer_j.as_deref_mut() {
        *v = r[j].tr_mul(&n);
    }
    if let Some(v) = hist.twist.as_deref_mut() {
        *v = 0.0;
    }
    if let Some(v) = hist.sliding.as_deref_mut() {
        *v = Vector3::zeros();
    }
    if let Some(v) = hist.rolling.as_deref_mut() {
        *v = Vector3::zeros();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::HistoryLayout;
    use crate::engine::neighbor::NeighborList;

    /// A contact list of the given pairs over `n` particles.
    fn list(n: usize, pairs: &[(u32, u32)]) -> ContactList {
        let mut nl = NeighborList::default();
        nl.i = pairs.iter().map(|p| p.0).collect();
        nl.j = pairs.iter().map(|p| p.1).collect();
        let mut c = ContactList::new(HistoryLayout::default());
        c.adopt(&nl, n);
        c
    }

    #[test]
    fn owner_ranges_split_the_particles_spanning_a_boundary() {
        // a chain 0-1-2-…: pair k = (k, k+1); 4 chunks, 2 ranges of 2 chunks (pairs 0..512,
        // 512..): only particle 512 (pairs 511 and 512) has pairs in both
        let n = 4 * CHUNK;
        let pairs: Vec<(u32, u32)> = (0..n as u32 - 1).map(|k| (k, k + 1)).collect();
        let c = list(n, &pairs);
        let mut o = OwnerRanges::default();
        o.prepare(&c, 2);
        assert_eq!(o.ranges, [0, 2, 4]);
        assert_eq!(o.split_list, [2 * CHUNK as u32]);
        // (511, 512) is in range 0, the home of both; (512, 513) in range 1, the home of 513
        // but not of 512: the only record
        assert_eq!(o.home[2 * CHUNK], 0);
        assert_eq!(o.home[2 * CHUNK + 1], 1);
        assert_eq!(o.mode[2 * CHUNK], 1);
        assert_eq!(o.mode.iter().filter(|&&m| m != 0).count(), 1);
        assert_eq!(o.beyond_home(2 * CHUNK), 2 * CHUNK);
        // 3 ranges of 4 chunks: [0, 1), [1, 2), [2, 4)
        o.prepare(&c, 3);
        assert_eq!(o.ranges, [0, 1, 2, 4]);
        assert_eq!(o.split_list, [CHUNK as u32, 2 * CHUNK as u32]);
        // the same key: kept; a new pair list: recomputed
        let key = o.key;
        o.prepare(&c, 3);
        assert_eq!(o.key, key);
        // (0, last) as pair 1 (the list stays sorted): the last particle now has pairs in
        // both ranges, and the boundary moves down by one particle
        let mut pairs2 = pairs.clone();
        pairs2.insert(1, (0, n as u32 - 1));
        let c2 = list(n, &pairs2);
        assert_ne!(c2.generation(), c.generation());
        o.prepare(&c2, 2);
        assert_eq!(o.split_list, [2 * CHUNK as u32 - 1, n as u32 - 1]);
    }
}
