//! Memory accounting helpers shared by the physics and engine layers (no dependencies).

/// Heap bytes of a vector's allocation (capacity × element size).
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
