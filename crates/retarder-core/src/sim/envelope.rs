//! A bounded copy of a run's rows for its figures: every row while there are few, each
//! column's extremes per bucket of rows when there are many.
//!
//! Rows fall into buckets of `k` consecutive rows (k = 1 at first). When there are more than
//! `max_buckets` buckets, neighbours merge pairwise and k doubles, so between `max_buckets/2`
//! and `max_buckets` buckets are kept whatever the run's length. A bucket keeps, per column,
//! its smallest and largest value and which row each came from; it is drawn as two rows, the
//! extreme that came first, then the other. So a figure of a million rows shows the whole
//! envelope of every curve — a one-row spike stays visible — from a few thousand points, and
//! a monotonic curve passes exactly through its bucket ends.

use super::series::TimeSeries;
use super::sink::{OutputError, RowSink};

/// Buckets kept by default: 4 000–8 000 points a curve, enough for a figure that zooms on a
/// tenth of the run (about 4 MB for 28 columns).
pub const DEFAULT_MAX_BUCKETS: usize = 4096;

/// One column's extreme in a bucket: the value and the row it came from.
#[derive(Debug, Clone, Copy)]
struct Extreme {
    value: f64,
    row: u64,
}

/// Extremes of every column per bucket of rows; memory `O(max_buckets · columns)`.
#[derive(Debug, Clone)]
pub struct Envelope {
    columns: Vec<&'static str>,
    max_buckets: usize,
    /// Rows a full bucket holds.
    rows_per_bucket: u64,
    rows: u64,
    /// Rows in each bucket.
    count: Vec<u64>,
    /// Per bucket, per column: the smallest value (bucket-major).
    lo: Vec<Extreme>,
    /// Per bucket, per column: the largest value.
    hi: Vec<Extreme>,
}

impl Envelope {
    /// An envelope of at most `max_buckets` (at least 2) buckets.
    pub fn new(max_buckets: usize) -> Self {
        Self {
            columns: Vec::new(),
            max_buckets: max_buckets.max(2),
            rows_per_bucket: 1,
            rows: 0,
            count: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
        }
    }

    /// Rows seen.
    pub fn rows_seen(&self) -> u64 {
        self.rows
    }

    /// Whether every row is kept as it was (no bucket holds more than one row).
    pub fn is_exact(&self) -> bool {
        self.rows_per_bucket == 1
    }

    /// The rows to draw: every row, or two a bucket (the extremes in the order they came).
    pub fn series(&self) -> TimeSeries {
        let w = self.columns.len();
        let mut s = TimeSeries::new(&self.columns);
        for (b, &n) in self.count.iter().enumerate() {
            let (lo, hi) = (&self.lo[b * w..(b + 1) * w], &self.hi[b * w..(b + 1) * w]);
            if n == 1 {
                s.data.extend(lo.iter().map(|e| e.value));
                continue;
            }
            s.data.extend(lo.iter().zip(hi).map(|(l, h)| if l.row <= h.row { l.value } else { h.value }));
            s.data.extend(lo.iter().zip(hi).map(|(l, h)| if l.row <= h.row { h.value } else { l.value }));
        }
        s
    }

    /// Merges neighbouring buckets pairwise; a bucket then holds twice the rows.
    fn compact(&mut self) {
        let w = self.columns.len();
        let n = self.count.len();
        for b in 0..n.div_ceil(2) {
            let (a, c) = (2 * b, 2 * b + 1);
            let mut count = self.count[a];
            for j in 0..w {
                let (mut lo, mut hi) = (self.lo[a * w + j], self.hi[a * w + j]);
                if c < n {
                    let (l2, h2) = (self.lo[c * w + j], self.hi[c * w + j]);
                    if l2.value < lo.value {
                        lo = l2;
                    }
                    if h2.value > hi.value {
                        hi = h2;
                    }
                }
                self.lo[b * w + j] = lo;
                self.hi[b * w + j] = hi;
            }
            if c < n {
                count += self.count[c];
            }
            self.count[b] = count;
        }
        let kept = n.div_ceil(2);
        self.count.truncate(kept);
        self.lo.truncate(kept * w);
        self.hi.truncate(kept * w);
        self.rows_per_bucket *= 2;
    }
}

impl Default for Envelope {
    fn default() -> Self {
        Self::new(DEFAULT_MAX_BUCKETS)
    }
}

impl RowSink for Envelope {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        *self = Self { columns: columns.to_vec(), ..Self::new(self.max_buckets) };
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), OutputError> {
        let w = self.columns.len();
        let r = self.rows;
        self.rows += 1;
        match self.count.last_mut() {
            Some(n) if *n < self.rows_per_bucket => {
                *n += 1;
                let b = self.count.len() - 1;
                for (j, &v) in row.iter().enumerate() {
                    let (lo, hi) = (&mut self.lo[b * w + j], &mut self.hi[b * w + j]);
                    if v < lo.value {
                        *lo = Extreme { value: v, row: r };
                    }
                    if v > hi.value {
                        *hi = Extreme { value: v, row: r };
                    }
                }
            }
            _ => {
                if self.count.len() == self.max_buckets {
                    // Room by merging pairs; the row then joins the last, half-full bucket.
                    self.compact();
                    self.rows = r;
                    return self.push(row);
                }
                self.count.push(1);
                self.lo.extend(row.iter().map(|&v| Extreme { value: v, row: r }));
                self.hi.extend(row.iter().map(|&v| Extreme { value: v, row: r }));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill(env: &mut Envelope, n: usize, f: impl Fn(f64) -> f64) {
        env.begin(&["time_s", "y"]).unwrap();
        for i in 0..n {
            let t = i as f64;
            env.push(&[t, f(t)]).unwrap();
        }
    }

    #[test]
    fn few_rows_are_kept_exactly() {
        let mut env = Envelope::new(16);
        fill(&mut env, 16, |t| t * t);
        assert!(env.is_exact());
        let s = env.series();
        assert_eq!(s.column("y"), (0..16).map(|i| (i * i) as f64).collect::<Vec<_>>());
    }

    #[test]
    fn many_rows_keep_a_bounded_envelope_with_every_spike() {
        // 1 000 000 rows of a slow sine with one single-row spike: at most 2·64 points, and
        // the spike and the sine's extremes are among them.
        let mut env = Envelope::new(64);
        let y = |t: f64| if t == 777_777.0 { 50.0 } else { (t * 1e-5).sin() };
        fill(&mut env, 1_000_000, y);
        let s = env.series();
        assert!(s.len() <= 128 && s.len() >= 64, "{}", s.len());
        let ys = s.column("y");
        assert_eq!(ys.iter().copied().fold(f64::MIN, f64::max), 50.0);
        let lo = ys.iter().copied().fold(f64::MAX, f64::min);
        assert!((lo + 1.0).abs() < 1e-9, "{lo}");
        // Time stays in order and spans the run.
        let t = s.column("time_s");
        assert!(t.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!((t[0], *t.last().unwrap()), (0.0, 999_999.0));
        assert_eq!(env.rows_seen(), 1_000_000);
    }

    #[test]
    fn a_falling_curve_passes_through_its_bucket_ends() {
        let mut env = Envelope::new(8);
        fill(&mut env, 1000, |t| -t);
        let s = env.series();
        // Each point of a monotonic curve is its value at the row it is drawn at.
        for i in 0..s.len() {
            let r = s.row(i);
            assert_eq!(r[1], -r[0]);
        }
    }
}
