//! Four f64 lanes in one AVX2 register, for the lane kernels (`forces::lanes`, `integrate::lanes`).
//!
//! Every operation is one IEEE operation per lane (no fused multiply-add), so a formula written
//! with these in the scalar code's order gives the scalar code's bits in every lane. The methods
//! are `#[inline(always)]` and only meaningful inside a function compiled with
//! `#[target_feature(enable = "avx2")]`, where the intrinsics inline to single instructions;
//! callers check the CPU first (`forces::lanes::available`).

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Sub};

/// Four f64 values, or four lane masks (all bits set = true).
#[derive(Clone, Copy)]
pub(crate) struct F4(__m256d);

impl F4 {
    /// The same value in every lane.
    #[inline(always)]
    pub fn splat(x: f64) -> F4 {
        // SAFETY: AVX is checked by the caller of the lane kernel
        unsafe { F4(_mm256_set1_pd(x)) }
    }

    /// Lanes 0..4 from four values (built in registers: no store-to-load round trip).
    #[inline(always)]
    pub fn new(a: f64, b: f64, c: f64, d: f64) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_set_pd(d, c, b, a)) }
    }

    /// Lane l = `f(l)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> f64) -> F4 {
        F4::new(f(0), f(1), f(2), f(3))
    }

    /// Lanes 0..4 from an array.
    #[inline(always)]
    pub fn load(a: &[f64; 4]) -> F4 {
        // SAFETY: four f64 in bounds; AVX as above
        unsafe { F4(_mm256_loadu_pd(a.as_ptr())) }
    }

    /// Lanes 0..4 from four consecutive f64 at `p`.
    ///
    /// # Safety
    /// `p..p + 4` is readable.
    #[inline(always)]
    pub unsafe fn load_ptr(p: *const f64) -> F4 {
        F4(_mm256_loadu_pd(p))
    }

    /// Lanes 0..4 into four consecutive f64 at `p`.
    ///
    /// # Safety
    /// `p..p + 4` is writable.
    #[inline(always)]
    pub unsafe fn store_ptr(self, p: *mut f64) {
        _mm256_storeu_pd(p, self.0)
    }

    /// Lanes 0..4 into an array.
    #[inline(always)]
    pub fn store(self, a: &mut [f64; 4]) {
        // SAFETY: four f64 in bounds; AVX as above
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) }
    }

    /// Lanes 0..4 as an array.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        self.store(&mut a);
        a
    }

    /// √x per lane (correctly rounded, as `f64::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_sqrt_pd(self.0)) }
    }

    /// |x| per lane (sign bit cleared, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> F4 {
        // SAFETY: AVX as above
        unsafe {
            let mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff));
            F4(_mm256_and_pd(self.0, mask))
        }
    }

    /// Mask of `self > o` (false where either is NaN, as the scalar `>`).
    #[inline(always)]
    pub fn gt(self, o: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
    }

    /// Mask of `self < o` (false where either is NaN).
    #[inline(always)]
    pub fn lt(self, o: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
    }

    /// Mask of `self <= o` (false where either is NaN).
    #[inline(always)]
    pub fn le(self, o: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0)) }
    }

    /// Mask of `self != o` (true where either is NaN, as the scalar `!=`).
    #[inline(always)]
    pub fn ne(self, o: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0)) }
    }

    /// The mask with every lane flipped.
    #[inline(always)]
    pub fn not(self) -> F4 {
        // SAFETY: AVX as above
        unsafe {
            let ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
            F4(_mm256_xor_pd(self.0, ones))
        }
    }

    /// Per lane: `a` where the mask `self` is set, else `b`.
    #[inline(always)]
    pub fn select(self, a: F4, b: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_blendv_pd(b.0, a.0, self.0)) }
    }

    /// Mask `self & !o`.
    #[inline(always)]
    pub fn and_not(self, o: F4) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_andnot_pd(o.0, self.0)) }
    }

    /// The lanes whose mask is set, as bits 0..4.
    #[inline(always)]
    pub fn bits(self) -> u32 {
        // SAFETY: AVX as above
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }

    /// A mask from bits 0..4 (lane l set when bit l is).
    #[inline(always)]
    pub fn mask_of(bits: u32) -> F4 {
        let m = |l: u32| if bits >> l & 1 == 1 { -1i64 } else { 0 };
        // SAFETY: AVX as above
        unsafe {
            F4(_mm256_castsi256_pd(_mm256_set_epi64x(
                m(3),
                m(2),
                m(1),
                m(0),
            )))
        }
    }
}

/// The 4 × 4 transpose: lane l of output c is lane c of input row l (rows of four consecutive
/// values of four records become one register per field).
#[inline(always)]
pub(crate) fn transpose(rows: [F4; 4]) -> [F4; 4] {
    // SAFETY: AVX as above
    unsafe {
        let [r0, r1, r2, r3] = rows.map(|r| r.0);
        let t0 = _mm256_unpacklo_pd(r0, r1);
        let t1 = _mm256_unpackhi_pd(r0, r1);
        let t2 = _mm256_unpacklo_pd(r2, r3);
        let t3 = _mm256_unpackhi_pd(r2, r3);
        [
            F4(_mm256_permute2f128_pd::<0x20>(t0, t2)),
            F4(_mm256_permute2f128_pd::<0x20>(t1, t3)),
            F4(_mm256_permute2f128_pd::<0x31>(t0, t2)),
            F4(_mm256_permute2f128_pd::<0x31>(t1, t3)),
        ]
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:ident) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                // SAFETY: AVX as above
                unsafe { F4($op(self.0, o.0)) }
            }
        }
    };
}
binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);
binary!(BitAnd, bitand, _mm256_and_pd);
binary!(BitOr, bitor, _mm256_or_pd);

