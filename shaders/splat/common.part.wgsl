// stylos-splat: what projection hands to the rasterizer, one record per Gaussian.
struct Projected {
    // Pixel position of the mean, view-space depth, opacity.
    xy: vec2f,
    depth: f32,
    opacity: f32,
    // Inverse 2D covariance [[a, b], [b, c]] as (a, b, c), and w = ln(255·opacity).
    conic: vec4f,
    color: vec4f,
    // Tiles covered: [min.x, min.y, max.x, max.y), empty when culled.
    rect: vec4u,
}
