//! Memory accounting helpers shared by the engine and the contact histories.

/// Heap bytes of a vector's allocation (capacity × element size).
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