impl Neg for F4 {
    type Output = F4;
    /// Sign flip (as the scalar unary minus, not 0 − x).
    #[inline(always)]
    fn neg(self) -> F4 {
        // SAFETY: AVX as above
        unsafe { F4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
    }
}

/// A 3-vector of lanes (x, y, z), the lane form of `Vector3<f64>` with its operations in
/// nalgebra's order (dot: `(x·x' + y·y') + z·z'`; cross: `(y z' − z y', z x' − x z', x y' − y x')`).
#[derive(Clone, Copy)]
pub(crate) struct V4 {
    pub x: F4,
    pub y: F4,
    pub z: F4,
}

impl V4 {
    #[inline(always)]
    pub fn splat(x: f64) -> V4 {
        V4 {
            x: F4::splat(x),
            y: F4::splat(x),
            z: F4::splat(x),
        }
    }
    #[inline(always)]
    pub fn dot(self, o: V4) -> F4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn norm_squared(self) -> F4 {
        self.dot(self)
    }
    #[inline(always)]
    pub fn cross(self, o: V4) -> V4 {
        V4 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// `s · self` per component.
    #[inline(always)]
    pub fn scale(self, s: F4) -> V4 {
        V4 {
            x: s * self.x,
            y: s * self.y,
            z: s * self.z,
        }
    }
    #[inline(always)]
    pub fn add(self, o: V4) -> V4 {
        V4 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub fn sub(self, o: V4) -> V4 {
        V4 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    /// `self / s` per component (as nalgebra's vector / scalar: one division each).
    #[inline(always)]
    pub fn div(self, s: F4) -> V4 {
        V4 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
    /// `−self` (sign flips, as nalgebra's negation).
    #[inline(always)]
    pub fn neg(self) -> V4 {
        V4 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
    /// Four consecutive 3-vectors (12 f64 at `p`: x0 y0 z0 x1 …) in lanes: three loads and
    /// six shuffles (no masked access).
    ///
    /// # Safety
    /// `p..p + 12` is readable.
    #[inline(always)]
    pub unsafe fn load_aos(p: *const f64) -> V4 {
        let (l0, l1, l2) = (
            _mm256_loadu_pd(p),
            _mm256_loadu_pd(p.add(4)),
            _mm256_loadu_pd(p.add(8)),
        );
        // pairs P0..P5 = (x0 y0) (z0 x1) (y1 z1) (x2 y2) (z2 x3) (y3 z3)
        let a = _mm256_permute2f128_pd::<0x30>(l0, l1); // P0 P3 = x0 y0 x2 y2
        let b = _mm256_permute2f128_pd::<0x21>(l0, l2); // P1 P4 = z0 x1 z2 x3
        let c = _mm256_permute2f128_pd::<0x30>(l1, l2); // P2 P5 = y1 z1 y3 z3
        V4 {
            x: F4(_mm256_shuffle_pd::<0b1010>(a, b)),
            y: F4(_mm256_shuffle_pd::<0b0101>(a, c)),
            z: F4(_mm256_shuffle_pd::<0b1010>(b, c)),
        }
    }

    /// The lanes back into four consecutive 3-vectors at `p` (the inverse of
    /// [`V4::load_aos`]: three stores).
    ///
    /// # Safety
    /// `p..p + 12` is writable.
    #[inline(always)]
    pub unsafe fn store_aos(self, p: *mut f64) {
        let (x, y, z) = (self.x.0, self.y.0, self.z.0);
        let a = _mm256_shuffle_pd::<0b0000>(x, y); // x0 y0 x2 y2
        let b = _mm256_shuffle_pd::<0b1010>(z, x); // z0 x1 z2 x3
        let c = _mm256_shuffle_pd::<0b1111>(y, z); // y1 z1 y3 z3
        _mm256_storeu_pd(p, _mm256_permute2f128_pd::<0x20>(a, b));
        _mm256_storeu_pd(p.add(4), _mm256_permute2f128_pd::<0x30>(c, a));
        _mm256_storeu_pd(p.add(8), _mm256_permute2f128_pd::<0x31>(b, c));
    }

    /// Per lane: `a` where the mask `m` is set, else `b`.
    #[inline(always)]
    pub fn select(m: F4, a: V4, b: V4) -> V4 {
        V4 {
            x: m.select(a.x, b.x),
            y: m.select(a.y, b.y),
            z: m.select(a.z, b.z),
        }
    }
    /// The components as arrays (lane l of each in element l).
    #[inline(always)]
    pub fn to_arrays(self) -> [[f64; 4]; 3] {
        [self.x.to_array(), self.y.to_array(), self.z.to_array()]
    }
}
