//! The LP of one grid point: the half-planes in `(u, x)` of its constraints, and the
//! exact extremes of `x` over their intersection.
//!
//! Every constraint becomes bounds `u ≤ p + q·x` (upper lines) or `u ≥ p + q·x` (lower
//! lines), or, when it does not involve `u`, bounds on `x`. For fixed `x` the admissible
//! `u` are `[L(x), U(x)]` with `U` the lower envelope of the upper lines (concave) and `L`
//! the upper envelope of the lower lines (convex); `g = U − L` is concave and piecewise
//! linear, so the admissible `x` form an interval. Its ends are found by Newton's method
//! on `g` from the outside: each step follows the pair of lines active at the current
//! point, never passes the root (a line pair bounds `g` from above), and meets a new pair
//! or the root, so it ends after at most as many steps as `g` has pieces (2–4 in
//! practice). No allocation after the first call (the line buffers are reused).

use crate::error::{Conflict, Source};
use crate::problem::{Constraint, Discretisation, Problem};

/// The two lines of each constraint, `u ≤ p_up + q·x` and `u ≥ p_dn + q·x` (they share
/// the slope), stored as columns so one loop evaluates both envelopes. A one-sided
/// constraint has `p_up = +∞` or `p_dn = −∞`, which never wins the envelope.
#[derive(Debug, Clone, Default)]
struct Lines {
    p_up: Vec<f64>,
    p_dn: Vec<f64>,
    q: Vec<f64>,
    source: Vec<u32>,
}

impl Lines {
    fn clear(&mut self) {
        self.p_up.clear();
        self.p_dn.clear();
        self.q.clear();
        self.source.clear();
    }

    #[inline(always)]
    fn push(&mut self, p_up: f64, p_dn: f64, q: f64, source: u32) {
        self.p_up.push(p_up);
        self.p_dn.push(p_dn);
        self.q.push(q);
        self.source.push(source);
    }

    /// A placeholder for a constraint without `s̈` (it bounds `x` directly), so that line
    /// `j` is constraint `j` at every interval (the warm start relies on it).
    fn push_inactive(&mut self, source: u32) {
        self.push(f64::INFINITY, f64::NEG_INFINITY, 0.0, source);
    }

    /// `(U(x), L(x))`: the smallest upper and the largest lower line (`+∞`, `−∞` without
    /// lines). `if v < m` rather than `f64::min`, whose NaN rule blocks vectorising; `x`
    /// is finite, so every value is a number or ±∞.
    fn envelopes(&self, x: f64) -> (f64, f64) {
        let (mut up, mut lo) = (f64::INFINITY, f64::NEG_INFINITY);
        for ((pu, pd), q) in self.p_up.iter().zip(&self.p_dn).zip(&self.q) {
            let qx = q * x;
            let (u, l) = (pu + qx, pd + qx);
            up = if u < up { u } else { up };
            lo = if l > lo { l } else { lo };
        }
        (up, lo)
    }

    /// The first constraint whose upper (`upper = true`) or lower line attains `v` at `x`.
    fn index_of(&self, x: f64, v: f64, upper: bool) -> usize {
        let p = if upper { &self.p_up } else { &self.p_dn };
        p.iter()
            .zip(&self.q)
            .position(|(p, q)| p + q * x == v)
            .unwrap_or(0)
    }
}

/// Which LP to build.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StageKind {
    /// Interval `i` to `i + 1`, with `K_{i+1}` given.
    Interval { next: [f64; 2] },
    /// The last grid point alone (any `u`).
    Last,
}

/// Newton steps before giving up (each step changes the active line pair, so this is
/// far above the number of pieces of `g` for any real problem).
const MAX_STEPS: usize = 100;

/// Compact line source: `2k` for constraint `k` of the stage's own point, `2k + 1` for the
/// next point's, [`NEXT_SET`] for the reach constraint.
const NEXT_SET: u32 = u32::MAX;

#[derive(Debug, Clone, Default)]
pub(crate) struct Stage {
    point: usize,
    lines: Lines,
    x_lo: f64,
    x_lo_src: Option<Source>,
    x_hi: f64,
    x_hi_src: Option<Source>,
    conflict: Option<Conflict>,
    /// The line pair active at the last interval's largest `x`: its crossing is a valid
    /// start from the right for this interval's Newton iteration (any pair bounds `g`
    /// from above), and usually the answer.
    hint: Option<(usize, usize)>,
}

/// `g` within this relative size of the magnitudes of `U` and `L` counts as zero: the
/// lines' offsets carry rounding of that order.
fn tol(up: f64, lo: f64) -> f64 {
    let m = up.abs().max(lo.abs());
    1e-12 * if m.is_finite() { m.max(1.0) } else { 1.0 }
}

