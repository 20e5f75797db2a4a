//! A one-entry cache for plans: the value computed for the last key seen.

use std::sync::{Arc, Mutex};

/// Holds the value computed for the most recent key, shared by the clones of a plan and
/// safe to use from many threads. For per-mask precomputations (noise levels that depend on
/// the noise map alone): a campaign reconstructs many realisations with the same mask, so the
/// plan computes them once. The computation must be a deterministic function of the key, so
/// that a hit returns exactly what a recomputation would; two threads missing at once both
/// compute (the same value) and the last one stores it.
#[derive(Debug)]
pub struct LastCache<K, V> {
    slot: Arc<Mutex<Slot<K, V>>>,
}

/// The last key with its value, if any.
type Slot<K, V> = Option<(K, Arc<V>)>;

impl<K, V> Default for LastCache<K, V> {
    fn default() -> Self {
        LastCache {
            slot: Arc::default(),
        }
    }
}

impl<K, V> Clone for LastCache<K, V> {
    /// Clones share the cache.
    fn clone(&self) -> Self {
        LastCache {
            slot: Arc::clone(&self.slot),
        }
    }
}

impl<K: PartialEq + Clone, V> LastCache<K, V> {
    /// The cached value if `key` equals the last key, otherwise `compute()` (stored with a
    /// copy of `key` when it succeeds; an error leaves the cache as it was).
    pub fn get_or_try_compute<E>(
        &self,
        key: &K,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<Arc<V>, E> {
        let lock = || self.slot.lock().unwrap_or_else(|e| e.into_inner());
        let hit = lock()
            .as_ref()
            .filter(|(k, _)| k == key)
            .map(|(_, v)| Arc::clone(v));
        if let Some(v) = hit {
            return Ok(v);
        }
        let v = Arc::new(compute()?);
        *lock() = Some((key.clone(), Arc::clone(&v)));
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_the_last_key_only_and_clones_share_it() {
        let c = LastCache::<Vec<u8>, u32>::default();
        let mut calls = 0;
        let mut get = |c: &LastCache<Vec<u8>, u32>, k: &[u8]| {
            *c.get_or_try_compute(&k.to_vec(), || {
                calls += 1;
                Ok::<_, ()>(k.iter().map(|&b| b as u32).sum())
            })
            .unwrap()
        };
        assert_eq!(get(&c, &[1, 2]), 3);
        assert_eq!(get(&c.clone(), &[1, 2]), 3);
        assert_eq!(get(&c, &[4]), 4);
        assert_eq!(get(&c, &[1, 2]), 3);
        assert_eq!(calls, 3);
        // A failed computation stores nothing.
        assert!(c.get_or_try_compute(&vec![9], || Err("bad")).is_err());
        assert_eq!(
            *c.get_or_try_compute(&vec![1, 2], || Err("unused")).unwrap(),
            3
        );
    }
}
