//! Probe for issue 10 items 1-2 (the lane kernel): the JKR root (one Halley step then Newton,
//! from the warm start), force, potential, contact radius and damping force of a block of
//! contacts, three ways: dustmd's scalar per-contact code (`jkr::newton_t`, called), the same
//! operations written lane-wise over 4 contacts in plain code (blend instead of branch, for the
//! compiler to vectorise), and the same with `std::arch` AVX2 intrinsics (run-time detected).
//! The lane versions run exactly two iterations (Halley, then Newton) and hand a block to the
//! scalar code when a lane needs a third iteration, would leave t > 0, or has no warm start;
//! they check that every output has the scalar code's bits.
//!
//!     target/release/examples/lane_jkr [MOVE_EXPONENT]
//!
//! MOVE_EXPONENT (default -7): the warm start is off the root by 10^(e ... e+2) relative
//! (-7: damped contacts, -5: undamped oscillations; see NOTES.md change 4).
// (`!(x > 0.0)` on purpose: NaN takes the scalar path)
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]
use dustmd::contact::jkr::solver::{FOUR_UC, SIX_UC2, TOL, TWELVE_UC, TWELVE_UC2, TWENTYFOUR_UC};
use dustmd::contact::jkr::{newton_t, U_BREAK as UC};
use std::time::Instant;

struct P {
    crit: f64,
    gpo: f64,
    fc: f64,
    a0: f64,
    pot: f64,
}

#[inline(always)]
fn scalar(p: &P, overlap: f64, guess: f64, rate: f64, coef: f64) -> (f64, f64, f64, f64) {
    let g = (overlap + p.crit) * p.gpo;
    let u = if g <= 0.0 || g.is_nan() {
        UC
    } else {
        let tg = guess - UC;
        let t0 = if tg > 0.0 {
            tg
        } else {
            (g / SIX_UC2).sqrt().min(g.sqrt().sqrt())
        };
        UC + newton_t(g, t0)
    };
    let u3 = u * u * u;
    let f = 4.0 * p.fc * (u3 * u3 - u3);
    let u2 = u * u;
    let u4 = u2 * u2;
    let shape = u4 * ((0.8 * u3 - 4.0 / 3.0) * u3 + 1.0 / 3.0);
    let pot = p.pot * shape;
    let a = p.a0 * (u * u);
    let damp = coef * a * rate;
    (u, f + damp, pot, a)
}

// one Halley-or-Newton iteration on 4 lanes, branch-free; returns (next, done, bad)
#[inline(always)]
fn iter4(g: &[f64; 4], t: &[f64; 4], first: bool) -> ([f64; 4], [bool; 4], [bool; 4]) {
    let mut next = [0.0; 4];
    let mut done = [false; 4];
    let mut bad = [false; 4];
    for l in 0..4 {
        let t = t[l];
        let h = t * t * ((t + FOUR_UC) * t + SIX_UC2) - g[l];
        let dh = ((4.0 * t + TWELVE_UC) * t + TWELVE_UC2) * t;
        let d2h = (12.0 * t + TWENTYFOUR_UC) * t + TWELVE_UC2;
        let dh2 = dh * dh;
        let hd2 = h * d2h;
        let halley = first && hd2.abs() <= 0.5 * dh2;
        let num = if halley { 2.0 * h * dh } else { h };
        let den = if halley { 2.0 * dh2 - hd2 } else { dh };
        let step = num / den;
        let n = t - step;
        let us = (UC + t) * step.abs();
        let dh_ = 36.0 * us * us * us <= TOL * dh2;
        let dn_ = d2h * step * step <= 2.0 * TOL * (UC + n) * dh;
        done[l] = if halley { dh_ } else { dn_ };
        bad[l] = !(n > 0.0);
        next[l] = n;
    }
    (next, done, bad)
}

