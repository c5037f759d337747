// The ensemble kernel: one member (parameter combination) per invocation. Each
// dispatch integrates `dispatch.cycles` mesh cycles from `dispatch.first_cycle`;
// the state and the accumulators stay in `states` between dispatches.

// Specialisation (src/backend/gpu/mod.rs, sweep_pipeline): the Lyapunov shadow
// and the decimated series are compiled in only when a sweep asks for them.
override SHADOW: bool = false;
override SERIES: bool = false;

// struct MemberState: generated from layout::MemberStateGpu (src/backend/gpu/layout.rs) into the header.

// struct DispatchInfo: generated from layout::DispatchInfoGpu (src/backend/gpu/layout.rs) into the header.

// Binding 0, `params`, is declared in model.wgsl, which can read the WM terms from it.
@group(0) @binding(1) var<storage, read_write> states: array<MemberState>;
@group(0) @binding(2) var<storage, read_write> poincare: array<vec2<Real>>;
@group(0) @binding(3) var<uniform> dispatch: DispatchInfo;
// Stage tables, 2N + 1 entries each, at τ = j/(2N).
@group(0) @binding(4) var<storage, read> stage_tables: array<StageEntry>;
// Decimated DTE series, dispatch.series_len block means per member.
@group(0) @binding(5) var<storage, read_write> series: array<Real>;

// Mirror: sweep::records::RawAccumulator::record.
// `recorded` is the cycle's index among the recorded cycles.
// `s` is the state the step starts from (its common mode is recorded).
fn accumulate(acc: ptr<function, MemberState>, member: u32, recorded: u32, step: u32, s: State, snapshot: MeshSnapshot) {
    var slot = 1u;
    if (snapshot.state == MESH_TOOTH_SURFACE) {
        slot = 0u;
    } else if (snapshot.state == MESH_BACK_SIDE) {
        slot = 2u;
    }
    (*acc).counts[slot] += 1u;
    (*acc).max_force_n = max((*acc).max_force_n, snapshot.mesh_force_n);
    (*acc).dte_min_um = min((*acc).dte_min_um, snapshot.dte_um);
    (*acc).dte_max_um = max((*acc).dte_max_um, snapshot.dte_um);
    (*acc).rate_min = min((*acc).rate_min, snapshot.dte_rate);
    (*acc).rate_max = max((*acc).rate_max, snapshot.dte_rate);
    (*acc).alpha_min_rad = min((*acc).alpha_min_rad, snapshot.alpha);
    (*acc).alpha_max_rad = max((*acc).alpha_max_rad, snapshot.alpha);
    // Mirror: integrate::common_mode: (x1 + x2, y1 + y2).
    (*acc).common_x_max_um = max((*acc).common_x_max_um, abs(s[0].x + s[0].z));
    (*acc).common_y_max_um = max((*acc).common_y_max_um, abs(s[0].y + s[0].w));
    if (step == 0u && dispatch.poincare_k > 0u) {
        let slot_k = (*acc).poincare_seen % dispatch.poincare_k;
        poincare[member * dispatch.poincare_k + slot_k] = vec2<Real>(snapshot.dte_um, snapshot.dte_rate);
        (*acc).poincare_seen += 1u;
    }
    let d = dispatch.series_decimation;
    if (SERIES && d > 0u) {
        (*acc).block_sum += snapshot.dte_um;
        if ((step + 1u) % d == 0u) {
            let per_cycle = p.steps_per_cycle / d;
            series[member * dispatch.series_len + recorded * per_cycle + step / d] = (*acc).block_sum / Real(d);
            (*acc).block_sum = 0.0;
        }
    }
}

// Mirror: analysis::lyapunov::scaled_difference: a − b with the free rotation
// (m, m') zeroed and the rates divided by 2π.
fn scaled_difference(a: State, b: State) -> State {
    let r = 1.0 / TWO_PI;
    return State(a[0] - b[0], (a[1] - b[1]) * vec4<Real>(1.0, 0.0, r, r), (a[2] - b[2]) * vec4<Real>(r, r, r, 0.0));
}

