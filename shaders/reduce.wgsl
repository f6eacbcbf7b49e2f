// A workgroup's f32 values reduced into red[0] by a fixed tree (the same bits every run):
// their sum, or their maximum.

var<workgroup> red: array<f32, WG>;

fn reduce(l: u32, v: f32, take_max: bool) {
    red[l] = v;
    for (var half = WG / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if l < half {
            red[l] = select(red[l] + red[l + half], max(red[l], red[l + half]), take_max);
        }
    }
    workgroupBarrier();
}
