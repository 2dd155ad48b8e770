//! A fixed-capacity ring buffer of the most recent observations.

/// The last `capacity` values pushed, oldest first when full.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ring<T> {
    values: Vec<T>,
    capacity: usize,
    next: usize,
}

impl<T: Copy> Ring<T> {
    pub(crate) fn new(capacity: usize) -> Self {
        // No allocation up front: a huge window asked for (from a command line)
        // costs memory only as values arrive.
        Self {
            values: Vec::new(),
            capacity,
            next: 0,
        }
    }

    pub(crate) fn is_full(&self) -> bool {
        self.values.len() == self.capacity
    }

    /// Pushes `value`; returns the value it evicts once the ring is full.
    pub(crate) fn push(&mut self, value: T) -> Option<T> {
        if self.values.len() < self.capacity {
            self.values.push(value);
            None
        } else {
            let old = std::mem::replace(&mut self.values[self.next], value);
            // Not `% capacity`: an integer division on every push.
            self.next += 1;
            if self.next == self.capacity {
                self.next = 0;
            }
            Some(old)
        }
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = &T> {
        self.values.iter()
    }

    pub(crate) fn clear(&mut self) {
        self.values.clear();
        self.next = 0;
    }
}
