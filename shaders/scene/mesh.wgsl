// stylos-scene: renders triangle meshes as content views from an OpenCV-convention camera (x right,
// y down, z forward): the base colour (factor × vertex colour × texture) with a fixed soft light from
// above-left of the camera on the flat face normal, and the linear depth (camera-space z) in a second
// target. Alpha-masked materials discard fragments under their cutoff.
struct View {
    // World to camera, rows of [R | t].
    r0: vec4f,
    r1: vec4f,
    r2: vec4f,
    // fx, fy, cx, cy in pixels.
    k: vec4f,
    // width, height, near, far.
    size: vec4f,
}
struct Material {
    base_color: vec4f,
    // x: alpha cutoff (< 0: opaque), y: 1 when a texture is bound.
    flags: vec4f,
}
@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_texture: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3f,
    @location(1) uv: vec2f,
    @location(2) color: vec4f,
}
struct VertexOut {
    @builtin(position) clip: vec4f,
    @location(0) camera_pos: vec3f,
    @location(1) uv: vec2f,
    @location(2) color: vec4f,
}

@vertex
fn vs(v: VertexIn) -> VertexOut {
    let p = vec4f(v.position, 1.0);
    let c = vec3f(dot(view.r0, p), dot(view.r1, p), dot(view.r2, p));
    let near = view.size.z;
    let far = view.size.w;
    // Pixel u = fx·x/z + cx → NDC 2u/W − 1; pixel v grows downwards, NDC y upwards.
    let u = view.k.x * c.x + view.k.z * c.z;
    let w = view.k.y * c.y + view.k.w * c.z;
    var out: VertexOut;
    out.clip = vec4f(
        2.0 * u / view.size.x - c.z,
        c.z - 2.0 * w / view.size.y,
        far * (c.z - near) / (far - near),
        c.z,
    );
    out.camera_pos = c;
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

struct FragmentOut {
    @location(0) color: vec4f,
    @location(1) depth: f32,
}

@fragment
fn fs(f: VertexOut) -> FragmentOut {
    // Flat normal from screen-space derivatives (taken first, in uniform control flow); lit from both
    // sides.
    let n = normalize(cross(dpdx(f.camera_pos), dpdy(f.camera_pos)));
    var base = material.base_color * f.color;
    if (material.flags.y > 0.5) {
        base *= textureSample(base_texture, base_sampler, f.uv);
    }
    if (material.flags.x >= 0.0 && base.a < material.flags.x) {
        discard;
    }
    let light = normalize(vec3f(-0.4, -0.6, -0.7));
    let shade = 0.6 + 0.4 * abs(dot(n, light));
    var out: FragmentOut;
    out.color = vec4f(base.rgb * shade, 1.0);
    out.depth = f.camera_pos.z;
    return out;
}
