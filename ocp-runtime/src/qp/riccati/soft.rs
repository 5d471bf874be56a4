//! Soft constraint entries in the interior point: each has a slack `s >= 0` of its own,
//!
//! ```text
//! lo - s <= c <= hi + s,   cost l1 s + l2/2 s^2,
//! c - lo + s - tl = 0,  hi - c + s - th = 0,  tl, th, s >= 0,
//! l1 + l2 s - ll - lh - ls = 0,  tl ll = th lh = s ls = mu,
//! ```
//!
//! (where `l1 = 0` the bound `s >= 0` and `ls` are left out: stationarity gives
//! `s = (ll + lh) / l2 >= 0`, and the bound would be degenerate at an inactive row, with `s`
//! and `ls` both zero), and the slack is eliminated from each Newton system entry by entry, as
//! HPIPM eliminates its soft constraints: with `sl = ll / tl`, `sh = lh / th`, `ss = ls / s`, `vl`, `vh` the
//! entry's terms of a hard constraint, `vs = (s ls - target) / s` and the slack's stationarity
//! residual `rs`,
//!
//! ```text
//! g = l2 + ss,  Delta = g + sl + sh,  r = rs + vs,
//! ds = -(r + vl + vh) / Delta + (sh - sl) / Delta dc,
//! weight  sl + sh - (sl - sh)^2 / Delta = ((sl + sh) g + 4 sl sh) / Delta,
//! rhs     vl - vh - (sl - sh)(r + vl + vh) / Delta
//!           = (g (vl - vh) + 2 (sh vl - sl vh) - (sl - sh) r) / Delta,
//! ```
//!
//! the last forms free of the cancellation of `vl` and `sl`, which grow like `1 / tl` on the
//! active side of a violated soft row (whose weight and right-hand side stay bounded). Per
//! entry this is a diagonal change of its weight and right-hand side: the Riccati factorisation
//! keeps its size and the slacks cost `O(1)` per entry and iteration.

use super::stage::Stage;

impl Stage {
    /// Sets the slacks' stationarity residuals `rs = l1 + l2 s - ll - lh - ls`; returns the
    /// largest.
    pub(super) fn soft_stationarity(&mut self) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..self.ms.len() {
            if self.ms[i] == 0.0 {
                self.rs[i] = 0.0;
                continue;
            }
            self.rs[i] =
                self.w1[i] + self.w2[i] * self.ss[i] - self.ll[i] - self.lh[i] - self.ls[i];
            worst = worst.max(self.rs[i].abs());
        }
        worst
    }

    /// The barrier weights of the soft entries in `v` (which holds `sl + sh` on entry).
    pub(super) fn soft_weights(&mut self) {
        for i in 0..self.ms.len() {
            if self.ms[i] == 0.0 {
                continue;
            }
            let (sl, sh) = self.sides(i);
            let g = self.w2[i] + self.bound_weight(i);
            self.v[i] = ((sl + sh) * g + 4.0 * sl * sh) / (g + sl + sh);
        }
    }

    /// The right-hand side `v` of soft entry `i` from the hard one's `vl`, `vh`; keeps `w`,
    /// `Delta` and the slack's complementarity residual (in `dls`) for [`Stage::soft_step`].
    pub(super) fn soft_rhs(&mut self, i: usize, vl: f64, vh: f64, target: f64, corrector: bool) {
        let (sl, sh) = self.sides(i);
        let mut r = self.rs[i];
        if self.mb[i] != 0.0 {
            let mut cs = self.ss[i] * self.ls[i] - target;
            if corrector {
                cs += self.dss[i] * self.dls[i];
            }
            self.dls[i] = cs;
            r += cs / self.ss[i];
        }
        let g = self.w2[i] + self.bound_weight(i);
        let delta = g + sl + sh;
        // on an active side `vl` (or `vh`) and `Delta` grow like 1 / tl: only their ratio enters
        let (xl, xh) = (vl / delta, vh / delta);
        let (a, b) = (sl / delta, sh / delta);
        self.sd[i] = delta;
        self.sw[i] = r / delta + xl + xh;
        self.v[i] = g * (xl - xh) + 2.0 * (sh * xl - sl * xh) - (a - b) * r;
    }

    /// The slack step of soft entry `i` for the entry's step `dc`, and its multiplier's step;
    /// returns the slack step.
    pub(super) fn soft_step(&mut self, i: usize, dc: f64) -> f64 {
        let (sl, sh) = self.sides(i);
        let ds = -self.sw[i] + (sh - sl) / self.sd[i] * dc;
        self.dss[i] = ds;
        if self.mb[i] != 0.0 {
            self.dls[i] = (-self.dls[i] - self.ls[i] * ds) / self.ss[i];
        }
        ds
    }

    /// In the polishing, the slack of soft entry `i` and its multipliers at the entry value
    /// `c`: on a penalty (`act = -2` lower, `2` upper) the slack is the violation and the
    /// side's multiplier `l1 + l2 s`; otherwise the slack is 0 and `ls = l1 - ll - lh`.
    pub(super) fn soft_sync(&mut self, i: usize, c: f64) {
        let act = self.act[i];
        if act == -2.0 {
            self.ss[i] = self.lo[i] - c;
            self.ll[i] = self.w1[i] + self.w2[i] * self.ss[i];
            self.lh[i] = 0.0;
            self.ls[i] = 0.0;
        } else if act == 2.0 {
            self.ss[i] = c - self.hi[i];
            self.lh[i] = self.w1[i] + self.w2[i] * self.ss[i];
            self.ll[i] = 0.0;
            self.ls[i] = 0.0;
        } else {
            self.ss[i] = 0.0;
            self.ls[i] = self.w1[i] - self.ll[i] - self.lh[i];
        }
    }

    /// `ls / s` of entry `i` (0 without the bound `s >= 0`).
    fn bound_weight(&self, i: usize) -> f64 {
        if self.mb[i] != 0.0 {
            self.ls[i] / self.ss[i]
        } else {
            0.0
        }
    }

    /// `ll / tl` and `lh / th` of entry `i` (0 for an absent side).
    fn sides(&self, i: usize) -> (f64, f64) {
        (
            self.mlo[i] * self.ll[i] / self.tl[i],
            self.mhi[i] * self.lh[i] / self.th[i],
        )
    }
}
