//! Tiles: filling a map in odd-sized pieces at odd offsets gives the same words.

use crate::common::{all_maps, random_params, random_part};
use gaitmap::backend::{Backend, Reference};
use gaitmap::index::MapId;
use gaitmap::model::Problem;

#[test]
fn tiled_fill_equals_whole_fill() {
    let mut rng = fastrand::Rng::with_seed(3);
    let contacts = random_part(&mut rng, 37, 4.0);
    let mut params = random_params(&mut rng, true, false);
    params.radius = 4.0;
    let problem = Problem::new(&contacts, params);
    let whole = all_maps(&problem, 3);
    let filler = Reference.prepare((&problem).into()).unwrap();
    for id in MapId::all_for(3) {
        let total = id.word_count(37).unwrap();
        for tile in [1u64, 3, 7, 64] {
            let mut joined = Vec::new();
            let mut first = 0;
            while first < total {
                let mut buf = vec![0u32; tile.min(total - first) as usize];
                filler.fill(id, first, &mut buf).unwrap();
                joined.extend(buf);
                first += tile;
            }
            assert_eq!(joined, whole[&id], "{id} tile {tile}");
        }
        // Bits past the end of the map stay zero.
        let bits = id.bit_count(37).unwrap();
        if bits % 32 != 0 {
            assert_eq!(whole[&id].last().unwrap() >> (bits % 32), 0, "{id}");
        }
    }
}
