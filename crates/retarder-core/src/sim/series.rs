//! A time series: named columns (with their units in the names), rows on the output grid.

/// Rows of equally many values, stored row-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    /// Column names, e.g. `speed_m_s` (docs/physics.md §10).
    pub columns: Vec<&'static str>,
    /// Row-major values, `rows × columns.len()`.
    pub data: Vec<f64>,
}

impl TimeSeries {
    /// An empty series with these columns.
    pub fn new(columns: &[&'static str]) -> Self {
        Self { columns: columns.to_vec(), data: Vec::new() }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.columns.len()).unwrap_or(0)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.columns.len();
        &self.data[i * n..(i + 1) * n]
    }

    /// Index of a column.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| *c == name)
    }

    /// A column's values (empty if there is no such column).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.index(name) {
            Some(j) => (0..self.len()).map(|i| self.row(i)[j]).collect(),
            None => Vec::new(),
        }
    }

    /// The last value of a column.
    pub fn last(&self, name: &str) -> Option<f64> {
        let j = self.index(name)?;
        (!self.is_empty()).then(|| self.row(self.len() - 1)[j])
    }
}
