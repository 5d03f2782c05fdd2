//! Eq. 12 tabulated for a single fast trajectory: H1* as a function of s = A², on a grid
//! that is uniform within each binade of s, by cubic Hermite interpolation of the exact
//! values and slopes at the nodes.
//!
//! Why A² and why this grid (measured, see `docs/README-sim.md`):
//! - A = √(y² + (ẏ/ω0)²)/D needs a square root at every RK4 stage, on the critical path of a
//!   single trajectory (each stage waits on the one before). In s = A² the stage only needs
//!   two multiply-adds after H1* of the stage before.
//! - H1*(√s) has a √s singularity at s = 0, so a uniform grid in s would need a huge number
//!   of nodes near rest. With M sub-intervals per binade [2^k, 2^(k+1)) of s, each interval
//!   spans ΔA ≈ A/(2M): the relative resolution is the same at every amplitude, which is what
//!   the √s term wants, and the exponentials' decay scale c_i is resolved to
//!   ΔA/c_i ≈ (A/c_i)/(2M), small wherever exp(−A/c_i) still matters. The interval of s
//!   and its left node come from the bits of s (exponent and top mantissa bits), so finding
//!   an interval costs a shift, not a search.
//! - Hermite with exact slopes errs by at most h⁴ max|g⁗|/384 on an interval of width h
//!   (g(s) = H1*(√s)), largest near its middle. The table measures its own error at three
//!   points per interval against `exp` ([`TabulatedEnvelope::max_error`]) and doubles M
//!   (32 … 512) until that error is below [`TARGET`] of the H1* scale |P0| + Σ|P_i|.
//!
//! Outside the tabulated range (A below 10⁻⁹ c_min, above 60 c_max; rest, divergence) the
//! exact formula is used.

use crate::aero::{AeroDamping, Envelope};

/// Error, relative to the H1* scale |P0| + Σ|P_i|, that the grid is refined to reach.
pub const TARGET: f64 = 1e-10;
/// Error, relative to the same scale, below which the table counts as accurate
/// ([`TabulatedEnvelope::is_accurate`]): the CLI's bound for using it by default.
pub const ACCURATE: f64 = 1e-9;

/// Smallest tabulated amplitude, in units of the smallest decay scale c_min.
const LOW: f64 = 1e-9;
/// Largest tabulated amplitude, in units of the largest decay scale (exp(−60) ≈ 10⁻²⁶).
const HIGH: f64 = 60.0;

/// Multiply-add, a·b + c: two roundings ([`Plain`]) or one ([`Fused`], on processors with FMA,
/// where it is also shorter on the dependency chain).
pub(super) trait MulAdd {
    fn ma(a: f64, b: f64, c: f64) -> f64;
}

/// a·b + c with a multiplication and an addition.
pub(super) struct Plain;
impl MulAdd for Plain {
    #[inline(always)]
    fn ma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// a·b + c fused; only for code compiled with the `fma` target feature (elsewhere
/// `mul_add` is a library call).
#[cfg(target_arch = "x86_64")]
pub(super) struct Fused;
#[cfg(target_arch = "x86_64")]
impl MulAdd for Fused {
    #[inline(always)]
    fn ma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// One interval of the table: H1* = c0 + c1 d + c2 d² + c3 d³ with d = s − lo, 0 ≤ d < width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Segment {
    pub(super) lo: f64,
    pub(super) width: f64,
    pub(super) c: [f64; 4],
}

impl Segment {
    /// A segment no amplitude falls in (NaN bounds), which sends every query to the table.
    pub(super) const EMPTY: Segment = Segment {
        lo: f64::NAN,
        width: f64::NAN,
        c: [0.0; 4],
    };

    /// The cubic at d = s − lo, by Estrin's scheme (a shorter dependency chain than Horner).
    #[inline(always)]
    pub(super) fn eval<F: MulAdd>(&self, d: f64) -> f64 {
        let [c0, c1, c2, c3] = self.c;
        F::ma(d * d, F::ma(c3, d, c2), F::ma(c1, d, c0))
    }

