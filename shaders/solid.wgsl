// Solid kernels (SPEC §5): one thread decides one bit of a tile of M_k or D_k, and a workgroup
// gathers its threads' bits into words, with words of "unsure" flags that the CPU decides with
// the reference's rules. One bit per thread bounds a thread's loop iterations by two searches,
// which keeps them under llvmpipe's cap on loop iterations per invocation (about 65,000 over
// all loops); every loop that a certificate rests on also counts its own iterations, so a loop
// that a driver cuts short can only make a bit unsure, never decide it. A tuple is only ever decided
// "no" here, by a direction that separates it with a margin that f32 rounding cannot undo
// (docs/BACKENDS.md, "Solids"), or "yes" by the adhesion witness; all else is unsure. The
// search is `separate` of src/backend/separate.rs, its CPU twin. Shared pieces: the generated
// constants (src/backend/shared.rs), shared/u64.wgsl and shared/colex.wgsl.

struct Params {
    tile: Tile,       // shared/colex.wgsl
    edges: u32,       // edge wrenches per contact
    pull_off: f32,
    wext_norm: f32,   // |w_ext| in wrench coordinates, as the reference's zero test scales it
    pad: f32,
    wext_f: vec4<f32>, // w_ext: force
    wext_t: vec4<f32>, // w_ext: torque / L
}

// A wrench (force, torque / L).
struct W6 {
    f: vec3<f32>,
    t: vec3<f32>,
}

@group(0) @binding(0) var<uniform> prm: Params;
@group(0) @binding(1) var<storage, read> edges: array<f32>;       // contact i, edge e: 6 values at (i * edges + e) * 6
@group(0) @binding(2) var<storage, read> pushes: array<vec4<f32>>; // contact i: (G n force, |G n|), (G n torque, 0)
@group(0) @binding(3) var<storage, read> compat: array<u32>;
@group(0) @binding(4) var<storage, read> binom: array<vec2<u32>>;  // C(i, j) at i * (MAX_K + 1) + j
@group(0) @binding(5) var<storage, read_write> out_bits: array<u32>;
@group(0) @binding(6) var<storage, read_write> out_unsure: array<u32>;

fn dot6(a: W6, b: W6) -> f32 {
    return dot(a.f, b.f) + dot(a.t, b.t);
}

// −b̂ of a cone test.
var<private> goal: W6;

// Point j of the search over the tuple in t: an edge wrench for j < gens, else −b̂.
fn point(j: u32, gens: u32) -> W6 {
    if (j >= gens) { return goal; }
    let at = (t[j / prm.edges] * prm.edges + j % prm.edges) * 6u;
    return W6(vec3<f32>(edges[at], edges[at + 1u], edges[at + 2u]), vec3<f32>(edges[at + 3u], edges[at + 4u], edges[at + 5u]));
}

// Whether some y = −x/|x| has p·y ≤ −SEARCH_MARGIN for the first `count` points (the `gens`
// edge wrenches, then −b̂ if count > gens) and −b̂·y ≤ −(SEARCH_MARGIN + extra): Gilbert's walk
// to the nearest point x of their hull, as in the twin, then one pass that checks every point
// against the direction found.
fn separate(count: u32, gens: u32, extra: f32) -> bool {
    var x = point(0u, gens);
    var found = false;
    for (var it = 0u; it < SEARCH_ITERATIONS; it++) {
        let xx = dot6(x, x);
        if (!(xx > 1e-12)) { return false; }
        var sx = dot6(point(0u, gens), x);
        var s = 0u;
        for (var j = 1u; j < count; j++) {
            let v = dot6(point(j, gens), x);
            if (v < sx) { sx = v; s = j; }
        }
        if (sx >= SEARCH_MARGIN * sqrt(xx)) { found = true; break; }
        let p = point(s, gens);
        let d = W6(x.f - p.f, x.t - p.t);
        let gap = xx - sx;
        let dd = dot6(d, d);
        if (!(dd > 0.0 && gap > 0.0)) { return false; }
        let step = min(gap / dd, 1.0);
        x = W6(x.f - step * d.f, x.t - step * d.t);
    }
    if (!found) { return false; }
    let len = sqrt(dot6(x, x));
    var checked = 0u;
    for (var j = 0u; j < count; j++) {
        var need = SEARCH_MARGIN * len;
        if (j >= gens) { need = (SEARCH_MARGIN + extra) * len; }
        if (!(dot6(point(j, gens), x) >= need)) { return false; }
        checked += 1u;
    }
    return checked == count;
}

