//! The in-memory trace of a run: one row per recorded step, named columns.

/// The first columns of every trace, in this order (the CSV header starts so).
pub const STANDARD_COLUMNS: [&str; 18] = [
    "t",
    "x",
    "y",
    "theta",
    "x_d",
    "y_d",
    "theta_d",
    "x_e",
    "y_e",
    "theta_e",
    "v",
    "w",
    "eta_v",
    "eta_w",
    "mu",
    "eta_v_hat",
    "eta_w_hat",
    "mu_hat",
];

/// A table of `f64`, row-major, with named columns.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    columns: Vec<String>,
    data: Vec<f64>,
}

impl Trace {
    /// An empty trace with these columns; `capacity` rows are reserved.
    pub fn new(columns: Vec<String>, capacity: usize) -> Self {
        let data = Vec::with_capacity(columns.len() * capacity);
        Self { columns, data }
    }

    /// Column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Index of a column by name.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        if self.columns.is_empty() {
            0
        } else {
            self.data.len() / self.columns.len()
        }
    }

    /// Whether no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Appends a row; `row.len()` must equal the number of columns.
    #[inline]
    pub fn push_row(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.data.extend_from_slice(row);
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.columns.len();
        &self.data[i * n..(i + 1) * n]
    }

    /// Iterator over rows.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.data.chunks_exact(self.columns.len().max(1))
    }

    /// Copy of one column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.column_index(name)?;
        Some(self.rows().map(|r| r[j]).collect())
    }
}
