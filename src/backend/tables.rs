//! Certificate tables: which signed determinants prove membership or non-membership, for m
//! unit generators in wrench space (m = 2k ≤ 8). Built once per m; the lane kernel walks them.
//!
//! Notation: D(a, b, c) = det[g_a g_b g_c] (the triple table), B(a, b) = D(g_a, g_b, b̂).
//!
//! - Hull (b = 0), member: a tetrahedron {a,b,c,d} whose barycentric numerators
//!   D(b,c,d), −D(a,c,d), D(a,b,d), −D(a,b,c) share a sign: the origin lies inside it.
//! - Hull, non-member: a pair {p,q}, not nearly opposite, with every other generator strictly on
//!   one side of the plane through 0, g_p, g_q: the cone of all generators is pointed.
//! - Cone (b ≠ 0), member: a triple {p,q,r} whose Cramer numerators D(p,q,r), B(q,r), −B(p,r),
//!   B(p,q) share a sign: b̂ lies inside cone(g_p, g_q, g_r).
//! - Cone, non-member: a pair {p,q} with every other generator strictly on one side of their
//!   plane and b̂ strictly on the other: that plane separates b̂ from the cone.

// Index loops over lanes and generator indices are the idiom the vectoriser and the paper's
// notation both want here.
#![allow(clippy::needless_range_loop)]

/// One signed entry of a certificate: value index (into the triple table, or after it the
/// B table) and a sign.
type Entry = (u16, f32);

/// A certificate: every `pos` value must share one sign and every `neg` value the other,
/// all at least the band away from zero.
pub(crate) struct Cert {
    pub(crate) pos: Vec<u16>,
    pub(crate) neg: Vec<u16>,
}

impl Cert {
    fn new(entries: &[Entry]) -> Cert {
        let pick = |positive: bool| entries.iter().filter(|e| (e.1 > 0.0) == positive).map(|e| e.0).collect();
        Cert { pos: pick(true), neg: pick(false) }
    }
}

/// All certificates for m generators.
pub(crate) struct Tables {
    /// Number of triples C(m, 3): the B table starts at this index.
    pub(crate) triples: Vec<[u8; 3]>,
    /// Pairs (p < q), in the order of the B table and the pair-dot table.
    pub(crate) pairs: Vec<[u8; 2]>,
    /// Hull membership certificates (tetrahedra).
    pub(crate) hull_member: Vec<Cert>,
    /// Hull non-membership: (pair index for the not-opposite check, certificate).
    pub(crate) hull_outside: Vec<(usize, Cert)>,
    /// Cone membership certificates (triples).
    pub(crate) cone_member: Vec<Cert>,
    /// Cone non-membership certificates (separating pairs).
    pub(crate) cone_outside: Vec<Cert>,
}

impl Tables {
    pub(crate) fn new(m: usize) -> Tables {
        let mut triples = Vec::new();
        let mut tri = [[[0u16; 8]; 8]; 8];
        for a in 0..m {
            for b in a + 1..m {
                for c in b + 1..m {
                    tri[a][b][c] = triples.len() as u16;
                    triples.push([a as u8, b as u8, c as u8]);
                }
            }
        }
        let nt = triples.len() as u16;
        let mut pairs = Vec::new();
        let mut pair = [[0u16; 8]; 8];
        for a in 0..m {
            for b in a + 1..m {
                pair[a][b] = pairs.len() as u16;
                pairs.push([a as u8, b as u8]);
            }
        }
        let t = |a: usize, b: usize, c: usize| tri[a][b][c];
        let bp = |a: usize, b: usize| nt + pair[a][b];
        // D(p, q, x) for p < q as a signed entry of the sorted-triple table.
        let side = |p: usize, q: usize, x: usize| -> Entry {
            if x > q {
                (t(p, q, x), 1.0)
            } else if x > p {
                (t(p, x, q), -1.0)
            } else {
                (t(x, p, q), 1.0)
            }
        };
        let mut hull_member = Vec::new();
        for a in 0..m {
            for b in a + 1..m {
                for c in b + 1..m {
                    for d in c + 1..m {
                        let e = [(t(b, c, d), 1.0), (t(a, c, d), -1.0), (t(a, b, d), 1.0), (t(a, b, c), -1.0)];
                        hull_member.push(Cert::new(&e));
                    }
                }
            }
        }
        let mut hull_outside = Vec::new();
        let mut cone_outside = Vec::new();
        for (pi, &[p, q]) in pairs.iter().enumerate() {
            let (p, q) = (p as usize, q as usize);
            let others: Vec<Entry> = (0..m).filter(|&x| x != p && x != q).map(|x| side(p, q, x)).collect();
            // With no other generators (m = 2, one contact) the certificate is the not-opposite
            // check alone: the segment between two unit vectors with g_p·g_q > OPPOSITE passes
            // at least √((1 + OPPOSITE)/2) ≈ 0.007 from the origin.
            hull_outside.push((pi, Cert::new(&others)));
            let mut with_b = others;
            with_b.push((bp(p, q), -1.0));
            cone_outside.push(Cert::new(&with_b));
        }
        let cone_member = triples
            .iter()
            .map(|&[p, q, r]| {
                let (p, q, r) = (p as usize, q as usize, r as usize);
                Cert::new(&[(t(p, q, r), 1.0), (bp(q, r), 1.0), (bp(p, r), -1.0), (bp(p, q), 1.0)])
            })
            .collect();
        Tables { triples, pairs, hull_member, hull_outside, cone_member, cone_outside }
    }
}