    /// The cubic's slope dH/ds at d = s − lo.
    #[inline]
    fn slope(&self, d: f64) -> f64 {
        let [_, c1, c2, c3] = self.c;
        c1 + d * (2.0 * c2 + 3.0 * c3 * d)
    }
}

/// The Eq. 12 envelope tabulated in s = A² (see the module doc): the same H1*(A) as
/// [`Envelope`] to within [`TabulatedEnvelope::max_error`], at a cost that does not grow with
/// the number of terms. Drives [`super::simulate_tabulated`], the fast single-trajectory
/// kernel; as an [`AeroDamping`] it can be checked against the envelope anywhere.
#[derive(Debug, Clone)]
pub struct TabulatedEnvelope {
    envelope: Envelope,
    /// Bits of the first node (a power of two).
    lo_bits: u64,
    /// 52 − log2(intervals per binade).
    shift: u32,
    coef: Vec<[f64; 4]>,
    per_binade: usize,
    max_error: f64,
    scale: f64,
}

impl TabulatedEnvelope {
    /// Tabulates `envelope`, refining the grid until the error found is below [`TARGET`] of
    /// the H1* scale (or at 512 intervals per binade). `None` for an envelope without
    /// exponential terms (nothing to tabulate).
    pub fn new(envelope: Envelope) -> Option<Self> {
        let terms = envelope.terms();
        if terms.is_empty() {
            return None;
        }
        let c_min = terms.iter().map(|t| t.c).fold(f64::INFINITY, f64::min);
        let c_max = terms.iter().map(|t| t.c).fold(0.0, f64::max);
        let scale = envelope.p0().abs() + terms.iter().map(|t| t.p.abs()).sum::<f64>();
        // Binades of s from below (LOW c_min)² to above (HIGH c_max)².
        let e_lo = (LOW * c_min).powi(2).log2().floor() as i32;
        let e_hi = (HIGH * c_max).powi(2).log2().ceil() as i32;
        if !(-1000..1000).contains(&e_lo) || !(-1000..1000).contains(&e_hi) {
            return None;
        }
        let lo_bits = 2f64.powi(e_lo).to_bits();
        let binades = (e_hi - e_lo) as usize;
        let mut best = None;
        for log_m in 5..=9u32 {
            let t = Self::build(&envelope, lo_bits, binades, log_m, scale);
            let done = t.max_error <= TARGET;
            best = Some(t);
            if done {
                break;
            }
        }
        best
    }

    fn build(envelope: &Envelope, lo_bits: u64, binades: usize, log_m: u32, scale: f64) -> Self {
        let shift = 52 - log_m;
        let count = binades << log_m;
        let node = |i: usize| f64::from_bits(lo_bits + ((i as u64) << shift));
        // g(s) = H1*(√s), g'(s) = H1*'(√s)/(2√s).
        let g = |s: f64| {
            let a = s.sqrt();
            let (h, d) = envelope.h1_and_slope(a);
            (h, d / (2.0 * a))
        };
        let mut coef = Vec::with_capacity(count);
        let mut max_error: f64 = 0.0;
        let (mut left, mut right) = (node(0), node(1));
        let mut gl = g(left);
        for i in 0..count {
            let gr = g(right);
            let h = right - left;
            let (g0, d0, d1) = (gl.0, gl.1, gr.1);
            // g(right) − g(left) from expm1, not by subtracting the values: near A = 0 they
            // agree to ten digits and the difference would lose them (and the slopes).
            let (a0, a1) = (left.sqrt(), right.sqrt());
            let diff: f64 = envelope
                .terms()
                .iter()
                .map(|t| t.p * (-a0 / t.c).exp() * (-(a1 - a0) / t.c).exp_m1())
                .sum();
            let delta = diff / h;
            let c = [
                g0,
                d0,
                (3.0 * delta - 2.0 * d0 - d1) / h,
                (d0 + d1 - 2.0 * delta) / (h * h),
            ];
            let seg = Segment {
                lo: left,
                width: h,
                c,
            };
            for f in [0.25, 0.5, 0.75] {
                let s = left + f * h;
                let err = (seg.eval::<Plain>(s - left) - envelope.h1(s.sqrt())).abs();
                // NaN (an overflowing slope) must not pass for accurate.
                max_error = if err.is_nan() {
                    f64::INFINITY
                } else {
                    max_error.max(err)
                };
            }
            coef.push(c);
            (left, right, gl) = (right, node(i + 2), gr);
        }
        Self {
            envelope: envelope.clone(),
            lo_bits,
            shift,
            coef,
            per_binade: 1 << log_m,
            max_error: max_error / scale,
            scale,
        }
    }

