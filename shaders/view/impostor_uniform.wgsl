// The particles view's uniform (src/view/render/impostors.rs `ImpostorUniform`).

struct Impostor {
    // The picture's width and height in pixels; the particles; unused.
    screen: vec4<u32>,
}
