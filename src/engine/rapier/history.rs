//! The shear histories of the previous pair lists, filed by disk index so that a rebuilt list
//! finds each surviving pair's history (a compressed row table: no allocation once grown).

/// Rows keyed by disk index: row k is `items[start[k]..start[k + 1]]`.
#[derive(Debug, Default)]
pub(super) struct History {
    start: Vec<u32>,
    /// (partner, zeta).
    items: Vec<(u32, f64)>,
}

impl History {
    /// Files the entries `f` yields (key, partner, zeta) for keys below `n`.
    pub(super) fn build<T>(
        &mut self,
        n: usize,
        pairs: &[T],
        f: impl Fn(&T) -> Option<(u32, u32, f64)>,
    ) {
        self.start.clear();
        self.start.resize(n + 2, 0);
        let mut total = 0;
        for p in pairs {
            if let Some((k, _, _)) = f(p) {
                self.start[k as usize + 2] += 1;
                total += 1;
            }
        }
        for k in 2..n + 2 {
            self.start[k] += self.start[k - 1];
        }
        self.items.clear();
        self.items.resize(total, (0, 0.0));
        for p in pairs {
            if let Some((k, partner, zeta)) = f(p) {
                let at = &mut self.start[k as usize + 1];
                self.items[*at as usize] = (partner, zeta);
                *at += 1;
            }
        }
    }

    #[inline(always)]
    pub(super) fn get(&self, key: u32, partner: u32) -> f64 {
        let k = key as usize;
        if k + 1 >= self.start.len() {
            return 0.0;
        }
        self.items[self.start[k] as usize..self.start[k + 1] as usize]
            .iter()
            .find(|(p, _)| *p == partner)
            .map_or(0.0, |(_, z)| *z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::forces::DiskPair;

    #[test]
    fn history_rows_find_their_entries() {
        let pair = |i, j, zeta| DiskPair { i, j, zeta };
        let pairs = [pair(3, 1, 0.5), pair(0, 2, 0.0), pair(1, 4, -0.25)];
        let mut h = History::default();
        h.build(5, &pairs, |p| {
            (p.zeta != 0.0).then(|| (p.i.min(p.j), p.i.max(p.j), p.zeta))
        });
        assert_eq!(h.get(1, 3), 0.5);
        assert_eq!(h.get(1, 4), -0.25);
        assert_eq!(h.get(0, 2), 0.0);
        assert_eq!(h.get(4, 1), 0.0);
        assert_eq!(h.get(9, 1), 0.0);
    }
}
