// Tuples in colex order, read from the binomial table, and the compatibility matrix. Both the
// planar and the solid kernels declare `prm` (a `Params` that starts with the `Tile` below),
// `binom` and `compat`, which these use.

// A sub-tile's place in its map: the head of both kernels' `Params` (src/backend/gpu/slot.rs).
struct Tile {
    n: u32,
    k: u32,
    words: u32,           // words in this tile
    load: u32,            // UNLOADED: b = 0; WITNESSED: adhesion, no w_ext; TARGETED: otherwise
    start: vec2<u32>,     // M: first bit of the tile; D: rank of R at the first bit
    rho0: u32,            // D: removed finger at the first bit
    stride: u32,          // words per row of the compatibility matrix
    bits_left: vec2<u32>, // bits of the map from the tile's first bit to its end
    exact: u32,           // D: 1 for the exact adhesion model, 0 for eq7
    dispatch_x: u32,      // workgroups per row of the dispatch grid
}

fn c(i: u32, j: u32) -> vec2<u32> {
    return binom[i * (MAX_K + 1u) + j];
}

fn compatible(i: u32, j: u32) -> bool {
    return ((compat[i * prm.tile.stride + j / 32u] >> (j % 32u)) & 1u) == 1u;
}

// The ascending k-tuple of colex rank r (into t[0..k)).
var<private> t: array<u32, MAX_K>;
fn unrank(r_in: vec2<u32>, k: u32) {
    var r = r_in;
    var hi = prm.tile.n;
    for (var j = k; j >= 1u; j--) {
        var lo = j - 1u;
        var up = hi;
        while (up - lo > 1u) {
            let mid = (lo + up) / 2u;
            if (u64_le(c(mid, j), r)) { lo = mid; } else { up = mid; }
        }
        t[j - 1u] = lo;
        r = u64_sub(r, c(lo, j));
        hi = lo;
    }
}

fn next_colex(k: u32) {
    for (var j = 0u; j < k; j++) {
        let limit = select(prm.tile.n, t[j + 1u], j + 1u < k);
        if (t[j] + 1u < limit) {
            t[j] += 1u;
            for (var l = 0u; l < j; l++) { t[l] = l; }
            return;
        }
    }
}

fn thread_word(gid: vec3<u32>) -> u32 {
    return gid.y * prm.tile.dispatch_x * WORKGROUP + gid.x;
}

