// Certificates of docs/BACKENDS.md, the same tables as the CPU backend (src/backend/tables.rs):
// triple determinants D(a,b,c) for a<b<c in lexicographic order, then B(a,b) = D(g_a, g_b, b̂)
// for a<b; a certificate holds when its positive entries are all > band and its negative ones
// all < -band, or the reverse. Results: 0 non-member, 1 member, 2 unsure (the CPU decides).

// MAX_GENS, MAX_PAIRS, MAX_VALUES, CERT_WORDS and OPPOSITE come from the generated prelude
// (src/backend/shared.rs).

var<private> gens: array<vec3<f32>, MAX_GENS>;
var<private> vals: array<f32, MAX_VALUES>;
var<private> dots: array<f32, MAX_PAIRS>;

// Fill vals (triples, and B values scaled by bscale when cone) and dots for gens[0..m).
fn fill_values(m: u32, cone: bool, bhat: vec3<f32>, bscale: f32) {
    var t = 0u;
    for (var a = 0u; a < m; a++) {
        for (var b = a + 1u; b < m; b++) {
            let ab = cross(gens[a], gens[b]);
            for (var c = b + 1u; c < m; c++) {
                vals[t] = dot(ab, gens[c]);
                t++;
            }
        }
    }
    var p = 0u;
    for (var a = 0u; a < m; a++) {
        for (var b = a + 1u; b < m; b++) {
            if (cone) {
                vals[t + p] = dot(cross(gens[a], gens[b]), bhat) * bscale;
            } else {
                dots[p] = dot(gens[a], gens[b]);
            }
            p++;
        }
    }
}

// Whether certificate `c` (at word offset `at` of `certs`) holds.
fn holds(at: u32, band: f32) -> bool {
    let len = certs[at];
    var pos_lo = 3.0e38;
    var pos_hi = -3.0e38;
    var neg_lo = 3.0e38;
    var neg_hi = -3.0e38;
    for (var i = 0u; i < len; i++) {
        let e = certs[at + 2u + i];
        let v = vals[e & 0x7fffu];
        if ((e & 0x8000u) == 0u) {
            pos_lo = min(pos_lo, v);
            pos_hi = max(pos_hi, v);
        } else {
            neg_lo = min(neg_lo, v);
            neg_hi = max(neg_hi, v);
        }
    }
    return (pos_lo > band && neg_hi < -band) || (pos_hi < -band && neg_lo > band);
}

// Decide the generators in `gens` against target b̂ (cone) or the origin (hull).
// certs layout: [hull_member_at, hull_member_n, hull_out_at, hull_out_n, cone_member_at,
// cone_member_n, cone_out_at, cone_out_n, ...certificates of CERT_WORDS words: len, pair, entries].
fn certify(m: u32, cone: bool, bhat: vec3<f32>, bscale: f32, band: f32) -> u32 {
    fill_values(m, cone, bhat, bscale);
    let base = select(0u, 4u, cone);
    var outside = false;
    let out_at = certs[base + 2u];
    for (var i = 0u; i < certs[base + 3u]; i++) {
        let at = out_at + i * CERT_WORDS;
        if (holds(at, band) && (cone || dots[certs[at + 1u]] > OPPOSITE)) {
            outside = true;
            break;
        }
    }
    var inside = false;
    let in_at = certs[base];
    for (var i = 0u; i < certs[base + 1u]; i++) {
        if (holds(in_at + i * CERT_WORDS, band)) {
            inside = true;
            break;
        }
    }
    if (inside == outside) {
        return 2u;
    }
    return select(0u, 1u, inside);
}
