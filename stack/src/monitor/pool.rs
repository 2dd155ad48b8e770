//! Recycled point buffers, so that a monitor frame allocates nothing in steady
//! state.

use predict::Point;

/// Point buffers given back after use, taken again instead of allocating.
#[derive(Debug, Default)]
pub(super) struct Pool(Vec<Vec<Point>>);

impl Pool {
    /// A recycled buffer (with whatever it held), or a new empty one.
    pub(super) fn take(&mut self) -> Vec<Point> {
        self.0.pop().unwrap_or_default()
    }

    /// Gives `buffer` back for reuse.
    pub(super) fn give(&mut self, buffer: Vec<Point>) {
        self.0.push(buffer);
    }

    /// Gives every one of `buffers` back, in order.
    pub(super) fn give_all(&mut self, buffers: impl IntoIterator<Item = Vec<Point>>) {
        self.0.extend(buffers);
    }
}