/// The lane-wise version in plain code.
fn lanes(
    p: &P,
    ov: &[f64],
    guess: &[f64],
    rate: &[f64],
    coef: f64,
    u_out: &mut [f64],
    f_out: &mut [f64],
    pot_out: &mut [f64],
    a_out: &mut [f64],
) -> usize {
    let mut scalar_lanes = 0;
    let n = ov.len() / 4 * 4;
    for b in (0..n).step_by(4) {
        let mut g = [0.0; 4];
        let mut t0 = [0.0; 4];
        let mut rare = false;
        for l in 0..4 {
            g[l] = (ov[b + l] + p.crit) * p.gpo;
            let tg = guess[b + l] - UC;
            rare |= !(g[l] > 0.0) || !(tg > 0.0);
            t0[l] = tg;
        }
        let mut u = [0.0; 4];
        if !rare {
            let (t1, d1, b1) = iter4(&g, &t0, true);
            let (t2, d2, b2) = iter4(&g, &t1, false);
            for l in 0..4 {
                let ok1 = !b1[l] && d1[l];
                let ok2 = !b1[l] && !d1[l] && !b2[l] && d2[l];
                rare |= !(ok1 || ok2);
                u[l] = UC + if ok1 { t1[l] } else { t2[l] };
            }
        }
        if rare {
            for l in 0..4 {
                let (uu, f, pot, a) = scalar(p, ov[b + l], guess[b + l], rate[b + l], coef);
                u_out[b + l] = uu;
                f_out[b + l] = f;
                pot_out[b + l] = pot;
                a_out[b + l] = a;
            }
            scalar_lanes += 4;
            continue;
        }
        for l in 0..4 {
            let uu = u[l];
            let u3 = uu * uu * uu;
            let f = 4.0 * p.fc * (u3 * u3 - u3);
            let u2 = uu * uu;
            let u4 = u2 * u2;
            let shape = u4 * ((0.8 * u3 - 4.0 / 3.0) * u3 + 1.0 / 3.0);
            let a = p.a0 * (uu * uu);
            u_out[b + l] = uu;
            f_out[b + l] = f + coef * a * rate[b + l];
            pot_out[b + l] = p.pot * shape;
            a_out[b + l] = a;
        }
    }
    for k in n..ov.len() {
        let (uu, f, pot, a) = scalar(p, ov[k], guess[k], rate[k], coef);
        u_out[k] = uu;
        f_out[k] = f;
        pot_out[k] = pot;
        a_out[k] = a;
    }
    scalar_lanes
}

use std::arch::x86_64::*;
#[target_feature(enable = "avx2")]
unsafe fn iter_avx(g: __m256d, t: __m256d, first: bool) -> (__m256d, __m256d, __m256d) {
    let c = |x: f64| _mm256_set1_pd(x);
    let (add, sub, mul, div) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd, _mm256_div_pd);
    let h = sub(
        mul(mul(t, t), add(mul(add(t, c(FOUR_UC)), t), c(SIX_UC2))),
        g,
    );
    let dh = mul(
        add(mul(add(mul(c(4.0), t), c(TWELVE_UC)), t), c(TWELVE_UC2)),
        t,
    );
    let d2h = add(
        mul(add(mul(c(12.0), t), c(TWENTYFOUR_UC)), t),
        c(TWELVE_UC2),
    );
    let dh2 = mul(dh, dh);
    let hd2 = mul(h, d2h);
    let absmask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff));
    let halley = if first {
        _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_and_pd(hd2, absmask), mul(c(0.5), dh2))
    } else {
        _mm256_setzero_pd()
    };
    let num = _mm256_blendv_pd(h, mul(mul(c(2.0), h), dh), halley);
    let den = _mm256_blendv_pd(dh, sub(mul(c(2.0), dh2), hd2), halley);
    let step = div(num, den);
    let n = sub(t, step);
    let us = mul(add(c(UC), t), _mm256_and_pd(step, absmask));
    let dh_ = _mm256_cmp_pd::<_CMP_LE_OQ>(mul(mul(mul(c(36.0), us), us), us), mul(c(TOL), dh2));
    let dn_ = _mm256_cmp_pd::<_CMP_LE_OQ>(
        mul(mul(d2h, step), step),
        mul(mul(c(2.0 * TOL), add(c(UC), n)), dh),
    );
    let done = _mm256_blendv_pd(dn_, dh_, halley);
    let good = _mm256_cmp_pd::<_CMP_GT_OQ>(n, _mm256_setzero_pd());
    (n, done, good)
}