impl Stage {
    /// Forget the warm start (each solve starts afresh, so a reused [`crate::Solver`]
    /// gives bit-identical results).
    pub(crate) fn reset_hint(&mut self) {
        self.hint = None;
    }

    pub(crate) fn build(&mut self, pb: &Problem, i: usize, kind: StageKind, disc: Discretisation) {
        self.lines.clear();
        self.point = i;
        self.conflict = None;
        self.x_lo = 0.0;
        self.x_lo_src = Some(Source::NonNegativeSpeed);
        self.x_hi = pb.x_max(i);
        self.x_hi_src = Some(Source::SpeedLimit { point: i });
        for (k, c) in pb.constraints(i).iter().enumerate() {
            self.add(c.a, c.b, c, 2 * k as u32);
        }
        if let StageKind::Interval { next } = kind {
            let d = pb.grid()[i + 1] - pb.grid()[i];
            if disc == Discretisation::Interpolation {
                for (k, c) in pb.constraints(i + 1).iter().enumerate() {
                    // At s_{i+1}: a·u + b·(x + 2Δu) + c.
                    self.add(c.a + 2.0 * d * c.b, c.b, c, 2 * k as u32 + 1);
                }
            }
            let reach = Constraint {
                a: 2.0 * d,
                b: 1.0,
                c: 0.0,
                lo: next[0],
                hi: next[1],
            };
            self.add(reach.a, reach.b, &reach, NEXT_SET);
        }
    }

    /// Add `lo ≤ α·u + β·x + c ≤ hi`.
    #[inline(always)]
    fn add(&mut self, alpha: f64, beta: f64, c: &Constraint, code: u32) {
        let (lo, hi, g) = (c.lo, c.hi, c.c);
        if alpha == 0.0 {
            let source = self.decode(code);
            if beta == 0.0 {
                if (g < lo || g > hi) && self.conflict.is_none() {
                    self.conflict = Some(Conflict::Static {
                        source,
                        value: g,
                        lo,
                        hi,
                    });
                }
                self.lines.push_inactive(code);
                return;
            }
            let (xl, xh) = if beta > 0.0 {
                ((lo - g) / beta, (hi - g) / beta)
            } else {
                ((hi - g) / beta, (lo - g) / beta)
            };
            self.restrict_x(xl, xh, source);
            self.lines.push_inactive(code);
            return;
        }
        let inv = 1.0 / alpha;
        let q = -beta * inv;
        let pos = alpha > 0.0;
        let up = if pos { hi } else { lo };
        let dn = if pos { lo } else { hi };
        // An infinite bound gives ±∞ here (one-sided), with the right sign for its side.
        self.lines.push((up - g) * inv, (dn - g) * inv, q, code);
    }

    fn decode(&self, code: u32) -> Source {
        if code == NEXT_SET {
            Source::NextSet
        } else {
            Source::Constraint {
                k: (code / 2) as usize,
                point: self.point + (code % 2) as usize,
            }
        }
    }

    /// Intersect the admissible `x` with `[lo, hi]`.
    pub(crate) fn restrict_x(&mut self, lo: f64, hi: f64, source: Source) {
        if lo > self.x_lo {
            self.x_lo = lo;
            self.x_lo_src = Some(source);
        }
        if hi < self.x_hi {
            self.x_hi = hi;
            self.x_hi_src = Some(source);
        }
    }

    /// `(U(x), L(x))`; `U = +∞`, `L = −∞` without lines.
    fn envelopes(&self, x: f64) -> (f64, f64) {
        self.lines.envelopes(x)
    }

    /// The active lines `(upper, lower)` at `x` where `g(x) < 0` (so both exist).
    fn active(&self, x: f64, up: f64, lo: f64) -> (usize, usize) {
        (
            self.lines.index_of(x, up, true),
            self.lines.index_of(x, lo, false),
        )
    }

    /// Slope of `g` along the active pair.
    fn slope(&self, (iu, il): (usize, usize)) -> f64 {
        self.lines.q[iu] - self.lines.q[il]
    }

    fn pair(&self, (iu, il): (usize, usize)) -> Conflict {
        Conflict::Pair {
            upper: self.decode(self.lines.source[iu]),
            lower: self.decode(self.lines.source[il]),
        }
    }

    fn precheck(&self) -> Result<(), Conflict> {
        if let Some(c) = self.conflict {
            return Err(c);
        }
        // x bounds crossing by less than rounding (1e-12 relative) are treated as equal.
        if self.x_lo > self.x_hi + 1e-12 * self.x_hi.abs().max(1.0) {
            return Err(Conflict::SpeedRange {
                lower: self.x_lo_src.unwrap_or(Source::NonNegativeSpeed),
                lower_value: self.x_lo,
                upper: self.x_hi_src.unwrap_or(Source::NonNegativeSpeed),
                upper_value: self.x_hi,
            });
        }
        Ok(())
    }

