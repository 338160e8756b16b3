//! Columns of a row-major table, read in place: the arrays a run returned (an hour's nominal
//! is 60 MB) and the columns a writer formats, without copying them into a layout of their own.

/// Column `offset` (and the `width - 1` after it) of a table of `stride` columns.
#[derive(Clone, Copy)]
pub struct Column<'a> {
    flat: &'a [f64],
    stride: usize,
    offset: usize,
}

impl<'a> Column<'a> {
    /// Column `offset` of a table of `stride` columns; `None` when the table is not a whole
    /// number of rows or the column lies outside a row.
    pub fn new(flat: &'a [f64], stride: usize, offset: usize) -> Option<Self> {
        Self::spanning(flat, stride, offset, 1)
    }

    /// Columns `offset..offset + width`, read a row at a time by [`Column::row`].
    pub fn spanning(flat: &'a [f64], stride: usize, offset: usize, width: usize) -> Option<Self> {
        (width > 0 && offset + width <= stride && flat.len() % stride == 0).then_some(Column {
            flat,
            stride,
            offset,
        })
    }

    pub fn len(&self) -> usize {
        self.flat.len() / self.stride
    }

    pub fn is_empty(&self) -> bool {
        self.flat.is_empty()
    }

    pub fn get(&self, i: usize) -> f64 {
        self.flat[i * self.stride + self.offset]
    }

    /// `W` values of row `i` from the column on (within the row when made by `spanning` with
    /// a width of at least `W`).
    pub fn row<const W: usize>(&self, i: usize) -> [f64; W] {
        let a = i * self.stride + self.offset;
        self.flat[a..a + W].try_into().expect("W values")
    }
}
