// stylos-splat: projects Gaussians for the tile rasterizer, following gsplat's classic forward model:
// EWA with the Jacobian at the frustum-clamped mean, +0.3 on the 2D covariance diagonal, near/far
// culling of the mean, opacity-aware screen extent, tile rectangles and SH colour along the view ray.
struct Camera {
    // Rows of the world-to-camera transform [R | t] (OpenCV axes: x right, y down, z forward).
    r0: vec4f,
    r1: vec4f,
    r2: vec4f,
    // Camera centre in world space (−Rᵀt).
    center: vec4f,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    width: u32,
    height: u32,
    near: f32,
    far: f32,
    n: u32,
    sh_degree: u32,
    // 1: covariances given as [xx, xy, xz, yy, yz, zz]; 0: scales and rotations.
    covariance_input: u32,
    // 1: quaternions stored x, y, z, w; 0: w, x, y, z.
    quat_xyzw: u32,
    tiles_x: u32,
    tiles_y: u32,
    _p0: u32,
    _p1: u32,
}
@group(0) @binding(0) var<uniform> cam: Camera;
@group(0) @binding(1) var<storage, read> means: array<f32>;
@group(0) @binding(2) var<storage, read> scales: array<f32>;
@group(0) @binding(3) var<storage, read> rotations: array<vec4f>;
@group(0) @binding(4) var<storage, read> covariances: array<f32>;
@group(0) @binding(5) var<storage, read> opacities: array<f32>;
@group(0) @binding(6) var<storage, read> sh: array<f32>;
@group(0) @binding(7) var<storage, read_write> projected: array<Projected>;
@group(0) @binding(8) var<storage, read_write> tile_counts: array<u32>;
// Depth-sort input: the depth's bits as the key (positive floats order like their bits), the index
// as the value. Culled Gaussians emit no intersections, so where they sort does not matter.
@group(0) @binding(9) var<storage, read_write> depth_keys: array<u32>;
@group(0) @binding(10) var<storage, read_write> depth_ids: array<u32>;

fn covariance3d(g: u32) -> mat3x3f {
    if (cam.covariance_input != 0u) {
        let c = array<f32, 6>(covariances[6u * g], covariances[6u * g + 1u], covariances[6u * g + 2u], covariances[6u * g + 3u], covariances[6u * g + 4u], covariances[6u * g + 5u]);
        return mat3x3f(vec3f(c[0], c[1], c[2]), vec3f(c[1], c[3], c[4]), vec3f(c[2], c[4], c[5]));
    }
    var q = rotations[g];
    if (cam.quat_xyzw != 0u) {
        q = q.wxyz;
    }
    let len = length(q);
    q = select(vec4f(1.0, 0.0, 0.0, 0.0), q / len, len > 0.0);
    let w = q.x;
    let x = q.y;
    let y = q.z;
    let z = q.w;
    // Columns of the rotation matrix.
    let r = mat3x3f(
        vec3f(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)),
        vec3f(2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)),
        vec3f(2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)),
    );
    let s = vec3f(scales[3u * g], scales[3u * g + 1u], scales[3u * g + 2u]);
    let m = mat3x3f(r[0] * s.x, r[1] * s.y, r[2] * s.z);
    return m * transpose(m);
}

const C0: f32 = 0.28209479177387814;
const C1: f32 = 0.4886025119029199;

fn sh_coeff(g: u32, k: u32) -> vec3f {
    let per = (cam.sh_degree + 1u) * (cam.sh_degree + 1u);
    let o = (g * per + k) * 3u;
    return vec3f(sh[o], sh[o + 1u], sh[o + 2u]);
}

// Real spherical harmonics up to degree 3 (the 3DGS reference constants), plus 0.5, clamped at 0.
fn sh_color(g: u32, d: vec3f) -> vec3f {
    var c = C0 * sh_coeff(g, 0u);
    if (cam.sh_degree > 0u) {
        let x = d.x;
        let y = d.y;
        let z = d.z;
        c += C1 * (-y * sh_coeff(g, 1u) + z * sh_coeff(g, 2u) - x * sh_coeff(g, 3u));
        if (cam.sh_degree > 1u) {
            let xx = x * x;
            let yy = y * y;
            let zz = z * z;
            c += 1.0925484305920792 * x * y * sh_coeff(g, 4u);
            c += -1.0925484305920792 * y * z * sh_coeff(g, 5u);
            c += 0.31539156525252005 * (2.0 * zz - xx - yy) * sh_coeff(g, 6u);
            c += -1.0925484305920792 * x * z * sh_coeff(g, 7u);
            c += 0.5462742152960396 * (xx - yy) * sh_coeff(g, 8u);
            if (cam.sh_degree > 2u) {
                c += -0.5900435899266435 * y * (3.0 * xx - yy) * sh_coeff(g, 9u);
                c += 2.890611442640554 * x * y * z * sh_coeff(g, 10u);
                c += -0.4570457994644658 * y * (4.0 * zz - xx - yy) * sh_coeff(g, 11u);
                c += 0.3731763325901154 * z * (2.0 * zz - 3.0 * xx - 3.0 * yy) * sh_coeff(g, 12u);
                c += -0.4570457994644658 * x * (4.0 * zz - xx - yy) * sh_coeff(g, 13u);
                c += 1.445305721320277 * z * (xx - yy) * sh_coeff(g, 14u);
                c += -0.5900435899266435 * x * (xx - 3.0 * yy) * sh_coeff(g, 15u);
            }
        }
    }
    return max(c + 0.5, vec3f(0.0));
}

