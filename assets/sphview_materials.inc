// sphview materials for the POV-Ray scenes it writes (one .pov per stored state).
// sphview writes this file beside the .pov files only when none is there, so edit it
// freely: your changes are kept, and every frame uses them on its next render.
// To get the original back, delete this file and run `sphview pov` again.

// The plane behind the box. Without it the clear glass would be invisible.
// The .pov files scale it to the box's size.
#declare SphBackgroundTexture = texture {
  pigment { checker color rgb <0.85, 0.85, 0.85> color rgb <0.55, 0.55, 0.55> }
  finish { ambient 0.25 diffuse 0.7 }
}

// The container: clear glass.
#declare SphGlassTexture = texture {
  pigment { color rgbf <0.97, 0.97, 0.97, 0.96> }
  finish { ambient 0 diffuse 0.05 specular 0.6 roughness 0.003 reflection { 0.04, 0.2 fresnel on } conserve_energy }
}
#declare SphGlassInterior = interior { ior 1.5 }

// The fluid: blue water.
#declare SphFluidTexture = texture {
  pigment { color rgbf <0.05, 0.3, 1.0, 0.55> }
  finish { ambient 0.3 diffuse 0.6 specular 0.5 roughness 0.01 reflection 0.05 }
}
#declare SphFluidInterior = interior { ior 1.3 }

// The particles (with `sphview pov --particles`): green spheres of radius 0.2 h.
#declare SphParticleTexture = texture {
  pigment { color rgb <0.1, 0.85, 0.1> }
  finish { ambient 0.3 diffuse 0.7 specular 0.3 }
}
