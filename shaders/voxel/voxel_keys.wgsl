// stylos-splat: voxel key of every point: round(p / voxel_size) per axis (f32 division, round half to
// even, as torch), each axis offset by 2^20 into 21 bits and packed so that integer order of the 63-bit
// value (hi:lo) is lexicographic order of (kx, ky, kz).
struct Params { n: u32, voxel_size: f32, _p0: u32, _p1: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> positions: array<f32>;
@group(0) @binding(2) var<storage, read_write> key_lo: array<u32>;
@group(0) @binding(3) var<storage, read_write> key_hi: array<u32>;
// status[0]: points with a non-finite coordinate; status[1]: keys outside ±2^20.
@group(0) @binding(4) var<storage, read_write> status: array<atomic<u32>>;

const OFFSET: f32 = 1048576.0; // 2^20

fn is_finite(v: f32) -> bool {
    // By the exponent bits: compilers may assume comparisons never see NaN (GL does).
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}

// round(fl(pos / size)) with round half to even, exactly as IEEE division followed by torch.round.
// Drivers may implement division to 2.5 ulp and need not fuse fma, so near a half-integer the
// quotient's rounding is decided with exact integer arithmetic instead.
struct Dec { m: u32, e: i32 }

// x = m · 2^e for finite x >= 0.
fn dec(x: f32) -> Dec {
    let bits = bitcast<u32>(x);
    let ex = (bits >> 23u) & 0xffu;
    let frac = bits & 0x7fffffu;
    if (ex == 0u) {
        return Dec(frac, -149);
    }
    return Dec(frac | 0x800000u, i32(ex) - 150);
}

// The full 64-bit product of two u32, as (lo, hi).
fn mul64(x: u32, y: u32) -> vec2u {
    let x0 = x & 0xffffu;
    let x1 = x >> 16u;
    let y0 = y & 0xffffu;
    let y1 = y >> 16u;
    let p00 = x0 * y0;
    let p01 = x0 * y1;
    let p10 = x1 * y0;
    let mid = p01 + (p00 >> 16u) + (p10 & 0xffffu);
    return vec2u((mid << 16u) | (p00 & 0xffffu), x1 * y1 + (mid >> 16u) + (p10 >> 16u));
}

fn shl64(x: u32, d: u32) -> vec2u {
    if (d == 0u) {
        return vec2u(x, 0u);
    }
    if (d < 32u) {
        return vec2u(x << d, x >> (32u - d));
    }
    return vec2u(0u, x << (d - 32u));
}

fn cmp64(a: vec2u, b: vec2u) -> i32 {
    if (a.y != b.y) {
        return select(-1, 1, a.y > b.y);
    }
    if (a.x != b.x) {
        return select(-1, 1, a.x > b.x);
    }
    return 0;
}

// Sign of a − (mt · 2^et) · b, for a close to that product (which has at least 48 bits).
fn cmp_scaled(a: Dec, mt: u32, et: i32, b: Dec) -> i32 {
    let d = a.e - (et + b.e);
    if (d < 0) {
        return -1;
    }
    if (d > 40) {
        return 1;
    }
    return cmp64(shl64(a.m, u32(d)), mul64(mt, b.m));
}

fn key_axis(pos: f32, size: f32) -> f32 {
    let q = abs(pos / size);
    let k0 = floor(q);
    let h = k0 + 0.5;
    // Far from a half-integer, a few ulps of division error cannot change the rounding.
    if (abs(q - h) > 8e-7 * q) {
        return sign(pos) * round(q);
    }
    let a = dec(abs(pos));
    let b = dec(size);
    let hd = dec(h);
    // The midpoints between h and its neighbours, in units of 2^(e_h − 2).
    let below = 4u * hd.m - select(2u, 1u, hd.m == 0x800000u);
    let above = 4u * hd.m + 2u;
    let et = hd.e - 2;
    // A quotient exactly on a midpoint goes to the neighbour with the even mantissa.
    let h_even = (hd.m & 1u) == 0u;
    let c_below = cmp_scaled(a, below, et, b);
    let c_above = cmp_scaled(a, above, et, b);
    var k = k0 + 1.0;
    if (c_below < 0 || (c_below == 0 && !h_even)) {
        k = k0;
    } else if (c_above > 0 || (c_above == 0 && !h_even)) {
        k = k0 + 1.0;
    } else if (k0 % 2.0 == 0.0) {
        // The quotient is h itself: round half to even.
        k = k0;
    }
    return sign(pos) * k;
}

@compute @workgroup_size(256)
fn voxel_keys(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let i = (wg.x + wg.y * nwg.x) * 256u + li;
    if (i < p.n) {
        key_point(i);
    }
}

fn key_point(i: u32) {
    let pos = vec3f(positions[3u * i], positions[3u * i + 1u], positions[3u * i + 2u]);
    var k = vec3f(0.0);
    if (!(is_finite(pos.x) && is_finite(pos.y) && is_finite(pos.z))) {
        atomicAdd(&status[0], 1u);
    } else {
        let s = p.voxel_size;
        k = vec3f(key_axis(pos.x, s), key_axis(pos.y, s), key_axis(pos.z, s)) + OFFSET;
        if (any(k < vec3f(0.0)) || any(k >= vec3f(2.0 * OFFSET))) {
            atomicAdd(&status[1], 1u);
            k = vec3f(0.0);
        }
    }
    let u = vec3u(k);
    // bits 42..62: x, 21..41: y, 0..20: z.
    key_lo[i] = u.z | (u.y << 21u);
    key_hi[i] = (u.y >> 11u) | (u.x << 10u);
}