#[target_feature(enable = "avx2")]
unsafe fn lanes_intr(
    p: &P,
    ov: &[f64],
    guess: &[f64],
    rate: &[f64],
    coef: f64,
    u_out: &mut [f64],
    f_out: &mut [f64],
    pot_out: &mut [f64],
    a_out: &mut [f64],
) -> usize {
    let c = |x: f64| _mm256_set1_pd(x);
    let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
    let mut scalar_lanes = 0;
    let n = ov.len() / 4 * 4;
    for b in (0..n).step_by(4) {
        let o = _mm256_loadu_pd(ov.as_ptr().add(b));
        let g = mul(add(o, c(p.crit)), c(p.gpo));
        let tg = sub(_mm256_loadu_pd(guess.as_ptr().add(b)), c(UC));
        let z = _mm256_setzero_pd();
        let ok0 = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(g, z),
            _mm256_cmp_pd::<_CMP_GT_OQ>(tg, z),
        );
        let (t1, d1, g1) = iter_avx(g, tg, true);
        let (t2, d2, g2) = iter_avx(g, t1, false);
        let ok1 = _mm256_and_pd(g1, d1);
        let ok2 = _mm256_and_pd(_mm256_andnot_pd(d1, g1), _mm256_and_pd(g2, d2));
        let ok = _mm256_and_pd(ok0, _mm256_or_pd(ok1, ok2));
        if _mm256_movemask_pd(ok) != 0xf {
            for l in 0..4 {
                let (uu, f, pot, a) = scalar(p, ov[b + l], guess[b + l], rate[b + l], coef);
                u_out[b + l] = uu;
                f_out[b + l] = f;
                pot_out[b + l] = pot;
                a_out[b + l] = a;
            }
            scalar_lanes += 4;
            continue;
        }
        let uu = add(c(UC), _mm256_blendv_pd(t2, t1, ok1));
        let u3 = mul(mul(uu, uu), uu);
        let f = mul(c(4.0 * p.fc), sub(mul(u3, u3), u3));
        let u2 = mul(uu, uu);
        let u4 = mul(u2, u2);
        let shape = mul(
            u4,
            add(mul(sub(mul(c(0.8), u3), c(4.0 / 3.0)), u3), c(1.0 / 3.0)),
        );
        let a = mul(c(p.a0), mul(uu, uu));
        let r = _mm256_loadu_pd(rate.as_ptr().add(b));
        _mm256_storeu_pd(u_out.as_mut_ptr().add(b), uu);
        _mm256_storeu_pd(f_out.as_mut_ptr().add(b), add(f, mul(mul(c(coef), a), r)));
        _mm256_storeu_pd(pot_out.as_mut_ptr().add(b), mul(c(p.pot), shape));
        _mm256_storeu_pd(a_out.as_mut_ptr().add(b), a);
    }
    for k in n..ov.len() {
        let (uu, f, pot, a) = scalar(p, ov[k], guess[k], rate[k], coef);
        u_out[k] = uu;
        f_out[k] = f;
        pot_out[k] = pot;
        a_out[k] = a;
    }
    scalar_lanes
}

