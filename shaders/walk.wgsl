// Walking a particle's neighbour list (neighbours.wgsl) in the order density recorded
// it: one loop over the neighbours, the next word loaded when a word's bits run out, so
// the lanes stay in step (a loop per word diverged; docs/gpu.md). The stage declares
// the lists' halves `nbr` and `nbr_hi`.

struct Walk {
    base: u32,
    word: u32,
    first: u32,
    bits: u32,
}

fn walk_of(i: u32) -> Walk {
    return Walk(i * list_half(), 0u, 0u, 0u);
}

// The next neighbour's sorted index.
fn walk_next(walk: ptr<function, Walk>) -> u32 {
    if (*walk).bits == 0u {
        let half = list_half();
        var e: vec2<u32>;
        if (*walk).word < half {
            e = nbr[(*walk).base + (*walk).word];
        } else {
            e = nbr_hi[(*walk).base + (*walk).word - half];
        }
        (*walk).first = e.x;
        (*walk).bits = e.y;
        (*walk).word++;
    }
    let j = (*walk).first + firstTrailingBit((*walk).bits);
    (*walk).bits &= (*walk).bits - 1u;
    return j;
}
