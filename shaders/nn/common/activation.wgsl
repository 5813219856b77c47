// stylos-nn: pointwise activations, included by the ops that fuse them. Codes match `Activation`.

// erf by Abramowitz & Stegun 7.1.26 (|error| <= 1.5e-7 in exact arithmetic); WGSL has no erf.
fn erf_approx(x: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.3275911 * abs(x));
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    return sign(x) * (1.0 - poly * exp(-x * x));
}

fn activate(x: f32, op: u32) -> f32 {
    switch op {
        case 1u: { return max(x, 0.0); }
        case 2u: { return clamp(x, 0.0, 6.0); }
        case 3u: { return 0.5 * x * (1.0 + erf_approx(x * 0.70710678118654752)); }
        case 4u: { return x / (1.0 + exp(-x)); }
        case 5u: { return 1.0 / (1.0 + exp(-x)); }
        case 6u: {
            if (x > 20.0) { return x; }
            // log1p(e^x) without losing small values: for x < -15, e^x is already log1p(e^x) to f32.
            if (x < -15.0) { return exp(x); }
            return log(1.0 + exp(x));
        }
        case 7u: { return exp(x); }
        default: { return x; }
    }
}