fn culled(g: u32) {
    projected[g].rect = vec4u(0u);
    tile_counts[g] = 0u;
    depth_keys[g] = 0u;
}

@compute @workgroup_size(256)
fn project(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {
    let g = (wg.x + wg.y * nwg.x) * 256u + li;
    if (g >= cam.n) {
        return;
    }
    depth_ids[g] = g;
    let m = vec3f(means[3u * g], means[3u * g + 1u], means[3u * g + 2u]);
    let p = vec3f(dot(cam.r0.xyz, m) + cam.r0.w, dot(cam.r1.xyz, m) + cam.r1.w, dot(cam.r2.xyz, m) + cam.r2.w);
    let opacity = opacities[g];
    // Only the mean's depth is tested. Non-finite inputs are culled by their exponent bits, since
    // compilers may assume comparisons never see NaN.
    let bits = bitcast<vec4u>(vec4f(p, opacity)) & vec4u(0x7f800000u);
    let finite = all(bits != vec4u(0x7f800000u));
    if (!finite || !(p.z > cam.near && p.z < cam.far) || !(opacity >= 1.0 / 255.0)) {
        culled(g);
        return;
    }
    let w = f32(cam.width);
    let h = f32(cam.height);
    let lim_x_pos = (w - cam.cx) / cam.fx + 0.3 * w / (2.0 * cam.fx);
    let lim_x_neg = cam.cx / cam.fx + 0.3 * w / (2.0 * cam.fx);
    let lim_y_pos = (h - cam.cy) / cam.fy + 0.3 * h / (2.0 * cam.fy);
    let lim_y_neg = cam.cy / cam.fy + 0.3 * h / (2.0 * cam.fy);
    let rz = 1.0 / p.z;
    let tx = p.z * clamp(p.x * rz, -lim_x_neg, lim_x_pos);
    let ty = p.z * clamp(p.y * rz, -lim_y_neg, lim_y_pos);
    // J is 2×3; WGSL matrices are column-major: three columns of two rows.
    let j = mat3x2f(vec2f(cam.fx * rz, 0.0), vec2f(0.0, cam.fy * rz), vec2f(-cam.fx * tx * rz * rz, -cam.fy * ty * rz * rz));
    let rot = transpose(mat3x3f(cam.r0.xyz, cam.r1.xyz, cam.r2.xyz));
    let t = j * rot;
    let cov = t * covariance3d(g) * transpose(t);
    let a = cov[0][0] + 0.3;
    let b = cov[1][0];
    let c = cov[1][1] + 0.3;
    let det = a * c - b * b;
    if (!(det > 0.0)) {
        culled(g);
        return;
    }
    let xy = vec2f(cam.fx * p.x * rz + cam.cx, cam.fy * p.y * rz + cam.cy);
    let extent = min(3.33, sqrt(2.0 * log(255.0 * opacity)));
    let radius = vec2f(ceil(extent * sqrt(a)), ceil(extent * sqrt(c)));
    if (xy.x + radius.x <= 0.0 || xy.x - radius.x >= w || xy.y + radius.y <= 0.0 || xy.y - radius.y >= h) {
        culled(g);
        return;
    }
    // Tile rectangle as gsplat computes it: floor and ceil of the extent in tile units, clamped.
    let tiles = vec2i(i32(cam.tiles_x), i32(cam.tiles_y));
    let lo = clamp(vec2i(floor((xy - radius) / 16.0)), vec2i(0), tiles);
    let hi = clamp(vec2i(ceil((xy + radius) / 16.0)), vec2i(0), tiles);
    let count = u32(max(hi.x - lo.x, 0) * max(hi.y - lo.y, 0));
    if (count == 0u) {
        culled(g);
        return;
    }
    let dir = normalize(m - cam.center.xyz);
    var out: Projected;
    out.xy = xy;
    out.depth = p.z;
    out.opacity = opacity;
    // w: ln(255·opacity), the σ beyond which α < 1/255, so rasterizers can skip exp there.
    out.conic = vec4f(c / det, -b / det, a / det, log(255.0 * opacity));
    out.color = vec4f(sh_color(g, dir), 0.0);
    out.rect = vec4u(vec2u(lo), vec2u(hi));
    projected[g] = out;
    tile_counts[g] = count;
    depth_keys[g] = bitcast<u32>(p.z);
}

//!include splat/common.part.wgsl
