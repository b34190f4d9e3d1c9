//! The default EKF arithmetic: covariance propagation on the Jacobian's
//! fixed block pattern and one rank-1 update per measured component.

use super::{ChannelMask, Ekf, EkfError, UpdateInfo};
use crate::jacobian::{state_jacobian_blocks, JacobianBlocks};
use crate::math::wrap_angle;
use crate::real::Real;
use crate::{idx, Input, Mat12, State};

/// `$body` for `$i` = 0, 1, ..., 11, written out. A loop over the twelve
/// components of a lane type is vectorized by LLVM across components, with
/// gathers (each component's lanes are a stride apart), which made eight
/// AVX-512 lanes twice as slow as four AVX2 lanes; written out, each lane
/// operation becomes one vector instruction. Scalar results are unchanged
/// (the same operations in the same order).
macro_rules! unroll12 {
    ($i:ident => $body:block) => {{
        unroll12!(@ $i $body; 0 1 2 3 4 5 6 7 8 9 10 11);
    }};
    (@ $i:ident $body:block; $($n:literal)*) => {{
        $({
            let $i: usize = $n;
            $body
        })*
    }};
}

/// The first twelve values of `s`, element by element: a slice copy becomes
/// a `memcpy` call for a lane type (768 bytes for eight lanes), around which
/// every live vector register is spilled.
#[inline(always)]
fn load12<T: Real>(s: &[T]) -> [T; 12] {
    let mut v = [T::zero(); 12];
    unroll12!(r => {
        v[r] = s[r];
    });
    v
}

impl<T: Real> Ekf<T> {
    /// `P ← Φ P Φᵀ + Q` on A's block pattern ([`propagate_blocks`]).
    #[inline(always)]
    pub(super) fn propagate_structured(&mut self, u: &Input<T>, ts: T) {
        let a = state_jacobian_blocks(&self.x, u, &self.params);
        propagate_blocks(&mut self.p, &a, ts, &self.q);
    }

    /// The structured update: with R diagonal, the M components are fused one
    /// at a time (sequential scalar updates give exactly the batch posterior
    /// and the batch NIS: S = L D Lᵀ orthogonalizes the innovations). For a
    /// scalar update with `a = P e_i`, `s = a_i + r_i` and the optimal gain
    /// `k = a / s`, the Joseph form `P - k aᵀ - a kᵀ + s k kᵀ` equals
    /// `P - a aᵀ / s` (the terms `s k kᵀ` and `k aᵀ` cancel up to rounding),
    /// which is positive definite whenever P is: `P^½ (I - v vᵀ / s) P^½`
    /// with `|v|² = a_i < s` has eigenvalues scaled by 1 or `r_i / s > 0`.
    /// So one rank-1 update per component, no matrix inverse; the result is
    /// symmetrized at the end. Components not in `mask` are skipped; if the
    /// NIS exceeds `gate` nothing is written back.
    #[inline(always)]
    pub(super) fn update_sequential<const M: usize>(
        &mut self,
        y: &State<T>,
        mask: ChannelMask,
        gate: T,
    ) -> Result<UpdateInfo<T>, EkfError> {
        let mut nis = T::zero();
        let mut x = [T::zero(); 12];
        x.copy_from_slice(self.x.as_slice());
        // P is symmetric: P[12 c + r] is both P[r][c] and P[c][r].
        let column = |p: &[T], c: usize| -> [T; 12] { load12(&p[12 * c..12 * c + 12]) };
        // The rank-1 updates in their order: column c of P gets
        // `P[c][r] -= k_u[c] a_u[r]` for u = 0, 1, ... with `k_u = a_u / s_u`;
        // `a_u` is column i_u after the updates before u. Column by column
        // (each held in registers while all its updates are applied) rather
        // than update by update over the whole matrix: the same operations
        // on every entry in the same order, so the same bits, with P loaded
        // and stored once instead of once per update. Only `a_u` and
        // `1 / s_u` are kept (`k_u[c]` is recomputed, the same product): the
        // fewer lane matrices on the stack, the fewer to zero and copy.
        let mut a_of = [[T::zero(); 12]; M];
        let mut inv_of = [T::zero(); M];
        let mut comp = [0usize; M];
        let mut n = 0;
        for i in 0..M {
            if mask & (1 << i) == 0 {
                continue;
            }
            let mut nu = y[i] - x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                nu = wrap_angle(nu);
            }
            // `a` in registers, stored once.
            let mut a = column(self.p.as_slice(), i);
            for (au, &inv) in a_of[..n].iter().zip(&inv_of[..n]) {
                let kc = au[i] * inv;
                unroll12!(r => {
                    a[r] -= kc * au[r];
                });
            }
            let s = a[i] + self.r[i];
            // 0 < s < inf: positive and finite (NaN fails), in compares a
            // lane type does all at once.
            if !T::all_lanes(s.simd_gt(T::zero()) & s.simd_lt(T::lit(f64::INFINITY))) {
                return Err(EkfError::InnovationNotPositiveDefinite);
            }
            let inv = T::one() / s;
            unroll12!(j => {
                x[j] += (a[j] * inv) * nu;
            });
            nis += nu * nu * inv;
            unroll12!(r => {
                a_of[n][r] = a[r];
            });
            (inv_of[n], comp[n]) = (inv, i);
            n += 1;
        }
        // Rejected by the innovation gate: the filter keeps its state (per
        // lane: a lane type writes back only the accepted lanes).
        let rejected = nis.simd_gt(gate);
        if T::all_lanes(rejected) {
            return Ok(UpdateInfo { nis });
        }
        let partial = T::any_lane(rejected);
        // Copied only when needed (`then_some` would copy P every time).
        let before = if partial { Some(self.p) } else { None };
        // Every column after all the updates, written over its own (each
        // column reads only itself); a measured component's column is `a_u`
        // (the updates before u applied) continued from u.
        let dst = self.p.as_mut_slice();
        for c in 0..12 {
            let (mut v, from) = match comp[..n].iter().position(|&i| i == c) {
                Some(u) => (load12(&a_of[u]), u),
                None => (column(dst, c), 0),
            };
            for (au, &inv) in a_of[from..n].iter().zip(&inv_of[from..n]) {
                let kc = au[c] * inv;
                unroll12!(r => {
                    v[r] -= kc * au[r];
                });
            }
            unroll12!(r => {
                dst[12 * c + r] = v[r];
            });
        }
        for c in 0..12 {
            for r in c..12 {
                let mut v = T::lit(0.5) * (dst[12 * c + r] + dst[12 * r + c]);
                if let Some(old) = &before {
                    v = v.select(!rejected, old[(r, c)]);
                }
                dst[12 * c + r] = v;
                dst[12 * r + c] = v;
            }
        }
        let mut x = State::<T>::from(x);
        if partial {
            x = crate::real::select_matrix(rejected, &self.x, &x);
        }
        self.x = x;
        Ok(UpdateInfo { nis })
    }
}