fn main() {
    // silica-like constants in units where it does not matter (relative)
    let e: f64 = std::env::args().nth(1).map_or(-7.0, |a| {
        a.parse().expect("MOVE_EXPONENT: a number, e.g. -7")
    });
    let p = P {
        crit: 1.0,
        gpo: 2.0,
        fc: 1.0,
        a0: 1.0,
        pot: 3.0,
    };
    let n = 40000;
    let mut s: u64 = 12345;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut ov = vec![0.0; n];
    let mut guess = vec![0.0; n];
    let mut rate = vec![0.0; n];
    for k in 0..n {
        ov[k] = 0.2 + 0.6 * rnd();
        let g = (ov[k] + p.crit) * p.gpo;
        let u = UC + newton_t(g, (g / SIX_UC2).sqrt().min(g.sqrt().sqrt()));
        // warm start: the root moved by ~1e-7..1e-5 since
        guess[k] = u * (1.0 + (rnd() - 0.5) * 10f64.powf(e + 2.0 * rnd()));
        rate[k] = rnd() - 0.5;
    }
    let (mut u1, mut f1, mut p1, mut a1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut u2, mut f2, mut p2, mut a2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let avx2 = is_x86_feature_detected!("avx2");
    if !avx2 {
        println!("no AVX2 on this CPU: the intrinsics version is not run");
    }
    let reps = 200;
    let mut best = [f64::INFINITY; 3];
    let mut sl = 0;
    for _round in 0..5 {
        let t0 = Instant::now();
        for _ in 0..reps {
            for k in 0..n {
                let (uu, f, pot, a) = scalar(&p, ov[k], guess[k], rate[k], 0.1);
                u1[k] = uu;
                f1[k] = f;
                p1[k] = pot;
                a1[k] = a;
            }
            std::hint::black_box(&mut f1);
        }
        best[0] = best[0].min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        for _ in 0..reps {
            sl = lanes(
                &p, &ov, &guess, &rate, 0.1, &mut u2, &mut f2, &mut p2, &mut a2,
            );
            std::hint::black_box(&mut f2);
        }
        best[1] = best[1].min(t0.elapsed().as_secs_f64());
        if avx2 {
            let t0 = Instant::now();
            for _ in 0..reps {
                sl = unsafe {
                    lanes_intr(
                        &p, &ov, &guess, &rate, 0.1, &mut u2, &mut f2, &mut p2, &mut a2,
                    )
                };
                std::hint::black_box(&mut f2);
            }
            best[2] = best[2].min(t0.elapsed().as_secs_f64());
        }
    }
    let same = |u2: &[f64], f2: &[f64], p2: &[f64], a2: &[f64]| {
        (0..n).all(|k| {
            u1[k].to_bits() == u2[k].to_bits()
                && f1[k].to_bits() == f2[k].to_bits()
                && p1[k].to_bits() == p2[k].to_bits()
                && a1[k].to_bits() == a2[k].to_bits()
        })
    };
    let sl_plain = lanes(
        &p, &ov, &guess, &rate, 0.1, &mut u2, &mut f2, &mut p2, &mut a2,
    );
    let same_plain = same(&u2, &f2, &p2, &a2);
    let same_avx2 = avx2 && {
        u2.fill(0.0);
        sl = unsafe {
            lanes_intr(
                &p, &ov, &guess, &rate, 0.1, &mut u2, &mut f2, &mut p2, &mut a2,
            )
        };
        same(&u2, &f2, &p2, &a2)
    };
    assert_eq!(sl_plain, sl);
    let per = |t: f64| t * 1e9 / (reps * n) as f64;
    println!(
        "bit-identical to the scalar code: plain lanes {same_plain}, AVX2 {same_avx2}; contacts run by the scalar fallback: {:.1} %",
        100.0 * sl as f64 / n as f64
    );
    println!(
        "ns per contact: scalar {:.2}, lanes (SSE2 build) {:.2}, lanes (std::arch AVX2) {:.2}",
        per(best[0]),
        per(best[1]),
        per(best[2])
    );
}
