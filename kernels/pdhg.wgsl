// The `pdhg` kernel: a fixed budget of restarted PDHG iterations on preconditioned screening
// problems (src/backend/cpu/pdhg.rs is its CPU twin and says why this method). One workgroup
// screens one problem for up to LANES weightings: they share the matrix K~ = R K C, so every
// product is K~ (or K~') times a block of LANES iterates. Element e of an iterate is row or
// column e / LANES of lane e % LANES; each thread owns the same elements throughout.
//
// The iterates live in the `state` buffer, not in workgroup memory, so a problem may have any
// number of rows and columns: workgroup memory holds only the two reduction arrays (1 KiB,
// far within WebGPU's guaranteed 16 KiB). Every product reads the other iterate after a
// storage barrier; GPUs keep these few kilobytes in their caches.
//
// One dispatch runs one block of iterations [first, last] and keeps the iterates in `state`
// between blocks: Mesa's lavapipe (22.3) stops any loop nest after 65535 trips in total, and
// desktop drivers stop long dispatches; the host sizes the blocks to stay below both, and a
// block always ends on a restart check.

const LANES: u32 = 16u;
const WORKGROUP: u32 = 128u;
const THREADS_PER_LANE: u32 = 8u; // WORKGROUP / LANES
// Score comparisons count the violation ten times and add the dual penalty, twice the dual
// estimate times each interval row's excess (`rank` and `DUAL_PENALTY` in the CPU twin).
const VIOLATION_RANK: f32 = 10.0;
const DUAL_PENALTY: f32 = 2.0;

struct Params {
    problems: u32,
    weightings: u32,
    // Workgroups per problem: ceil(weightings / LANES).
    chunks: u32,
    iterations: u32,
    restart: u32,
    // The block of iterations this dispatch runs (1-based, inclusive).
    first: u32,
    last: u32,
    _pad: u32,
}

