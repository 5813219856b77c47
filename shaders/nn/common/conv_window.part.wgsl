// stylos-nn: the padded input window of the fused texture conv kernels (tools/gen_conv_texture.py), read
// straight from a feature-map texture (texel (x4, y, plane) = columns 4·x4 .. 4·x4 + 3 of row y,
// unpadded, as the texture kernels write it) with no padding pass: the pending transform
// act((x − m)·a + b) of each input plane (instance norm, scale, shift) applied to every fetched texel,
// reflect or zero padding by selects (lavapipe runs both sides of every branch), nearest ×2
// upsampling by the fetch coordinates. Windows start on a texel of the padded row; padded column
// 4·tx + j is column 4·tx + j − pad of the (upsampled) input.
struct Source {
    // Height and width after any upsampling, texels per row of the texture, reflect (1) or zeros.
    h: i32, w: i32, w4: i32, reflect: u32,
    // Top and left pads.
    pt: i32, pl: i32, _p0: u32, _p1: u32,
}
@group(0) @binding(5) var<uniform> src: Source;
// (m, a, b, _) per input plane.
@group(0) @binding(6) var<uniform> tf: array<vec4f, 1024>;
// The input's activation and log2 of its upsampling, as pipeline constants.
override ACT_IN: u32 = 0u;
override UP: u32 = 0u;
// Set for inputs that are not upsampled and whose rows are a whole number of texels, at least two:
// the right edge is then a texel boundary, and its padding is fixed on the one texel past it
// instead of by per-column compares and selects on every texel of every window.
override ALIGNED: bool = false;

// The texture row of padded row yp (clamped), and 0 in y where it is a zero-padding row.
fn src_row(yp: i32) -> vec2i {
    let u = yp - src.pt;
    let outside = u < 0 || u >= src.h;
    let rf = src.reflect != 0u;
    var r = select(u, -u, rf && u < 0);
    r = select(r, 2 * src.h - 2 - r, rf && r >= src.h);
    return vec2i(clamp(r, 0, src.h - 1) >> UP, select(1, 0, outside && !rf));
}

// Texel x4 of a row (clamped to the row), transformed; zeros on a zero-padding row.
fn src_texel(x4: i32, row: vec2i, plane: i32, f: vec4f) -> vec4f {
    let v = fma(textureLoad(xt, vec3i(clamp(x4, 0, src.w4 - 1), row.x, plane)) - vec4f(f.x), vec4f(f.y), vec4f(f.z));
    let y = vec4f(activate(v.x, ACT_IN), activate(v.y, ACT_IN), activate(v.z, ACT_IN), activate(v.w, ACT_IN));
    return select(vec4f(0.0), y, row.y != 0);
}

// Pad 1, right edge, ALIGNED (otherwise `s` as it is): source texel s at texel index x4 (prev the one
// before it) past the row's end holds column w in x, which is column w − 2 (reflect) or zero. Its
// other columns feed no output.
fn fix_edge1(s: vec4f, prev: vec4f, x4: i32) -> vec4f {
    var r = s;
    r.x = select(s.x, select(0.0, prev.z, src.reflect != 0u), ALIGNED && 4 * x4 >= src.w);
    return r;
}

// Pad 1, right edge: the window texel v (columns col0 .. col0 + 3, prev the texel before it) with
// column w replaced by column w − 2 (reflect) or zero. Columns past w feed no output.
fn edge1(v: vec4f, prev: vec4f, col0: i32) -> vec4f {
    let at = vec4i(col0) + vec4i(0, 1, 2, 3) == vec4i(src.w);
    let mirrored = select(vec4f(0.0), vec4f(prev.z, prev.w, v.x, v.y), src.reflect != 0u);
    return select(v, mirrored, at);
}

// Pad 1, left edge: column −1 of the first texel a (at col0) is column 1 (reflect) or zero.
fn left1(a: vec4f, col0: i32) -> vec4f {
    var r = a;
    r.x = select(a.x, select(0.0, a.z, src.reflect != 0u), col0 == -1);
    return r;
}

struct Window12 { a: vec4f, b: vec4f, c: vec4f }