    /// Smallest admissible `x`.
    pub(crate) fn min_x(&self) -> Result<f64, Conflict> {
        self.precheck()?;
        let mut x = self.x_lo;
        let mut last = (0, 0);
        for _ in 0..MAX_STEPS {
            let (up, lo) = self.envelopes(x);
            let g = up - lo;
            if g >= -tol(up, lo) {
                return Ok(x);
            }
            last = self.active(x, up, lo);
            let slope = self.slope(last);
            if !(slope > 0.0) {
                return Err(self.pair(last));
            }
            let next = x - g / slope;
            if next > self.x_hi {
                if x >= self.x_hi {
                    return Err(self.pair(last));
                }
                x = self.x_hi;
            } else if next > x {
                x = next;
            } else {
                // The step is below x's rounding (a steep line pair, e.g. a nearly
                // vanishing s̈ coefficient): x is the root to machine precision.
                return Ok(x);
            }
        }
        Err(self.pair(last))
    }

    /// Largest admissible `x`, given the smallest `lo` (which is admissible).
    pub(crate) fn max_x(&mut self, lo: f64) -> Result<f64, Conflict> {
        let feasible = |x: f64| {
            let (u, l) = self.envelopes(x);
            u - l >= -tol(u, l)
        };
        let mut x = self.x_hi;
        if !x.is_finite() {
            // No speed bound: step out geometrically from the known admissible point
            // until x is inadmissible (then Newton comes back from the right) or huge.
            x = (2.0 * lo).max(lo + 1.0);
            while feasible(x) {
                if x > 1e200 {
                    return Ok(f64::INFINITY);
                }
                x *= 16.0;
            }
        }
        // Warm start: where the last interval's active pair crosses, if that is to the
        // left (the largest admissible x is never right of any downward pair crossing).
        if let Some((iu, il)) = self.hint {
            let l = &self.lines;
            if iu < l.q.len() && il < l.q.len() {
                let slope = l.q[iu] - l.q[il];
                let x0 = (l.p_dn[il] - l.p_up[iu]) / slope;
                if slope < 0.0 && x0.is_finite() && x0 >= lo && x0 < x {
                    x = x0;
                }
            }
        }
        let mut last = (0, 0);
        for step in 0..MAX_STEPS {
            let (up, low) = self.envelopes(x);
            let g = up - low;
            if g >= -tol(up, low) {
                if step > 0 {
                    self.hint = Some(last);
                }
                return Ok(x);
            }
            last = self.active(x, up, low);
            let slope = self.slope(last);
            if !(slope < 0.0) {
                // Mathematically impossible (lo is admissible, so g falls from lo to x);
                // only rounding gets here: bisect between lo and x instead.
                return Ok(self.bisect(lo, x));
            }
            let next = x - g / slope;
            if next < lo {
                // The root lies at or above the known admissible lo: only rounding brings
                // Newton below it.
                return Ok(lo);
            } else if next < x {
                x = next;
            } else {
                // The step is below x's rounding: x is the root to machine precision.
                return Ok(x);
            }
        }
        Err(self.pair(last))
    }

    /// The boundary of the admissible `x` between an admissible `a` and an inadmissible
    /// `b > a`, by bisection (a fallback for rounding trouble, 60 halvings).
    fn bisect(&self, mut a: f64, mut b: f64) -> f64 {
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            let (u, l) = self.envelopes(m);
            if u - l >= -tol(u, l) {
                a = m;
            } else {
                b = m;
            }
        }
        a
    }

    /// Largest admissible `u` at `x` on interval `i` (`+∞` if nothing bounds it): the
    /// upper envelope of [`Stage::build`]'s lines at one `x`, computed directly from the
    /// constraints without storing lines (the forward pass needs only this).
    pub(crate) fn max_u(
        pb: &Problem,
        i: usize,
        x: f64,
        next: [f64; 2],
        disc: Discretisation,
    ) -> f64 {
        let d = pb.grid()[i + 1] - pb.grid()[i];
        let bound = |alpha: f64, rest: f64, c: &Constraint| {
            // alpha·u + rest ∈ [lo, hi]
            if alpha > 0.0 {
                (c.hi - rest) / alpha
            } else if alpha < 0.0 {
                (c.lo - rest) / alpha
            } else {
                f64::INFINITY
            }
        };
        let mut u = (next[1] - x) / (2.0 * d);
        for c in pb.constraints(i) {
            u = u.min(bound(c.a, c.b * x + c.c, c));
        }
        if disc == Discretisation::Interpolation {
            for c in pb.constraints(i + 1) {
                u = u.min(bound(c.a + 2.0 * d * c.b, c.b * x + c.c, c));
            }
        }
        u
    }
}
