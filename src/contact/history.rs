//! Per-contact history, structure of arrays. Only the arrays an enabled slot needs are
//! allocated; the others stay empty for the whole run.

use super::thornton_ning::TnState;
use nalgebra::Vector3;

/// Which history arrays a contact model needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HistoryLayout {
    /// Wada contact pointers n_i, n_j (body frames): sliding or rolling = `wada`.
    pub pointers: bool,
    /// Accumulated twist angle φ (rad): any twisting slot.
    pub twist: bool,
    /// Stored tangential displacement (m): sliding = `mindlin`.
    pub sliding: bool,
    /// Stored rolling displacement (m): rolling = `sds`.
    pub rolling: bool,
    /// Normal-model state ([`TnState`]): normal = `thornton_ning`.
    pub normal: bool,
}

/// History of every candidate pair (index = pair index of the neighbour list).
#[derive(Debug, Clone, Default)]
pub struct History {
    pub layout: HistoryLayout,
    /// Contact pointer of particle i in i's body frame (unit).
    pub pointer_i: Vec<Vector3<f64>>,
    /// Contact pointer of particle j in j's body frame (unit).
    pub pointer_j: Vec<Vector3<f64>>,
    /// Twist angle φ (rad) or LAMMPS twist history.
    pub twist: Vec<f64>,
    /// LAMMPS mindlin tangential displacement (m).
    pub sliding: Vec<Vector3<f64>>,
    /// LAMMPS sds rolling displacement (m).
    pub rolling: Vec<Vector3<f64>>,
    /// Thornton–Ning state (max overlap and force, flags, previous step).
    pub normal: Vec<TnState>,
}

impl History {
    /// Empty history with a layout.
    pub fn new(layout: HistoryLayout) -> Self {
        History {
            layout,
            ..Default::default()
        }
    }

    /// Number of f64 words stored per pair (for memory reports).
    pub fn words_per_pair(&self) -> usize {
        let l = self.layout;
        6 * l.pointers as usize
            + l.twist as usize
            + 3 * l.sliding as usize
            + 3 * l.rolling as usize
            + std::mem::size_of::<TnState>().div_ceil(8) * l.normal as usize
    }

    /// Heap bytes held by the history arrays (capacities).
    pub fn heap_bytes(&self) -> usize {
        use crate::mem::vec_bytes;
        vec_bytes(&self.pointer_i)
            + vec_bytes(&self.pointer_j)
            + vec_bytes(&self.twist)
            + vec_bytes(&self.sliding)
            + vec_bytes(&self.rolling)
            + vec_bytes(&self.normal)
    }

    /// Remove all entries, keeping capacity.
    pub fn clear(&mut self) {
        self.pointer_i.clear();
        self.pointer_j.clear();
        self.twist.clear();
        self.sliding.clear();
        self.rolling.clear();
        self.normal.clear();
    }

    /// Append a zeroed entry.
    pub fn push_zero(&mut self) {
        let z = Vector3::zeros();
        if self.layout.pointers {
            self.pointer_i.push(z);
            self.pointer_j.push(z);
        }
        if self.layout.twist {
            self.twist.push(0.0);
        }
        if self.layout.sliding {
            self.sliding.push(z);
        }
        if self.layout.rolling {
            self.rolling.push(z);
        }
        if self.layout.normal {
            self.normal.push(TnState::default());
        }
    }

    /// Append a copy of entry `k` of `other`.
    pub fn push_from(&mut self, other: &History, k: usize) {
        if self.layout.pointers {
            self.pointer_i.push(other.pointer_i[k]);
            self.pointer_j.push(other.pointer_j[k]);
        }
        if self.layout.twist {
            self.twist.push(other.twist[k]);
        }
        if self.layout.sliding {
            self.sliding.push(other.sliding[k]);
        }
        if self.layout.rolling {
            self.rolling.push(other.rolling[k]);
        }
        if self.layout.normal {
            self.normal.push(other.normal[k]);
        }
    }
}
