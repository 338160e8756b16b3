//! One column of a row-major table, read in place: the arrays a run returned (an hour's nominal
//! is 60 MB) and the columns a writer formats, without copying them into a layout of their own.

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
        (offset < stride && flat.len() % stride == 0).then_some(Column {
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
}
