//! The per-lane lists of who is ahead of whom, kept from step to step: a step
//! moves vehicles little, so the lists of the step before, sorted again, are
//! cheap to bring up to date.

use super::vehicle::Vehicle;

/// What [`World::reorder`](super::world::World::reorder) keeps between steps:
/// the lists as they stood, and where each vehicle moved when some left the
/// world.
#[derive(Debug, Default)]
pub(crate) struct Reorder {
    /// The per-lane lists of the step before, indices as they were then.
    previous: Vec<Vec<usize>>,
    /// Each index of the step before → its index now (`usize::MAX`: gone).
    moved: Vec<usize>,
    /// Whether a vehicle has been placed in a list (a check on the lists).
    placed: Vec<bool>,
    /// Steps whose lists had to be rebuilt from scratch (none, while the
    /// lists are kept right).
    pub(crate) rebuilt: u64,
}

impl Reorder {
    /// Records, before `vehicles` drops those marked gone, where the others
    /// will move to.
    pub(crate) fn note_removals(&mut self, vehicles: &[Vehicle]) {
        self.moved.clear();
        let mut next = 0;
        for v in vehicles {
            self.moved.push(if v.gone { usize::MAX } else { next });
            next += usize::from(!v.gone);
        }
    }

    /// Brings `order` (the lists of the step before, whose removals
    /// [`note_removals`](Self::note_removals) recorded) up to date for
    /// `vehicles`: every vehicle in its current lane's list, sorted by arc
    /// length, ties by index. `false`, with `order` to be rebuilt from scratch,
    /// when the old lists did not hold every vehicle exactly once.
    pub(crate) fn update(&mut self, order: &mut Vec<Vec<usize>>, vehicles: &[Vehicle]) -> bool {
        std::mem::swap(order, &mut self.previous);
        order.resize_with(self.previous.len(), Vec::new);
        for list in order.iter_mut() {
            list.clear();
        }
        self.placed.clear();
        self.placed.resize(vehicles.len(), false);
        if self.moved.len() != self.previous.iter().map(Vec::len).sum::<usize>() {
            return false;
        }
        for &old in self.previous.iter().flatten() {
            let Some(&i) = self.moved.get(old) else {
                return false;
            };
            if i == usize::MAX {
                continue;
            }
            match self.placed.get_mut(i) {
                Some(placed) if !*placed => *placed = true,
                _ => return false,
            }
            order[vehicles[i].lane].push(i);
        }
        if !self.placed.iter().all(|&p| p) {
            return false;
        }
        for list in order.iter_mut() {
            insertion_sort(list, vehicles);
        }
        true
    }
}

/// Sorts `list` by arc length (ties by index), cheaply when it is nearly sorted:
/// one pass, each vehicle moving back past those it has overtaken.
fn insertion_sort(list: &mut [usize], vehicles: &[Vehicle]) {
    let before = |a: usize, b: usize| {
        vehicles[a]
            .s_m
            .total_cmp(&vehicles[b].s_m)
            .then(a.cmp(&b))
            .is_lt()
    };
    for k in 1..list.len() {
        let x = list[k];
        let mut j = k;
        while j > 0 && before(x, list[j - 1]) {
            list[j] = list[j - 1];
            j -= 1;
        }
        list[j] = x;
    }
}

#[cfg(test)]
mod tests {
    use crate::{NativeBackend, TrafficBackend};

    /// After every step of the built-in scenarios (lane changes, vehicles
    /// entering and leaving, junctions), the kept lists are those rebuilt from
    /// scratch, and none had to be rebuilt.
    #[test]
    fn the_kept_lists_are_those_rebuilt_from_scratch() {
        for name in ["straight-id", "intersection-ood", "highway-to-intersection"] {
            let scenario = scenarios::builtin(name)
                .and_then(|b| b.load())
                .expect("built-in");
            let mut backend = NativeBackend::from_scenario(&scenario).expect("reset");
            for _ in 0..scenario.steps() {
                backend.step().expect("step");
                let world = backend.world.as_mut().expect("reset");
                let kept = world.order.clone();
                world.rebuild_order();
                assert_eq!(kept, world.order, "{name} at step {}", world.step);
            }
            let world = backend.world.as_ref().expect("reset");
            assert_eq!(world.reorder.rebuilt, 0, "{name}");
            let changes = world.stats.lane_changes + world.stats.exited;
            assert!(changes > 0, "{name} changes nothing");
        }
    }
}