/// `P ← Φ P Φᵀ + Q` with `Φ = I + Ts A`, using A's fixed block pattern
/// ([`JacobianBlocks`]): `M = Φ P` row block by row block, then `M Φᵀ`
/// column block by column block, 2 × 12 × (6 + 8 + 3 + 6) = 552
/// multiply-adds instead of 2 × 12³ = 3456, with every index fixed.
#[inline(always)]
fn propagate_blocks<T: Real>(p: &mut Mat12<T>, a: &JacobianBlocks<T>, ts: T, q: &Mat12<T>) {
    // P is symmetric: src[12 j + k] is both P[j][k] and P[k][j].
    let src = p.as_slice();
    let row = |j: usize| -> [T; 12] { load12(&src[12 * j..12 * j + 12]) };
    let mut m = [[T::zero(); 12]; 12];
    for k in 0..3 {
        let (pos, ang, vel, rate) = (row(k), row(3 + k), row(6 + k), row(9 + k));
        unroll12!(c => {
            m[k][c] = pos[c] + ts * vel[c];
            m[3 + k][c] = ang[c] + ts * rate[c];
        });
    }
    for k in 0..3 {
        let vel = row(6 + k);
        let (a0, a1, a2) = (row(3), row(4), row(5));
        let (r0, r1, r2) = (row(9), row(10), row(11));
        let t = a.t[k];
        let g = a.g[k];
        unroll12!(c => {
            m[6 + k][c] =
                vel[c] + ts * (t[0] * a0[c] + t[1] * a1[c] + t[2] * a2[c] + a.d[k] * vel[c]);
        });
        let rate = row(9 + k);
        unroll12!(c => {
            m[9 + k][c] = rate[c] + ts * (g[0] * r0[c] + g[1] * r1[c] + g[2] * r2[c]);
        });
    }
    // N = M Φᵀ, row by row of M, written over P (no longer read): row r of
    // N where P's column r was. The symmetrization below reads N[c][r] and
    // N[r][c] and writes both, pair by pair, in place.
    let dst = p.as_mut_slice();
    let qs = q.as_slice();
    for r in 0..12 {
        let mr = m[r];
        let nr = &mut dst[12 * r..12 * r + 12];
        for k in 0..3 {
            nr[k] = mr[k] + ts * mr[6 + k];
            nr[3 + k] = mr[3 + k] + ts * mr[9 + k];
            let (t, g) = (a.t[k], a.g[k]);
            nr[6 + k] =
                mr[6 + k] + ts * (t[0] * mr[3] + t[1] * mr[4] + t[2] * mr[5] + a.d[k] * mr[6 + k]);
            nr[9 + k] = mr[9 + k] + ts * (g[0] * mr[9] + g[1] * mr[10] + g[2] * mr[11]);
        }
    }
    for c in 0..12 {
        for r in c..12 {
            // Symmetrize while writing: average the two computed halves.
            let v = T::lit(0.5) * (dst[12 * c + r] + dst[12 * r + c]) + qs[12 * c + r];
            dst[12 * c + r] = v;
            dst[12 * r + c] = v;
        }
    }
}
