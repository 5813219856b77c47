// stylos-nn: (i / d, i % d) for i < 2^24 (exact in f32) and d > 0 by one f32 division and a correction: CPU drivers
// run integer division one lane at a time (x86 has no vector integer divide), f32 division on all
// lanes at once. The f32 quotient is exact or one off either way after truncation; the remainder's
// sign and size say which.
fn divmod(i: u32, d: u32) -> vec2u {
    let q = i32(f32(i) / f32(d));
    let r = i32(i) - q * i32(d);
    let low = r < 0;
    let high = r >= i32(d);
    let qq = q - select(0, 1, low) + select(0, 1, high);
    let rr = r + select(0, i32(d), low) - select(0, i32(d), high);
    return vec2u(u32(qq), u32(rr));
}
