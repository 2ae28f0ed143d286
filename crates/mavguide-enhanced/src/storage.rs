//! Storage for a [`Workspace`](crate::Workspace) on the heap, for callers with an allocator
//! (the simulator): allocated once per flight, never during one.

extern crate alloc;
use crate::{Chunk, Open, PlanCell, Workspace};
use alloc::vec;
use alloc::vec::Vec;

/// Heap storage for enhanced guidance's memory.
pub struct Storage {
    chunks: Vec<Chunk>,
    cells: Vec<PlanCell>,
    heap: Vec<Open>,
    side: usize,
}

impl Storage {
    /// The default size: 8,192 map chunks (8 m x 8 m each; some 500,000 m2 of walls' surroundings)
    /// and a 256 m planning window.
    pub fn default_size() -> Self {
        Self::new(8192, 256)
    }

    /// Storage for `chunks` map chunks (rounded up to a power of two) and a `side` x `side`
    /// planning window.
    pub fn new(chunks: usize, side: usize) -> Self {
        Storage {
            chunks: vec![Chunk::EMPTY; chunks.max(1).next_power_of_two()],
            cells: vec![PlanCell::EMPTY; side * side],
            heap: vec![Open::EMPTY; 2 * side * side],
            side,
        }
    }

    /// The workspace over this storage.
    pub fn workspace(&mut self) -> Workspace<'_> {
        Workspace {
            chunks: &mut self.chunks,
            cells: &mut self.cells,
            heap: &mut self.heap,
            side: self.side,
        }
    }
}