// −b̂ for the target b = f_po Σ G_i n_i − w_ext over the first `count` contacts of t, plus
// contact `also` when it is < n, into `goal`; returns the bound on |b̂ − b̂_f64| that the
// search must add to its margin, or −1 when |b| is within GPU_ZERO_TARGET of its scale (the
// reference's zero test cannot be repeated in f32). b in f32 is off by at most
// (terms + 3)·u·scale with at most 5 terms, b̂ by twice that over |b| plus its own rounding.
fn load_target(count: u32, also: u32) -> f32 {
    var sf = vec3<f32>(0.0);
    var st = vec3<f32>(0.0);
    var mag = 0.0;
    let terms = count + select(0u, 1u, also < prm.tile.n);
    var added = 0u;
    for (var i = 0u; i < terms; i++) {
        var c = also;
        if (i < count) { c = t[i]; }
        let a = pushes[2u * c];
        sf += a.xyz;
        mag += a.w;
        st += pushes[2u * c + 1u].xyz;
        added += 1u;
    }
    if (added != terms) { return -1.0; }
    let b = W6(sf * prm.pull_off - prm.wext_f.xyz, st * prm.pull_off - prm.wext_t.xyz);
    let scale = prm.wext_norm + prm.pull_off * mag;
    let nb = sqrt(dot6(b, b));
    if (!(scale > 0.0) || nb <= GPU_ZERO_TARGET * scale) { return -1.0; }
    goal = W6(-b.f / nb, -b.t / nb);
    return 16.0 * F32_UNIT * scale / nb + 16.0 * F32_UNIT;
}

// The M_k test of the feasible tuple in t[0..count): 0 no, 1 yes, 2 unsure.
fn equilibrium_of(count: u32) -> u32 {
    let gens = count * prm.edges;
    if (prm.tile.load == WITNESSED) { return 1u; }
    if (prm.tile.load == UNLOADED) { return select(2u, 0u, separate(gens, gens, 0.0)); }
    let extra = load_target(count, prm.tile.n);
    if (extra < 0.0) { return 2u; }
    return select(2u, 0u, separate(gens + 1u, gens, extra));
}

// Every pair of t[0..count) compatible, without a loop (a cut-short loop could pass a pair).
fn feasible(count: u32) -> bool {
    var ok = true;
    if (count >= 2u) { ok = ok && compatible(t[0], t[1]); }
    if (count >= 3u) { ok = ok && compatible(t[0], t[2]) && compatible(t[1], t[2]); }
    if (count >= 4u) { ok = ok && compatible(t[0], t[3]) && compatible(t[1], t[3]) && compatible(t[2], t[3]); }
    return ok;
}

// Bits and unsure flags of the workgroup's two words.
var<workgroup> acc: array<atomic<u32>, 4>;

// Gather each thread's `bit` and `unsure` into the workgroup's words and write them out.
fn gather(local: u32, global_bit: u32, member: bool, unsure: bool) {
    let slot = local / 32u;
    if (member) { atomicOr(&acc[slot], 1u << (local % 32u)); }
    if (unsure) { atomicOr(&acc[2u + slot], 1u << (local % 32u)); }
    workgroupBarrier();
    let w = global_bit / 32u;
    if (local % 32u == 0u && w < prm.tile.words) {
        out_bits[w] = atomicLoad(&acc[slot]);
        out_unsure[w] = atomicLoad(&acc[2u + slot]);
    }
}

fn clear_acc(local: u32) {
    if (local < 4u) { atomicStore(&acc[local], 0u); }
    workgroupBarrier();
}

@compute @workgroup_size(WORKGROUP)
fn equilibrium(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    clear_acc(local);
    let b = thread_word(gid); // thread_word counts threads: here, this thread's bit in the tile
    var member = false;
    var unsure = false;
    if (b < prm.tile.words * 32u && !u64_le(prm.tile.bits_left, vec2<u32>(b, 0u))) {
        let k = prm.tile.k;
        unrank(u64_add32(prm.tile.start, b), k);
        if (feasible(k)) {
            let r = equilibrium_of(k);
            member = r == 1u;
            unsure = r == 2u;
        }
    }
    gather(local, b, member, unsure);
}

@compute @workgroup_size(WORKGROUP)
fn regrasp(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    clear_acc(local);
    let b = thread_word(gid); // thread_word counts threads: here, this thread's bit in the tile
    var unsure = false;
    if (b < prm.tile.words * 32u && !u64_le(prm.tile.bits_left, vec2<u32>(b, 0u))) {
        let kr = prm.tile.k - 1u;
        let off = prm.tile.rho0 + b;
        unrank(u64_add32(prm.tile.start, off / prm.tile.n), kr);
        let rho = off % prm.tile.n;
        var ok = feasible(kr) && compatible(t[0], rho);
        if (kr >= 2u) { ok = ok && compatible(t[1], rho); }
        if (kr >= 3u) { ok = ok && compatible(t[2], rho); }
        // R's own test: 0 no, 1 yes, 2 unsure.
        var row = 0u;
        if (ok) { row = equilibrium_of(kr); }
        if (row != 0u) {
            // The pull-off test (b_D = 0 without load: R ∈ M_{k−1} decides, and is not "yes" here).
            var separated = false;
            if (prm.tile.load != UNLOADED) {
                let extra = load_target(select(0u, kr, prm.tile.exact == 1u), rho);
                separated = extra >= 0.0 && separate(kr * prm.edges + 1u, kr * prm.edges, extra);
            }
            unsure = !separated;
        }
    }
    gather(local, b, false, unsure);
}
