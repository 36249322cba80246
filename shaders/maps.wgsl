// Map kernels: one thread fills one u32 word (32 consecutive bits) of a tile of M_k or D_k, and
// a second word of "unsure" flags that the CPU resolves with the reference. Shared pieces:
// the generated constants (src/backend/shared.rs), shared/u64.wgsl, shared/colex.wgsl,
// shared/certify.wgsl (prepended when the module is built).

struct Params {
    tile: Tile,       // shared/colex.wgsl
    pull_off: f32,
    band: f32,
    pad0: f32,
    pad1: f32,
    wext: vec4<f32>,  // (F_x, F_y, T_z / L, |w_ext|)
}

struct Contact {
    ep: vec4<f32>,   // unit edge wrench G e+ (w unused)
    em: vec4<f32>,   // unit edge wrench G e-
    push: vec4<f32>, // G n (xyz) and |G n| (w)
}

@group(0) @binding(0) var<uniform> prm: Params;
@group(0) @binding(1) var<storage, read> contacts: array<Contact>;
@group(0) @binding(2) var<storage, read> compat: array<u32>;
@group(0) @binding(3) var<storage, read> binom: array<vec2<u32>>; // C(i, j) at i * 5 + j
@group(0) @binding(4) var<storage, read> certs: array<u32>;
@group(0) @binding(5) var<storage, read_write> out_bits: array<u32>;
@group(0) @binding(6) var<storage, read_write> out_unsure: array<u32>;

fn load_gens(count: u32) {
    for (var i = 0u; i < count; i++) {
        let ct = contacts[t[i]];
        gens[2u * i] = ct.ep.xyz;
        gens[2u * i + 1u] = ct.em.xyz;
    }
}

// The f32 target b = -w_ext + f_po * sum and the band for values that involve b̂: b carries
// rounding from every term, so the band grows as |b| shrinks against its scale. Returns
// (b̂, scale factor for B values) or a zero scale factor when b is too close to zero to tell.
fn balance_target(sum: vec3<f32>, mag: f32) -> vec4<f32> {
    let b = -prm.wext.xyz + sum * prm.pull_off;
    let scale = prm.wext.w + prm.pull_off * mag;
    let nb = length(b);
    if (scale == 0.0 || nb <= GPU_ZERO_TARGET * scale) {
        return vec4<f32>(0.0);
    }
    let err = 24.0 * F32_UNIT * scale / nb + 16.0 * F32_UNIT;
    return vec4<f32>(b / nb, prm.band / (prm.band + err));
}

// Decide the tuple in t[0..count) (generators already loaded) against its own target.
// 0 no, 1 yes, 2 unsure.
fn equilibrium_of(count: u32) -> u32 {
    if (prm.tile.load == UNLOADED) {
        return certify(2u * count, false, vec3<f32>(0.0), 1.0, prm.band);
    }
    if (prm.tile.load == WITNESSED) {
        return 1u; // the adhesion witness: every feasible tuple holds
    }
    var sum = vec3<f32>(0.0);
    var mag = 0.0;
    for (var i = 0u; i < count; i++) {
        sum += contacts[t[i]].push.xyz;
        mag += contacts[t[i]].push.w;
    }
    let tg = balance_target(sum, mag);
    if (tg.w == 0.0) { return 2u; }
    return certify(2u * count, true, tg.xyz, tg.w, prm.band);
}

@compute @workgroup_size(WORKGROUP)
fn equilibrium(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = thread_word(gid);
    if (w >= prm.tile.words) { return; }
    let k = prm.tile.k;
    unrank(u64_add32(prm.tile.start, w * 32u), k);
    var bits = 0u;
    var unsure = 0u;
    for (var l = 0u; l < 32u; l++) {
        if (u64_le(prm.tile.bits_left, vec2<u32>(w * 32u + l, 0u))) { break; }
        var feasible = true;
        for (var a = 0u; a < k; a++) {
            for (var b = a + 1u; b < k; b++) {
                feasible = feasible && compatible(t[a], t[b]);
            }
        }
        if (feasible && prm.tile.load == WITNESSED) {
            bits |= 1u << l; // the adhesion witness: no generators needed
        } else if (feasible) {
            load_gens(k);
            let r = equilibrium_of(k);
            if (r == 1u) { bits |= 1u << l; }
            if (r == 2u) { unsure |= 1u << l; }
        }
        next_colex(k);
    }
    out_bits[w] = bits;
    out_unsure[w] = unsure;
}

@compute @workgroup_size(WORKGROUP)
fn regrasp(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = thread_word(gid);
    if (w >= prm.tile.words) { return; }
    let kr = prm.tile.k - 1u;
    let off = prm.tile.rho0 + w * 32u;
    unrank(u64_add32(prm.tile.start, off / prm.tile.n), kr);
    var rho = off % prm.tile.n;
    var bits = 0u;
    var unsure = 0u;
    var row = 3u; // R's own test, redone when R changes: 0 no, 1 yes, 2 unsure, 3 not yet
    for (var l = 0u; l < 32u; l++) {
        if (u64_le(prm.tile.bits_left, vec2<u32>(w * 32u + l, 0u))) { break; }
        if (row == 3u) {
            var ok = true;
            for (var a = 0u; a < kr; a++) {
                for (var b = a + 1u; b < kr; b++) { ok = ok && compatible(t[a], t[b]); }
            }
            row = 0u;
            if (ok) {
                load_gens(kr);
                row = equilibrium_of(kr);
            }
        }
        var feasible = row != 0u;
        for (var a = 0u; a < kr; a++) { feasible = feasible && compatible(t[a], rho); }
        if (feasible) {
            if (prm.tile.load == UNLOADED) {
                if (row == 1u) { bits |= 1u << l; } else { unsure |= 1u << l; }
            } else {
                var sum = contacts[rho].push.xyz;
                var mag = contacts[rho].push.w;
                if (prm.tile.exact == 1u) {
                    for (var i = 0u; i < kr; i++) {
                        sum += contacts[t[i]].push.xyz;
                        mag += contacts[t[i]].push.w;
                    }
                }
                let tg = balance_target(sum, mag);
                var r = 2u;
                if (tg.w != 0.0) {
                    load_gens(kr);
                    r = certify(2u * kr, true, tg.xyz, tg.w, prm.band);
                }
                if (r == 1u && row == 1u) { bits |= 1u << l; }
                if (r == 2u || (row == 2u && r == 1u)) { unsure |= 1u << l; }
            }
        }
        rho += 1u;
        if (rho == prm.tile.n) {
            rho = 0u;
            next_colex(kr);
            row = 3u;
        }
    }
    out_bits[w] = bits;
    out_unsure[w] = unsure;
}
