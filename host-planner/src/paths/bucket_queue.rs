//! The priority queue of the Dijkstra searches: a cyclic bucket queue (Dial's algorithm with
//! buckets of width `Δ`), used label-correcting so that it stays exact.
//!
//! Entries whose costs fall in the same bucket are popped in any order. A state popped before a
//! cheaper path to it was found is simply improved, pushed again and re-expanded later, so the
//! final labels are exact shortest-path costs whatever `Δ` is; `Δ` only trades bucket scanning
//! against re-expansions. With `Δ` a fraction of the typical transition cost re-expansions are
//! rare, and push and pop are O(1), several times faster than a binary heap here.

/// Bucket queue of `(cost, state)` entries with non-negative, monotone-pushed costs.
#[derive(Debug)]
pub(crate) struct BucketQueue {
    inv_delta: f32,
    /// A power of two of buckets, indexed by `absolute index & mask`.
    buckets: Vec<Vec<(f32, u32)>>,
    mask: usize,
    /// Absolute index of the bucket being drained.
    cur: usize,
    len: usize,
}

impl BucketQueue {
    /// A queue for transition costs up to `max_step` with bucket width `delta`.
    pub(crate) fn new(delta: f32, max_step: f32) -> Self {
        const MAX_BUCKETS: f32 = 65_536.0;
        let mut delta = if delta.is_finite() && delta > 0.0 {
            delta
        } else {
            1.0
        };
        if max_step / delta > MAX_BUCKETS - 2.0 {
            delta = max_step / (MAX_BUCKETS - 2.0);
        }
        let n = ((max_step / delta).ceil() as usize + 2).next_power_of_two();
        BucketQueue {
            inv_delta: 1.0 / delta,
            buckets: vec![Vec::new(); n],
            mask: n - 1,
            cur: 0,
            len: 0,
        }
    }

    /// Empties the queue and restarts at cost 0.
    pub(crate) fn clear(&mut self) {
        if self.len > 0 {
            for b in &mut self.buckets {
                b.clear();
            }
        }
        self.cur = 0;
        self.len = 0;
    }

    /// Inserts a state; `cost` must be at least the cost of the last popped entry, and exceed it by
    /// no more than the `max_step` given at construction.
    pub(crate) fn push(&mut self, cost: f32, state: u32) {
        let idx = ((cost * self.inv_delta) as usize).max(self.cur);
        self.buckets[idx & self.mask].push((cost, state));
        self.len += 1;
    }

    /// Removes an entry of the lowest non-empty bucket.
    pub(crate) fn pop(&mut self) -> Option<(f32, u32)> {
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(e) = self.buckets[self.cur & self.mask].pop() {
                self.len -= 1;
                return Some(e);
            }
            self.cur += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn pops_bucket_by_bucket_under_monotone_pushes() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut q = BucketQueue::new(0.5, 10.0);
        let mut last = 0.0f32;
        let mut popped = 0;
        for i in 0..2000u32 {
            q.push(last + rng.random_range(0.0..10.0), i);
            if i % 3 == 0 {
                let (c, _) = q.pop().unwrap();
                // Within one bucket the order is free, never below the previous bucket.
                assert!(c >= last - 0.5, "{c} after {last}");
                last = last.max(c);
                popped += 1;
            }
        }
        while let Some((c, _)) = q.pop() {
            assert!(c >= last - 0.5);
            last = last.max(c);
            popped += 1;
        }
        assert_eq!(popped, 2000);
    }
}
