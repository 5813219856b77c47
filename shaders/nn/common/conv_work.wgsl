// stylos-nn: how the padded-input conv kernels split their work among workgroups.
//
// Each invocation takes one item (a few output pixels) of one block of output channels of one image.
// Neighbouring workgroups share a tile of items and differ in channel block, so the input tile stays in
// cache. When an image has fewer items than a workgroup has invocations, one workgroup takes several
// channel blocks instead of leaving lanes idle.
struct ConvWork {
    n: u32,
    blk: u32,
    item: u32,
    // False for lanes past the end: they compute on clamped indices and store nothing.
    valid: bool,
}

fn conv_work(wid: u32, li: u32, wg_size: u32, items: u32, nblk: u32, n_img: u32) -> ConvWork {
    let span = min(items, wg_size);
    let bpw = wg_size / span;
    let groups = (nblk + bpw - 1u) / bpw;
    let tiles = (items + wg_size - 1u) / wg_size;
    let bg = wid % groups;
    let t = wid / groups;
    let tile = t % tiles;
    let n = t / tiles;
    let bl = li / span;
    let item = tile * wg_size + li % span;
    let blk = bg * bpw + bl;
    var w: ConvWork;
    w.valid = n < n_img && bl < bpw && blk < nblk && item < items;
    w.n = min(n, n_img - 1u);
    w.blk = min(blk, nblk - 1u);
    w.item = min(item, items - 1u);
    return w;
}
