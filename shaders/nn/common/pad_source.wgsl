// stylos-nn: where a padded position reads from, shared by the padding kernels (conv2d_pad.wgsl,
// conv2d_pad_transform.wgsl).

// Source index along one axis, or -1 for a zero. Reflection as PyTorch's ReflectionPad2d (edge not
// repeated); the op checks that every pad is smaller than the axis.
fn source(i: i32, n: i32, reflect: bool) -> i32 {
    if (i >= 0 && i < n) {
        return i;
    }
    if (!reflect) {
        return -1;
    }
    if (i < 0) {
        return -i;
    }
    return 2 * n - 2 - i;
}