// Mirror: analysis::lyapunov::Shadow::renormalise: measures the separation,
// adds ln(d/d0) when `averaging`, pulls the shadow back to d0.
fn renormalise(acc: ptr<function, MemberState>, reference: State, averaging: bool) {
    let d = scaled_difference((*acc).shadow, reference);
    let distance = sqrt(dot(d[0], d[0]) + dot(d[1], d[1]) + dot(d[2], d[2]));
    if (!bounded((*acc).shadow) || !(distance > 0.0 && distance <= REAL_MAX)) {
        (*acc).lyapunov_failed = 1u;
        return;
    }
    if (averaging) {
        let growth = log_real(distance / dispatch.lyapunov_separation);
        (*acc).lyapunov_sum += growth;
        (*acc).lyapunov_cycles += 1u;
        // Mirror: analysis::lyapunov::BlockSpread::add.
        (*acc).lyapunov_block_sum += growth;
        let block = dispatch.lyapunov_block_cycles;
        if ((*acc).lyapunov_cycles % block == 0u) {
            let k = Real((*acc).lyapunov_cycles / block);
            let x = (*acc).lyapunov_block_sum / Real(block);
            let delta = x - (*acc).lyapunov_block_mean;
            (*acc).lyapunov_block_mean += delta / k;
            (*acc).lyapunov_block_m2 += delta * (x - (*acc).lyapunov_block_mean);
            (*acc).lyapunov_block_sum = 0.0;
        }
    }
    let k = dispatch.lyapunov_separation / distance;
    let pull = State(d[0] * k, d[1] * k * vec4<Real>(1.0, 0.0, TWO_PI, TWO_PI), d[2] * k * vec4<Real>(TWO_PI, TWO_PI, TWO_PI, 0.0));
    (*acc).shadow = State(reference[0] + pull[0], reference[1] + pull[1], reference[2] + pull[2]);
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let member = gid.x;
    if (member >= dispatch.member_count) {
        return;
    }
    var acc = states[member];
    if (acc.diverged != 0u) {
        return;
    }
    p = params[member];
    p_index = member;
    var s = acc.s;
    for (var c = 0u; c < dispatch.cycles; c++) {
        let cycle = dispatch.first_cycle + c;
        wm_cycle_phase(cycle);
        let recording = cycle >= dispatch.transient;
        // The shadow starts d0 from the reference along r and, with the
        // full direction, the common mode (Shadow::start).
        if (SHADOW && cycle == dispatch.lyapunov_from) {
            acc.shadow = s;
            acc.shadow[1].x += dispatch.lyapunov_r_offset;
            if (dispatch.lyapunov_common_offset != 0.0) {
                acc.shadow[0] += vec4<Real>(dispatch.lyapunov_common_offset);
            }
        }
        let shadowing = SHADOW && cycle >= dispatch.lyapunov_from && acc.lyapunov_failed == 0u;
        let row = p.stage_table * (2u * p.steps_per_cycle + 1u);
        var start = excitation(phase(0u, 0.0), stage_tables[row]);
        for (var k = 0u; k < p.steps_per_cycle; k++) {
            let mid = excitation(phase(k, 0.5), stage_tables[row + 2u * k + 1u]);
            let end = excitation(phase(k, 1.0), stage_tables[row + 2u * k + 2u]);
            let ex = StepExcitation(start, mid, end);
            let result = rk4_step(s, ex);
            if (shadowing) {
                acc.shadow = rk4_step(acc.shadow, ex).next;
            }
            if (recording) {
                accumulate(&acc, member, cycle - dispatch.transient, k, s, result.snapshot);
            }
            s = result.next;
            start = ex.end;
        }
        if (!bounded(s)) {
            acc.diverged = 1u;
            acc.diverged_cycle = cycle;
            break;
        }
        if (shadowing) {
            renormalise(&acc, s, recording);
        }
        acc.cycles_done += 1u;
    }
    acc.s = s;
    states[member] = acc;
}

// Test hook (tests/gpu.rs): the corrected surface heights (z1, z2) of member 0
// at τ_c = k/N, k < dispatch.cycles, in mesh cycle dispatch.first_cycle, written
// to `poincare`, through the kernel's own path (excitation: the stage table for
// the roll argument, the in-kernel WM sum for the time argument).
@compute @workgroup_size(1)
fn probe_surface(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x != 0u) {
        return;
    }
    p = params[0];
    p_index = 0u;
    wm_cycle_phase(dispatch.first_cycle);
    for (var k = 0u; k < dispatch.cycles; k++) {
        poincare[k] = excitation(phase(k, 0.0), stage_tables[2u * k]).heights;
    }
}

// Test hook (tests/gpu_f64.rs): the kernel's scalar functions of each input in
// `series` (dispatch.member_count of them), written to `poincare` as (exp,
// log) and (tanh, sin) pairs.
@compute @workgroup_size(WORKGROUP_SIZE)
fn probe_real(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= dispatch.member_count) {
        return;
    }
    let x = series[i];
    poincare[2u * i] = vec2<Real>(exp_real(x), log_real(x));
    poincare[2u * i + 1u] = vec2<Real>(tanh_real(x), sin_real4(vec4<Real>(x)).x);
}
