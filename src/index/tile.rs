//! Tiles: word-aligned bit ranges that backends fill independently (and shards group).

use std::ops::Range;

/// A word-aligned range of one map's bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// First word of the tile.
    pub first_word: u64,
    /// Number of words.
    pub words: u64,
}

impl Tile {
    /// The bits this tile covers, clipped to the map's `bit_count`.
    pub fn bits(&self, bit_count: u64) -> Range<u64> {
        let start = self.first_word * 32;
        let end = ((self.first_word + self.words) * 32).min(bit_count);
        start..end.max(start)
    }
}

/// Splits a word range into tiles of at most `tile_words` words.
#[derive(Clone, Debug)]
pub struct TileIter {
    next: u64,
    end: u64,
    tile_words: u64,
}

impl TileIter {
    /// Tiles covering `words`, each at most `tile_words` long.
    pub fn new(words: Range<u64>, tile_words: u64) -> Self {
        TileIter { next: words.start, end: words.end, tile_words: tile_words.max(1) }
    }
}

impl Iterator for TileIter {
    type Item = Tile;

    fn next(&mut self) -> Option<Tile> {
        if self.next >= self.end {
            return None;
        }
        let words = self.tile_words.min(self.end - self.next);
        let t = Tile { first_word: self.next, words };
        self.next += words;
        Some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_exactly_once() {
        let tiles: Vec<Tile> = TileIter::new(3..20, 5).collect();
        assert_eq!(tiles.len(), 4);
        assert_eq!(tiles[0], Tile { first_word: 3, words: 5 });
        assert_eq!(tiles[3], Tile { first_word: 18, words: 2 });
        assert_eq!(tiles[3].bits(18 * 32 + 7), 576..583);
    }
}