struct Problem {
    // Offset of K~ (row-major) in `matrix`.
    matrix: u32,
    // First row in `row_step` / `row_score`, first column in `column_data`.
    row: u32,
    column: u32,
    rows: u32,
    columns: u32,
    // Rows [0, objective_rows) are objective rows, the rest interval rows.
    objective_rows: u32,
    step: f32,
    // Offset of the best points (weightings x columns, unscaled) in `best`.
    best: u32,
    // Offset of the iterates in `state`, for the first block of weightings.
    state: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> problems: array<Problem>;
@group(0) @binding(2) var<storage, read> matrix: array<f32>;
// Per row: (d~, 1 / row scale, lo~ - d~, hi~ - d~); interval rows only use the last two.
@group(0) @binding(3) var<storage, read> row_step: array<vec4<f32>>;
// Per row: (lo, hi, 1 / bound magnitude, kind), kind 0 or 1 the objective group, 2 interval.
@group(0) @binding(4) var<storage, read> row_score: array<vec4<f32>>;
// Per column: (lower~, upper~, column scale, 0).
@group(0) @binding(5) var<storage, read> column_data: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> weights: array<vec2<f32>>;
// Per problem: the best points (weightings x columns, unscaled), then each weighting's dual
// penalty of its best point.
@group(0) @binding(7) var<storage, read_write> best: array<f32>;
// Per workgroup (`StateLayout`): x, x_sum, the probe and the best point, scaled (columns x
// LANES each; the probe holds x_bar during an iteration and the point being ranked at a
// check), y and y_sum (rows x LANES each), each lane's best rank and its penalty, and the
// count of averaged iterates.
@group(0) @binding(8) var<storage, read_write> state: array<f32>;

var<workgroup> objective_partial: array<f32, WORKGROUP>;
var<workgroup> violation_partial: array<f32, WORKGROUP>;
var<workgroup> penalty_partial: array<f32, WORKGROUP>;

// Where this workgroup's iterates live in `state`.
struct StateLayout {
    x: u32,
    x_sum: u32,
    probe: u32,
    best_x: u32,
    y: u32,
    y_sum: u32,
    best_rank: u32,
    best_penalty: u32,
    averaged: u32,
}

fn state_layout(p: Problem, chunk: u32) -> StateLayout {
    let n_x = p.columns * LANES;
    let n_y = p.rows * LANES;
    let base = p.state + chunk * (4u * n_x + 2u * n_y + 2u * LANES + 1u);
    let y = base + 4u * n_x;
    let ranks = y + 2u * n_y;
    return StateLayout(
        base, base + n_x, base + 2u * n_x, base + 3u * n_x, y, y + n_y, ranks, ranks + LANES,
        ranks + 2u * LANES
    );
}

// Elements per thread for `n` rows or columns: every thread runs the same trip counts and
// masks the elements past the end (divergent trip counts around barriers miscompiled on
// lavapipe, Mesa 22.3: some invocations skipped the code after the main loop). A masked
// element reads the last row or column and writes nothing.
fn count(n: u32) -> u32 {
    return (n * LANES + WORKGROUP - 1u) / WORKGROUP;
}

// Row r of K~ times the lane's probe.
fn row_times_probe(p: Problem, at: StateLayout, r: u32, lane: u32) -> f32 {
    var product = 0.0;
    let base = p.matrix + r * p.columns;
    for (var c = 0u; c < p.columns; c++) {
        product = fma(matrix[base + c], state[at.probe + c * LANES + lane], product);
    }
    return product;
}

// Column c of K~ times the lane's y.
fn column_times_y(p: Problem, at: StateLayout, c: u32, lane: u32) -> f32 {
    var product = 0.0;
    for (var r = 0u; r < p.rows; r++) {
        product = fma(matrix[p.matrix + r * p.columns + c], state[at.y + r * LANES + lane], product);
    }
    return product;
}

// The rank (objective + 10 x violation + penalty) and the dual penalty of the probe for this
// thread's lane under the current y, with `weight` that lane's weighting. Every thread of a
// lane returns the same values.
fn rank_of_probe(p: Problem, at: StateLayout, t: u32, weight: vec2<f32>) -> vec2<f32> {
    let lane = t % LANES;
    var objective = 0.0;
    var violation = 0.0;
    var penalty = 0.0;
    for (var k = 0u; k < count(p.rows); k++) {
        let e = t + k * WORKGROUP;
        let valid = e < p.rows * LANES;
        let r = min(e / LANES, p.rows - 1u);
        let product = row_times_probe(p, at, r, lane);
        let step = row_step[p.row + r];
        let score = row_score[p.row + r];
        let output = (product + step.x) * step.y;
        let is_objective = valid && score.w < 1.5;
        let is_interval = valid && score.w > 1.5;
        let group_weight = select(weight.x, weight.y, score.w > 0.5);
        objective += select(0.0, group_weight * abs(output), is_objective);
        let excess = max(max(score.x - output, output - score.y), 0.0);
        violation = max(violation, select(0.0, excess * score.z, is_interval));
        // The dual of a scaled row weighs the scaled excess (the unscaled one over 1 / scale).
        let dual = abs(state[at.y + r * LANES + lane]);
        penalty += select(0.0, dual * excess / step.y, is_interval);
    }
    objective_partial[t] = objective;
    violation_partial[t] = violation;
    penalty_partial[t] = penalty;
    workgroupBarrier();
    var total = 0.0;
    var worst = 0.0;
    var dual_penalty = 0.0;
    for (var j = 0u; j < THREADS_PER_LANE; j++) {
        total += objective_partial[lane + j * LANES];
        worst = max(worst, violation_partial[lane + j * LANES]);
        dual_penalty += penalty_partial[lane + j * LANES];
    }
    workgroupBarrier();
    dual_penalty *= DUAL_PENALTY;
    return vec2<f32>(total + VIOLATION_RANK * worst + dual_penalty, dual_penalty);
}

// Keeps this thread's elements of the probe as its lane's best point: scaled in `state`,
// unscaled in `best`.
fn keep_best(p: Problem, at: StateLayout, t: u32, used: bool, weighting: u32) {
    for (var k = 0u; k < count(p.columns); k++) {
        let e = t + k * WORKGROUP;
        let c = e / LANES;
        if (c < p.columns) {
            state[at.best_x + e] = state[at.probe + e];
        }
        if (used && c < p.columns) {
            best[p.best + weighting * p.columns + c] = state[at.probe + e] * column_data[p.column + c].z;
        }
    }
}

// The probe := the best point (scaled), this thread's elements.
fn set_probe_to_best(p: Problem, at: StateLayout, t: u32) {
    let n_x = p.columns * LANES;
    for (var k = 0u; k < count(p.columns); k++) {
        let e = t + k * WORKGROUP;
        if (e < n_x) {
            state[at.probe + e] = state[at.best_x + e];
        }
    }
    storageBarrier();
}

// The probe := x (`average` false) or x_sum / averaged (true), this thread's elements.
fn set_probe(p: Problem, at: StateLayout, t: u32, average: bool, averaged: f32) {
    let n_x = p.columns * LANES;
    for (var k = 0u; k < count(p.columns); k++) {
        let e = t + k * WORKGROUP;
        if (e < n_x) {
            state[at.probe + e] = select(state[at.x + e], state[at.x_sum + e] / averaged, average);
        }
    }
    storageBarrier();
}

@compute @workgroup_size(128)
fn pdhg(
    @builtin(workgroup_id) workgroup: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) t: u32,
) {
    let group = workgroup.x + workgroup.y * groups.x;
    if (group >= params.problems * params.chunks) {
        return;
    }
    let p = problems[group / params.chunks];
    let at = state_layout(p, group % params.chunks);
    let lane = t % LANES;
    let weighting = (group % params.chunks) * LANES + lane;
    let used = weighting < params.weightings;
    let weight = select(vec2<f32>(0.0, 0.0), weights[min(weighting, params.weightings - 1u)], used);
    let tau = p.step;
    let sigma = p.step;
    let x_count = count(p.columns);
    let y_count = count(p.rows);
    let n_x = p.columns * LANES;
    let n_y = p.rows * LANES;

    var best_rank: f32;
    var best_penalty: f32;
    var averaged: f32;
    if (params.first == 1u) {
        for (var k = 0u; k < x_count; k++) {
            let e = t + k * WORKGROUP;
            if (e < n_x) {
                let bounds = column_data[p.column + e / LANES];
                let start = clamp(0.0, bounds.x, bounds.y);
                state[at.x + e] = start;
                state[at.probe + e] = start;
                state[at.x_sum + e] = 0.0;
            }
        }
        for (var k = 0u; k < y_count; k++) {
            let e = t + k * WORKGROUP;
            if (e < n_y) {
                state[at.y + e] = 0.0;
                state[at.y_sum + e] = 0.0;
            }
        }
        storageBarrier();
        let ranked = rank_of_probe(p, at, t, weight);
        best_rank = ranked.x;
        best_penalty = ranked.y;
        keep_best(p, at, t, used, weighting);
        averaged = 0.0;
    } else {
        best_rank = state[at.best_rank + lane];
        best_penalty = state[at.best_penalty + lane];
        averaged = state[at.averaged];
    }
    storageBarrier();

    for (var iteration = params.first; iteration <= params.last; iteration++) {
        // x+ = clamp(x - tau K~' y), x_bar = 2 x+ - x (into the probe).
        for (var k = 0u; k < x_count; k++) {
            let e = t + k * WORKGROUP;
            let c = min(e / LANES, p.columns - 1u);
            let product = column_times_y(p, at, c, lane);
            if (e < n_x) {
                let bounds = column_data[p.column + c];
                let x = state[at.x + e];
                let next = clamp(x - tau * product, bounds.x, bounds.y);
                state[at.probe + e] = 2.0 * next - x;
                state[at.x + e] = next;
                state[at.x_sum + e] += next;
            }
        }
        storageBarrier();
        // Objective rows: y+ = clamp(y + sigma (K~ x_bar + d~), -w, w); interval rows:
        // v = y + sigma K~ x_bar, y+ = v - sigma clamp(v / sigma, lo~ - d~, hi~ - d~).
        for (var k = 0u; k < y_count; k++) {
            let e = t + k * WORKGROUP;
            let r = min(e / LANES, p.rows - 1u);
            let product = row_times_probe(p, at, r, lane);
            if (e < n_y) {
                let step = row_step[p.row + r];
                let group_weight = select(weight.x, weight.y, row_score[p.row + r].w > 0.5);
                let bound = group_weight * step.y;
                let y = state[at.y + e];
                let objective_next = clamp(y + sigma * (product + step.x), -bound, bound);
                let v = y + sigma * product;
                let interval_next = v - sigma * clamp(v / sigma, step.z, step.w);
                let next = select(interval_next, objective_next, r < p.objective_rows);
                state[at.y + e] = next;
                state[at.y_sum + e] += next;
            }
        }
        averaged += 1.0;
        storageBarrier();

        if (iteration % params.restart == 0u || iteration == params.iterations) {
            // Rank the best point, the current iterate and the running average under one dual
            // estimate (the current y); keep the best of them; restart from the average when
            // it ranks better than the iterate.
            set_probe_to_best(p, at, t);
            let best_ranked = rank_of_probe(p, at, t, weight);
            best_rank = best_ranked.x;
            best_penalty = best_ranked.y;
            storageBarrier();
            set_probe(p, at, t, false, averaged);
            let current = rank_of_probe(p, at, t, weight);
            let current_rank = current.x;
            if (current_rank < best_rank) {
                best_rank = current_rank;
                best_penalty = current.y;
                keep_best(p, at, t, used, weighting);
            }
            storageBarrier();
            set_probe(p, at, t, true, averaged);
            let average = rank_of_probe(p, at, t, weight);
            let average_rank = average.x;
            if (average_rank < best_rank) {
                best_rank = average_rank;
                best_penalty = average.y;
                keep_best(p, at, t, used, weighting);
            }
            let restart = average_rank < current_rank;
            for (var k = 0u; k < x_count; k++) {
                let e = t + k * WORKGROUP;
                if (e < n_x) {
                    state[at.x + e] = select(state[at.x + e], state[at.probe + e], restart);
                    state[at.x_sum + e] = 0.0;
                }
            }
            for (var k = 0u; k < y_count; k++) {
                let e = t + k * WORKGROUP;
                if (e < n_y) {
                    state[at.y + e] = select(state[at.y + e], state[at.y_sum + e] / averaged, restart);
                    state[at.y_sum + e] = 0.0;
                }
            }
            averaged = 0.0;
            storageBarrier();
        }
    }

    // Keep what the next block needs beyond the iterates.
    if (t < LANES) {
        state[at.best_rank + t] = best_rank;
        state[at.best_penalty + t] = best_penalty;
        if (used) {
            best[p.best + params.weightings * p.columns + weighting] = best_penalty;
        }
    }
    if (t == 0u) {
        state[at.averaged] = averaged;
    }
}