// The 3×3 kernel's window: padded columns 4·tx .. 4·tx + 11 of padded row yp (pad 1). With UP = 1,
// tx is even, so the window's source columns start on a texel.
fn window12(tx: i32, yp: i32, plane: i32) -> Window12 {
    let f = tf[plane];
    let row = src_row(yp);
    var w: Window12;
    let col0 = 4 * tx - 1;
    if (UP == 0u) {
        let s0 = src_texel(tx - 1, row, plane, f);
        let s1 = fix_edge1(src_texel(tx, row, plane, f), s0, tx);
        let s2 = fix_edge1(src_texel(tx + 1, row, plane, f), s1, tx + 1);
        let s3 = fix_edge1(src_texel(tx + 2, row, plane, f), s2, tx + 2);
        w.a = vec4f(s0.w, s1.xyz);
        w.b = vec4f(s1.w, s2.xyz);
        w.c = vec4f(s2.w, s3.xyz);
    } else {
        let t = tx / 2;
        let s0 = src_texel(t - 1, row, plane, f);
        let s1 = src_texel(t, row, plane, f);
        let s2 = src_texel(t + 1, row, plane, f);
        w.a = vec4f(s0.w, s1.x, s1.x, s1.y);
        w.b = vec4f(s1.y, s1.z, s1.z, s1.w);
        w.c = vec4f(s1.w, s2.x, s2.x, s2.y);
    }
    // Aligned rows had their right edge fixed on the source texels.
    if (!ALIGNED) {
        w.c = edge1(w.c, w.b, col0 + 8);
        w.b = edge1(w.b, w.a, col0 + 4);
        w.a = edge1(w.a, vec4f(0.0), col0);
    }
    w.a = left1(w.a, col0);
    return w;
}

struct WindowUp2 { a: vec4f, b: vec4f, c: vec4f, d: vec4f }

// The upsampling entries' window (taps folded, see conv3x3_up2_*): row r of the low-resolution map
// (the texture itself; src.h and src.w are the upsampled sizes), columns l[k] = 4·t + k for k = −1 .. 4,
// laid out for output columns 8·t .. 8·t + 7 of parities 0, 1, 0, 1: a = (l−1, l0, l0, l1) and
// b = (l0, l1, l1, l2) for the first output texel, c = (l1, l2, l2, l3) and d = (l2, l3, l3, l4) for the
// second. Outside the map, reflect padding of the upsampled map reads the nearest low-resolution
// row or column (row −1 is row 0), zero padding reads zeros. Column w/2, the only one past the row's
// end that feeds a stored output, is fixed wherever it falls in the window.
fn window_up2(t: i32, r: i32, plane: i32) -> WindowUp2 {
    let f = tf[plane];
    let hl = src.h >> 1u;
    let wl = src.w >> 1u;
    let rf = src.reflect != 0u;
    let row = vec2i(clamp(r, 0, hl - 1), select(1, 0, (r < 0 || r >= hl) && !rf));
    let s0 = src_texel(t - 1, row, plane, f);
    let s1 = src_texel(t, row, plane, f);
    let s2 = src_texel(t + 1, row, plane, f);
    let c0 = 4 * t;
    let lm = select(s0.w, select(0.0, s1.x, rf), c0 == 0);
    // l1 .. l4, with column wl replaced by column wl − 1 (its left neighbour) or zero.
    let past = vec4i(c0 + 1) + vec4i(0, 1, 2, 3) == vec4i(wl);
    let l = select(vec4f(s1.yzw, s2.x), select(vec4f(0.0), s1, rf), past);
    var w: WindowUp2;
    w.a = vec4f(lm, s1.x, s1.x, l.x);
    w.b = vec4f(s1.x, l.x, l.x, l.y);
    w.c = vec4f(l.x, l.y, l.y, l.z);
    w.d = vec4f(l.y, l.z, l.z, l.w);
    return w;
}

struct WindowUp2Wide { a: vec4f, b: vec4f, c: vec4f, d: vec4f, e: vec4f, f: vec4f, g: vec4f, h: vec4f }

