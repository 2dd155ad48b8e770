//! One agent's rolling state inside the monitor.

use std::collections::VecDeque;

use detector::AnyDetector;
use predict::Point;
use sim::frame::AgentId;

use super::pool::Pool;
use super::slot::DetectorSlot;

/// Positions of consecutive frames, pending predictions and per-slot detectors.
pub(super) struct Track {
    pub(super) agent: AgentId,
    pub(super) scored: bool,
    pub(super) detectors: Vec<AnyDetector>,
    capacity: usize,
    last_frame: Option<u64>,
    positions: VecDeque<Point>,
    /// The true positions of the same frames, when predictions are scored against
    /// the truth rather than the observations.
    truth: VecDeque<Point>,
    /// `(frame made, prediction)`, oldest first.
    pending: VecDeque<(u64, Vec<Point>)>,
}

impl Track {
    pub(super) fn new(agent: AgentId, slots: &[DetectorSlot], capacity: usize) -> Self {
        Self {
            agent,
            scored: false,
            detectors: slots.iter().map(|s| s.detector.clone()).collect(),
            capacity,
            last_frame: None,
            positions: VecDeque::with_capacity(capacity),
            truth: VecDeque::new(),
            pending: VecDeque::new(),
        }
    }

    /// Records the observed position at frame `k` (and the true one, when
    /// predictions are scored against the truth). A gap (the agent was not seen on the
    /// previous frame) restarts the history and drops pending predictions, whose
    /// truth is incomplete; the detectors keep their state.
    pub(super) fn push(&mut self, k: u64, p: Point, truth: Option<Point>, pool: &mut Pool) {
        if self.last_frame.is_some_and(|f| f + 1 != k) {
            self.positions.clear();
            self.truth.clear();
            pool.give_all(self.pending.drain(..).map(|(_, v)| v));
        }
        if self.positions.len() == self.capacity {
            self.positions.pop_front();
        }
        self.positions.push_back(p);
        if let Some(t) = truth {
            if self.truth.len() == self.capacity {
                self.truth.pop_front();
            }
            self.truth.push_back(t);
        }
        self.last_frame = Some(k);
    }

    pub(super) fn len(&self) -> usize {
        self.positions.len()
    }

    /// The last `n` positions, oldest first.
    pub(super) fn last(&self, n: usize) -> impl Iterator<Item = Point> + '_ {
        // `range`, not `iter().skip()`: it copies the ring's two halves as slices.
        self.positions.range(self.positions.len() - n..).copied()
    }

    /// The last `n` positions predictions are scored against, oldest first: the
    /// true ones when they are kept, the observed ones otherwise.
    pub(super) fn last_scored(&self, n: usize) -> impl Iterator<Item = Point> + '_ {
        let kept = if self.truth.is_empty() {
            &self.positions
        } else {
            &self.truth
        };
        kept.range(kept.len() - n..).copied()
    }

    pub(super) fn schedule(&mut self, k: u64, predicted: Vec<Point>, horizon: usize) {
        debug_assert_eq!(predicted.len(), horizon);
        self.pending.push_back((k, predicted));
    }

    /// The prediction made at `k − scored`, whose last scored frame is `k`.
    pub(super) fn take_due(&mut self, k: u64, scored: usize) -> Option<Vec<Point>> {
        match self.pending.front() {
            Some(&(made, _)) if made + scored as u64 == k => {
                self.pending.pop_front().map(|(_, v)| v)
            }
            _ => None,
        }
    }
}
