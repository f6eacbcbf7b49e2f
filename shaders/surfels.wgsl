// The surfel output (src/gpu/surface.rs): an append through an atomic counter that
// never writes past the bound array, and the indirect draw arguments. The including
// stage declares `surfels`, `counter` and `indirect`.

// counter[0] counts every surfel asked for, kept or not: beyond arrayLength(&surfels)
// the excess is the overflow the host reports.
fn append(s: Surfel) {
    let i = atomicAdd(&counter[0], 1u);
    if i < arrayLength(&surfels) {
        surfels[i] = s;
    }
}

// wgpu::util::DrawIndirectArgs: 4 vertices (a strip) per surfel instance.
@compute @workgroup_size(1)
fn finish() {
    indirect[0] = 4u;
    indirect[1] = min(atomicLoad(&counter[0]), arrayLength(&surfels));
    indirect[2] = 0u;
    indirect[3] = 0u;
}
