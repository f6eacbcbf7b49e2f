//! The camera (glam): orbit, zoom and pan about the box's centre; a perspective view
//! for 3D scenes and an orthographic view of the plane for 2D ones. The box's turn is a
//! model transform, so gravity points down on screen (docs/viewer.md).

use crate::sim::container::RoundedBox;
use glam::camera::rh::{proj::directx as proj, view};
use glam::{Mat4, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point looked at.
    pub target: Vec3,
    /// Turn about the vertical axis, radians.
    pub yaw: f32,
    /// Elevation, radians (positive looks down).
    pub pitch: f32,
    /// Distance to the target (3D); half the visible height (2D).
    pub distance: f32,
    /// Orthographic view of the z = 0 plane (2D scenes).
    pub flat: bool,
    /// The scene's radius, for the clip planes.
    pub extent: f32,
}

/// Vertical field of view of the perspective camera, radians.
const FOV: f32 = 0.7;

impl Camera {
    /// The default view of a container: the whole box in sight, slightly from above.
    pub fn for_box(b: &RoundedBox<f64>) -> Self {
        let c = b.centre.to_f64();
        let h = b.half.to_f64();
        let target = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
        let extent = Vec3::new(h[0] as f32, h[1] as f32, h[2] as f32).length().max(1e-6);
        if b.dim == 2 {
            let fit = (h[1] as f32).max(h[0] as f32 * 9.0 / 16.0) * 1.1;
            return Self { target, yaw: 0.0, pitch: 0.0, distance: fit, flat: true, extent };
        }
        // A sphere of radius `extent` fits the vertical field of view.
        let distance = 1.15 * extent / (0.5 * FOV).sin();
        Self { target, yaw: 0.45, pitch: 0.3, distance, flat: false, extent }
    }

    /// Turns about the target (3D only), radians.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        if self.flat {
            return;
        }
        self.yaw += d_yaw;
        self.pitch = (self.pitch + d_pitch).clamp(-1.5, 1.5);
    }

    /// Multiplies the distance (or the visible height) by `factor`.
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor).clamp(0.02 * self.extent, 50.0 * self.extent);
    }

    /// Moves the target across the view by fractions of the visible height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let (right, up) = self.axes();
        let height = if self.flat { 2.0 * self.distance } else { 2.0 * self.distance * (0.5 * FOV).tan() };
        self.target += (-dx * right + dy * up) * height;
    }

    fn eye_dir(&self) -> Vec3 {
        if self.flat {
            return Vec3::Z;
        }
        Vec3::new(self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), self.yaw.cos() * self.pitch.cos())
    }

    fn axes(&self) -> (Vec3, Vec3) {
        let back = self.eye_dir();
        let right = Vec3::Y.cross(back).normalize_or(Vec3::X);
        (right, back.cross(right))
    }

    /// View and projection matrices for a target of `aspect` = width / height (WebGPU's
    /// clip space: depth in [0, 1], y up; right-handed view space).
    pub fn matrices(&self, aspect: f32) -> (Mat4, Mat4) {
        let aspect = aspect.max(1e-3);
        let eye = self.target + self.eye_dir() * if self.flat { 4.0 * self.extent } else { self.distance };
        let view = view::look_at_mat4(eye, self.target, Vec3::Y);
        let proj = if self.flat {
            let (hh, hw) = (self.distance, self.distance * aspect);
            proj::orthographic(-hw, hw, -hh, hh, 0.01 * self.extent, 8.0 * self.extent)
        } else {
            let near = (self.distance - 2.0 * self.extent).max(0.01 * self.extent);
            proj::perspective(FOV, aspect, near, self.distance + 2.0 * self.extent)
        };
        (view, proj)
    }
}

/// The box's turn by `angle_deg` about Z through `centre`.
pub fn box_turn(centre: Vec3, angle_deg: f64) -> Mat4 {
    Mat4::from_translation(centre)
        * Mat4::from_rotation_z((angle_deg as f32).to_radians())
        * Mat4::from_translation(-centre)
}