// window_up2 for two low-resolution texels, t and t + 1 (columns l[k] = 4·t + k for k = −1 .. 8), laid
// out for output columns 8·t .. 8·t + 15: a .. d as window_up2's, e .. h the same for texel t + 1.
fn window_up2_wide(t: i32, r: i32, plane: i32) -> WindowUp2Wide {
    let f = tf[plane];
    let hl = src.h >> 1u;
    let wl = src.w >> 1u;
    let rf = src.reflect != 0u;
    let row = vec2i(clamp(r, 0, hl - 1), select(1, 0, (r < 0 || r >= hl) && !rf));
    let s0 = src_texel(t - 1, row, plane, f);
    let s1 = src_texel(t, row, plane, f);
    let s2 = src_texel(t + 1, row, plane, f);
    let s3 = src_texel(t + 2, row, plane, f);
    let c0 = 4 * t;
    let lm = select(s0.w, select(0.0, s1.x, rf), c0 == 0);
    // l1 .. l4 and l5 .. l8, with column wl replaced by column wl − 1 or zero.
    let lo = select(vec4f(s1.yzw, s2.x), select(vec4f(0.0), s1, rf), vec4i(c0 + 1) + vec4i(0, 1, 2, 3) == vec4i(wl));
    let hi = select(vec4f(s2.yzw, s3.x), select(vec4f(0.0), s2, rf), vec4i(c0 + 5) + vec4i(0, 1, 2, 3) == vec4i(wl));
    let l4 = lo.w;
    var w: WindowUp2Wide;
    w.a = vec4f(lm, s1.x, s1.x, lo.x);
    w.b = vec4f(s1.x, lo.x, lo.x, lo.y);
    w.c = vec4f(lo.x, lo.y, lo.y, lo.z);
    w.d = vec4f(lo.y, lo.z, lo.z, l4);
    w.e = vec4f(lo.z, l4, l4, hi.x);
    w.f = vec4f(l4, hi.x, hi.x, hi.y);
    w.g = vec4f(hi.x, hi.y, hi.y, hi.z);
    w.h = vec4f(hi.y, hi.z, hi.z, hi.w);
    return w;
}

struct Window20 { a: vec4f, b: vec4f, c: vec4f, d: vec4f, e: vec4f }

// The stride-2 kernel's window: padded columns 4·tx .. 4·tx + 19 of padded row yp (pad 1).
fn window20(tx: i32, yp: i32, plane: i32) -> Window20 {
    let f = tf[plane];
    let row = src_row(yp);
    let s0 = src_texel(tx - 1, row, plane, f);
    let s1 = fix_edge1(src_texel(tx, row, plane, f), s0, tx);
    let s2 = fix_edge1(src_texel(tx + 1, row, plane, f), s1, tx + 1);
    let s3 = fix_edge1(src_texel(tx + 2, row, plane, f), s2, tx + 2);
    let s4 = fix_edge1(src_texel(tx + 3, row, plane, f), s3, tx + 3);
    let s5 = fix_edge1(src_texel(tx + 4, row, plane, f), s4, tx + 4);
    let col0 = 4 * tx - 1;
    var w: Window20;
    w.a = vec4f(s0.w, s1.xyz);
    w.b = vec4f(s1.w, s2.xyz);
    w.c = vec4f(s2.w, s3.xyz);
    w.d = vec4f(s3.w, s4.xyz);
    w.e = vec4f(s4.w, s5.xyz);
    // Aligned rows had their right edge fixed on the source texels.
    if (!ALIGNED) {
        w.e = edge1(w.e, w.d, col0 + 16);
        w.d = edge1(w.d, w.c, col0 + 12);
        w.c = edge1(w.c, w.b, col0 + 8);
        w.b = edge1(w.b, w.a, col0 + 4);
        w.a = edge1(w.a, vec4f(0.0), col0);
    }
    w.a = left1(w.a, col0);
    return w;
}

// Pad 4 (the 9×9 kernels), right edge: texel v at columns col0 .. col0 + 3 (p1, p2 the two texels
// before it) with columns w .. w + 3 replaced by w − 2 .. w − 5 (reflect) or zeros.
fn edge4(v: vec4f, p1: vec4f, p2: vec4f, col0: i32) -> vec4f {
    if (ALIGNED) {
        // The texel past the end is columns w .. w + 3; those after it feed no output.
        let fixed = select(vec4f(0.0), vec4f(p1.z, p1.y, p1.x, p2.w), src.reflect != 0u);
        return select(v, fixed, col0 >= src.w);
    }
    let cols = vec4i(col0) + vec4i(0, 1, 2, 3);
    // Column w + d reads the value 2·(d + 1) columns to its left.
    var r = select(v, vec4f(p1.z, p1.w, v.x, v.y), cols == vec4i(src.w));
    r = select(r, p1, cols == vec4i(src.w + 1));
    r = select(r, vec4f(p2.z, p2.w, p1.x, p1.y), cols == vec4i(src.w + 2));
    r = select(r, p2, cols == vec4i(src.w + 3));
    return select(select(v, vec4f(0.0), cols >= vec4i(src.w)), r, src.reflect != 0u);
}

// Pad 4, left edge: the first texel t0 of a window at the row's start holds columns −4 .. −1, which
// are columns 4 .. 1 (t1, t2 the next two texels, unfixed) or zeros.
fn left4(t0: vec4f, t1: vec4f, t2: vec4f, col0: i32) -> vec4f {
    let mirrored = select(vec4f(0.0), vec4f(t2.x, t1.w, t1.z, t1.y), src.reflect != 0u);
    return select(t0, mirrored, col0 == -4);
}
