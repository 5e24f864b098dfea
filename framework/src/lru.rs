//! A small least-recently-used map: the bound on the plan and pipeline
//! caches, so a program that keeps making new shapes does not grow without
//! limit.

use std::collections::HashMap;
use std::hash::Hash;

/// At most `limit` entries; inserting past it evicts the entry used least
/// recently. Lookups and inserts are O(1) but eviction scans (O(n)), which
/// is fine for the hundreds of entries these caches hold.
#[derive(Debug)]
pub(crate) struct Lru<K, V> {
    map: HashMap<K, (V, u64)>,
    limit: usize,
    tick: u64,
    evictions: u64,
}

impl<K: Hash + Eq + Clone, V> Lru<K, V> {
    pub fn new(limit: usize) -> Self {
        Lru {
            map: HashMap::new(),
            limit: limit.max(1),
            tick: 0,
            evictions: 0,
        }
    }

    pub fn get(&mut self, key: &K) -> Option<&V> {
        self.tick += 1;
        let tick = self.tick;
        self.map.get_mut(key).map(|(v, t)| {
            *t = tick;
            &*v
        })
    }

    /// Inserts, evicting the least recently used entries beyond the limit;
    /// returns what was evicted.
    pub fn insert(&mut self, key: K, value: V) -> Vec<V> {
        self.tick += 1;
        self.map.insert(key, (value, self.tick));
        self.shrink()
    }

    pub fn set_limit(&mut self, limit: usize) -> Vec<V> {
        self.limit = limit.max(1);
        self.shrink()
    }

    fn shrink(&mut self) -> Vec<V> {
        let mut evicted = Vec::new();
        while self.map.len() > self.limit {
            let oldest = self
                .map
                .iter()
                .min_by_key(|(_, (_, t))| *t)
                .map(|(k, _)| k.clone());
            let Some(k) = oldest else { break };
            if let Some((v, _)) = self.map.remove(&k) {
                evicted.push(v);
                self.evictions += 1;
            }
        }
        evicted
    }

    pub fn clear(&mut self) {
        self.map.clear();
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn limit(&self) -> usize {
        self.limit
    }

    pub fn evictions(&self) -> u64 {
        self.evictions
    }
}

#[cfg(test)]
mod tests {
    use super::Lru;

    #[test]
    fn the_least_recently_used_goes_first() {
        let mut lru = Lru::new(2);
        lru.insert(1, "a");
        lru.insert(2, "b");
        assert_eq!(lru.get(&1), Some(&"a")); // 2 is now the oldest
        assert_eq!(lru.insert(3, "c"), vec!["b"]);
        assert_eq!(lru.get(&2), None);
        assert_eq!((lru.len(), lru.evictions()), (2, 1));
        assert_eq!(lru.set_limit(1), vec!["a"]);
        assert_eq!(lru.get(&3), Some(&"c"));
    }
}
