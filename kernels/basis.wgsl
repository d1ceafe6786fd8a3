// The `basis` kernel: the B-spline downwash basis of many regions on one lifting surface (paper
// Eq. 10), one invocation per (region, surface panel). src/movables/basis.rs defines it and
// src/backend/cpu/basis.rs is the CPU twin: a panel partly inside the region is weighted by its
// covered fraction and evaluated at the collocation point of the covered part. The knot vectors
// come from the host (the one definition of the clamped uniform vector); this kernel evaluates
// the Cox-de Boor recursion (Piegl & Tiller, algorithm A2.2) on them in f32.

// The movables layer's highest degree (src/movables/knots.rs, MAX_DEGREE), so that every
// basis it accepts runs here.
const MAX_DEGREE: u32 = 7u;
const MAX_ORDER: u32 = 8u; // MAX_DEGREE + 1

struct Params {
    regions: u32,
    panels: u32,
    degree_u: u32,
    degree_v: u32,
}

struct Region {
    y1: f32,
    y2: f32,
    c_mov: f32,
    // Offsets of the chordwise (u) and spanwise (v) knot vectors in `knots`.
    knots_u: u32,
    knots_v: u32,
    n_ctrl_u: u32,
    n_ctrl_v: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Per surface panel: (eta0, eta1) of its strip, (c0, c1) chord fractions.
@group(0) @binding(1) var<storage, read> panels: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> regions: array<Region>;
@group(0) @binding(3) var<storage, read> knots: array<f32>;
// Per (region, panel): (first u index, first v index, covered ? 1 : 0, 0).
@group(0) @binding(4) var<storage, read_write> first_index: array<vec4<u32>>;
// Per (region, panel): (degree_u + 1) (degree_v + 1) values, u fastest.
@group(0) @binding(5) var<storage, read_write> values: array<f32>;

struct Local {
    first: u32,
    value: array<f32, MAX_ORDER>,
}

// The non-zero basis functions of degree `p` at `u` on the knot vector at `offset` with
// `n` basis functions, and the index of the first.
fn local_basis(offset: u32, n: u32, p: u32, u: f32) -> Local {
    var span = p;
    if (u >= knots[offset + n]) {
        span = n - 1u;
    } else if (u > knots[offset + p]) {
        for (var s = p; s < n; s++) {
            if (knots[offset + s] <= u) {
                span = s;
            }
        }
    }
    var out: Local;
    var left: array<f32, MAX_ORDER>;
    var right: array<f32, MAX_ORDER>;
    out.value[0] = 1.0;
    for (var j = 1u; j <= p; j++) {
        left[j] = u - knots[offset + span + 1u - j];
        right[j] = knots[offset + span + j] - u;
        var saved = 0.0;
        for (var r = 0u; r < j; r++) {
            let denominator = right[r + 1u] + left[j - r];
            var temp = 0.0;
            if (denominator != 0.0) {
                temp = out.value[r] / denominator;
            }
            out.value[r] = saved + right[r + 1u] * temp;
            saved = left[j - r] * temp;
        }
        out.value[j] = saved;
    }
    out.first = span - p;
    return out;
}

@compute @workgroup_size(64)
fn basis(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let index = id.x + id.y * groups.x * 64u;
    if (index >= params.regions * params.panels) {
        return;
    }
    let region = regions[index / params.panels];
    let panel = panels[index % params.panels];
    let hinge = 1.0 - region.c_mov;
    let e0 = max(panel.x, region.y1);
    let e1 = min(panel.y, region.y2);
    let p = params.degree_u;
    let q = params.degree_v;
    let order = (p + 1u) * (q + 1u);
    if (e1 <= e0 || panel.w <= hinge) {
        first_index[index] = vec4<u32>(0u, 0u, 0u, 0u);
        return;
    }
    let span_fraction = (e1 - e0) / (panel.y - panel.x);
    let v = (0.5 * (e0 + e1) - region.y1) / (region.y2 - region.y1);
    let f0 = max(panel.z, hinge);
    let coverage = span_fraction * (panel.w - f0) / (panel.w - panel.z);
    let u = ((f0 + 0.75 * (panel.w - f0)) - hinge) / region.c_mov;
    let bu = local_basis(region.knots_u, region.n_ctrl_u, p, u);
    let bv = local_basis(region.knots_v, region.n_ctrl_v, q, v);
    first_index[index] = vec4<u32>(bu.first, bv.first, 1u, 0u);
    for (var b = 0u; b <= q; b++) {
        for (var a = 0u; a <= p; a++) {
            values[index * order + a + (p + 1u) * b] = coverage * bu.value[a] * bv.value[b];
        }
    }
}
