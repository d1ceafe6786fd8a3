// The `influence` kernel: G = H[:, region panels] B for many regions at once, one invocation
// per (row of H, control point of some region). B is given by columns (each control point's
// panels and values), so an invocation reads only the entries of its column and consecutive
// invocations read consecutive rows of the column-major H. src/backend/cpu/influence.rs is
// the CPU twin.

struct Params {
    // Rows of H (and of every G).
    rows: u32,
    // Control points of all regions of the dispatch together.
    columns: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Column-major, `rows` per column.
@group(0) @binding(1) var<storage, read> h: array<f32>;
// Entries of control point j: column_start[j] .. column_start[j + 1].
@group(0) @binding(2) var<storage, read> column_start: array<u32>;
@group(0) @binding(3) var<storage, read> entry_panel: array<u32>;
@group(0) @binding(4) var<storage, read> entry_value: array<f32>;
// Column j of the batch's G is g[j * rows .. (j + 1) * rows].
@group(0) @binding(5) var<storage, read_write> g: array<f32>;

@compute @workgroup_size(64)
fn influence(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(workgroup_id) workgroup: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let row = id.x;
    let column = workgroup.y + workgroup.z * groups.y;
    if (row >= params.rows || column >= params.columns) {
        return;
    }
    var sum = 0.0;
    for (var e = column_start[column]; e < column_start[column + 1u]; e++) {
        sum = fma(h[entry_panel[e] * params.rows + row], entry_value[e], sum);
    }
    g[column * params.rows + row] = sum;
}
