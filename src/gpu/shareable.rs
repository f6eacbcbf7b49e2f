//! WGSL's `vec4` and `mat4x4` for the structs shared with the shaders, laid out by
//! encase (`#[derive(ShaderType)]`): encase 0.13 implements its traits on no foreign
//! type (glam's included), so these are our own, through its `impl_vector!` and
//! `impl_matrix!`. A Rust array is a WGSL array (stride 4), which uniforms reject, so
//! a `vec4` member is a [`Vec4`] here. tests/gpu/shaders.rs checks every such struct
//! against naga's layout, member by member.

use encase::internal::{CreateFrom, WriteInto};
use encase::{ShaderType, StorageBuffer, UniformBuffer};

/// `vec4<T>` (f32 or u32).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec4<T>(pub [T; 4]);

impl<T> AsRef<[T; 4]> for Vec4<T> {
    fn as_ref(&self) -> &[T; 4] {
        &self.0
    }
}

impl<T> AsMut<[T; 4]> for Vec4<T> {
    fn as_mut(&mut self) -> &mut [T; 4] {
        &mut self.0
    }
}

impl<T> From<[T; 4]> for Vec4<T> {
    fn from(v: [T; 4]) -> Self {
        Self(v)
    }
}

encase::impl_vector!(4, Vec4<T>; using AsRef AsMut From);

/// `mat4x4<f32>`, column-major as glam's `to_cols_array_2d`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat4x4(pub [[f32; 4]; 4]);

impl AsRef<[[f32; 4]; 4]> for Mat4x4 {
    fn as_ref(&self) -> &[[f32; 4]; 4] {
        &self.0
    }
}

impl AsMut<[[f32; 4]; 4]> for Mat4x4 {
    fn as_mut(&mut self) -> &mut [[f32; 4]; 4] {
        &mut self.0
    }
}

impl From<[[f32; 4]; 4]> for Mat4x4 {
    fn from(m: [[f32; 4]; 4]) -> Self {
        Self(m)
    }
}

impl From<glam::Mat4> for Mat4x4 {
    fn from(m: glam::Mat4) -> Self {
        Self(m.to_cols_array_2d())
    }
}

encase::impl_matrix!(4, 4, Mat4x4, f32; using AsRef AsMut From);

/// The bytes of `value` in a uniform buffer (encase checks the uniform layout rules).
pub fn uniform_bytes<T: ShaderType + WriteInto>(value: &T) -> Vec<u8> {
    let mut b = UniformBuffer::new(Vec::new());
    // Writing into a Vec fails only when it cannot grow, as a Vec push would.
    b.write(value).expect("growing the uniform's bytes");
    b.into_inner()
}

/// The bytes of `value` (a struct, or a slice or Vec of them) in a storage buffer.
pub fn storage_bytes<T: ShaderType + WriteInto + ?Sized>(value: &T) -> Vec<u8> {
    let mut b = StorageBuffer::new(Vec::new());
    b.write(value).expect("growing the storage buffer's bytes");
    b.into_inner()
}

/// The elements of a storage array read back as `bytes` (as many as fit).
pub fn read_storage<T>(bytes: &[u8]) -> Vec<T>
where
    Vec<T>: ShaderType + CreateFrom,
{
    // encase's one error here: fewer bytes than one element, that is no elements.
    StorageBuffer::new(bytes).create().unwrap_or_default()
}