    /// The envelope tabulated.
    pub fn envelope(&self) -> &Envelope {
        &self.envelope
    }

    /// The largest error of the table found at three points of every interval, relative to
    /// the H1* scale |P0| + Σ|P_i|.
    pub fn max_error(&self) -> f64 {
        self.max_error
    }

    /// Whether [`Self::max_error`] is below [`ACCURATE`] (10⁻⁹ of the H1* scale).
    pub fn is_accurate(&self) -> bool {
        self.max_error <= ACCURATE
    }

    /// Intervals per binade of s = A² (a power of two).
    pub fn intervals_per_binade(&self) -> usize {
        self.per_binade
    }

    /// The range of A covered by the table; outside it H1* is evaluated exactly.
    pub fn table_range(&self) -> (f64, f64) {
        let lo = f64::from_bits(self.lo_bits);
        let hi = f64::from_bits(self.lo_bits + ((self.coef.len() as u64) << self.shift));
        (lo.sqrt(), hi.sqrt())
    }

    /// The interval holding s = A², if it is tabulated. NaN and s below the first node
    /// wrap around to huge indices and fail the one comparison.
    #[inline(always)]
    pub(super) fn segment(&self, s: f64) -> Option<Segment> {
        let bits = s.to_bits();
        let i = (bits.wrapping_sub(self.lo_bits) >> self.shift) as usize;
        let c = *self.coef.get(i)?;
        let lo_bits = self.lo_bits + ((i as u64) << self.shift);
        let lo = f64::from_bits(lo_bits);
        Some(Segment {
            lo,
            width: f64::from_bits(lo_bits + (1 << self.shift)) - lo,
            c,
        })
    }

    /// H1* at s = A² outside the table: the exact formula.
    #[cold]
    #[inline(never)]
    pub(super) fn exact(&self, s: f64) -> f64 {
        self.envelope.h1(s.sqrt())
    }

    /// H1* at s = A² = `base` + `w`², with `seg` the interval of the stage before: the
    /// offset d = s − lo is formed directly as w² + (base − lo) (one multiply-add after w),
    /// and the common case, d inside `seg`, costs two comparisons that the processor
    /// predicts. Otherwise `seg` moves to the interval of s (or the exact formula answers).
    #[inline(always)]
    pub(super) fn at_squared<F: MulAdd>(&self, seg: &mut Segment, base: f64, w: f64) -> f64 {
        let mut d = F::ma(w, w, base - seg.lo);
        if !(d >= 0.0 && d < seg.width) {
            let s = F::ma(w, w, base);
            match self.segment(s) {
                Some(new) => {
                    *seg = new;
                    d = s - new.lo;
                }
                None => {
                    *seg = Segment::EMPTY;
                    return self.exact(s);
                }
            }
        }
        seg.eval::<F>(d)
    }

    /// The H1* scale |P0| + Σ|P_i| the errors are measured against.
    pub fn scale(&self) -> f64 {
        self.scale
    }
}

impl AeroDamping for TabulatedEnvelope {
    #[inline]
    fn h1(&self, a: f64) -> f64 {
        let s = a * a;
        match self.segment(s) {
            Some(seg) => seg.eval::<Plain>(s - seg.lo),
            None => self.envelope.h1(a),
        }
    }
    fn dh1(&self, a: f64) -> f64 {
        self.h1_and_slope(a).1
    }
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        let s = a * a;
        match self.segment(s) {
            // dH/dA = 2A dH/ds.
            Some(seg) => (
                seg.eval::<Plain>(s - seg.lo),
                2.0 * a * seg.slope(s - seg.lo),
            ),
            None => (self.envelope.h1(a), self.envelope.dh1(a)),
        }
    }
    fn domain(&self) -> (f64, f64) {
        self.envelope.domain()
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        self.envelope.monotone_breaks()
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        self.envelope.data_range()
    }
}
