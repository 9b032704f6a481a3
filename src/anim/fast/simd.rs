//! The fast path's AVX2 code: transposes between eight lanes' records and per-component
//! vectors, entered only with an [`Avx2Fma`] token, which proves the CPU has the instructions.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

#[cfg(target_arch = "x86_64")]
use super::{Affine, JointMatrix, Lanes, LANES};

/// Proof that this CPU runs AVX2 and FMA. Only [`Avx2Fma::detect`] makes one, so code that
/// holds one may use those instructions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Avx2Fma {
    _detected: (),
}

impl Avx2Fma {
    /// The token, when the CPU has both features.
    pub fn detect() -> Option<Avx2Fma> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Some(Avx2Fma { _detected: () });
        }
        None
    }
}

/// Components `4 * group .. 4 * group + 4` of eight records (one per lane), one vector each.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn transpose4<const N: usize>(
    _token: Avx2Fma,
    rows: &[&[f32; N]; LANES],
    group: usize,
    out: &mut [Lanes],
) {
    assert!(4 * group + 4 <= N && out.len() >= 4 * group + 4);
    // SAFETY: the token proves AVX2; the assert keeps every load and store in bounds.
    unsafe { transpose4_avx2(rows, group, out) }
}

/// Lanes l and l + 4 share a register from the start (a 128-bit load into each half), which
/// leaves a 4x4 transpose within the halves: 8 shuffles for 4 components.
///
/// # Safety
/// The CPU must run AVX2; each record holds at least `4 * group + 4` floats and `out` at least
/// `4 * group + 4` vectors.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn transpose4_avx2<const N: usize>(
    rows: &[&[f32; N]; LANES],
    group: usize,
    out: &mut [Lanes],
) {
    let at = |l: usize| rows[l][4 * group..].as_ptr();
    // SAFETY: each of the two 16-byte unaligned loads reads 4 floats inside a record (see the
    // function's contract).
    let r: [__m256; 4] = std::array::from_fn(|l| unsafe { _mm256_loadu2_m128(at(l + 4), at(l)) });
    let t0 = _mm256_unpacklo_ps(r[0], r[1]);
    let t1 = _mm256_unpackhi_ps(r[0], r[1]);
    let t2 = _mm256_unpacklo_ps(r[2], r[3]);
    let t3 = _mm256_unpackhi_ps(r[2], r[3]);
    let c = [
        _mm256_shuffle_ps::<0x44>(t0, t2),
        _mm256_shuffle_ps::<0xEE>(t0, t2),
        _mm256_shuffle_ps::<0x44>(t1, t3),
        _mm256_shuffle_ps::<0xEE>(t1, t3),
    ];
    for (k, v) in c.iter().enumerate() {
        // SAFETY: an unaligned store of 8 floats into one vector of eight lanes.
        unsafe { _mm256_storeu_ps(out[4 * group + k].as_mut_ptr(), *v) };
    }
}

/// Writes each lane's three rows of `world` to `out[lane * joints + j]`.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn scatter_rows(
    _token: Avx2Fma,
    world: &Affine,
    out: &mut [JointMatrix],
    j: usize,
    joints: usize,
) {
    assert!(j < joints && out.len() >= LANES * joints);
    // SAFETY: the token proves AVX2; the assert keeps every store inside `out`.
    unsafe { scatter_rows_avx2(world, out, j, joints) }
}

/// # Safety
/// The CPU must run AVX2, and `out` holds at least `LANES * joints` matrices with `j < joints`.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn scatter_rows_avx2(world: &Affine, out: &mut [JointMatrix], j: usize, joints: usize) {
    for r in 0..3 {
        // SAFETY: unaligned loads of the 8 lanes of one component, inside `world`.
        let c: [__m256; 4] =
            std::array::from_fn(|k| unsafe { _mm256_loadu_ps(world.m[r][k].as_ptr()) });
        let t0 = _mm256_unpacklo_ps(c[0], c[1]);
        let t1 = _mm256_unpackhi_ps(c[0], c[1]);
        let t2 = _mm256_unpacklo_ps(c[2], c[3]);
        let t3 = _mm256_unpackhi_ps(c[2], c[3]);
        // Lane pairs (0, 4), (1, 5), (2, 6), (3, 7) in the two halves.
        let pairs = [
            _mm256_shuffle_ps::<0x44>(t0, t2),
            _mm256_shuffle_ps::<0xEE>(t0, t2),
            _mm256_shuffle_ps::<0x44>(t1, t3),
            _mm256_shuffle_ps::<0xEE>(t1, t3),
        ];
        for (l, v) in pairs.iter().enumerate() {
            let (low, high) = (l * joints + j, (l + 4) * joints + j);
            // SAFETY: 16-byte unaligned stores of one row into matrices `low` and `high`,
            // both inside `out` (the function's contract).
            unsafe {
                _mm_storeu_ps(out[low].rows[r].as_mut_ptr(), _mm256_castps256_ps128(*v));
                _mm_storeu_ps(
                    out[high].rows[r].as_mut_ptr(),
                    _mm256_extractf128_ps::<1>(*v),
                );
            }
        }
    }
}
