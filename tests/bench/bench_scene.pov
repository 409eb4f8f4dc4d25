// tests/bench/bench_scene.yaml for POV-Ray 3.7, written for Spindle's benchmark.
// POV-Ray is y-up and left-handed: Spindle's (x, y, z) is POV's <x, z, y>; that swap is
// a reflection, so every rotation angle changes sign. Rendered with +KFI1 +KFF48 so that frame_number runs 1..48,
// and fixed 4x4 supersampling (+AM1 +A0.0 +R4: 16 rays plus the pixel centre).
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 1 }

#declare T = (frame_number - 1) / 47;  // 0 at frame 1, 1 at frame 48: slerp about one axis
// The torus's rotation about (1,1,0) (POV <1,0,1>) as a matrix whose rows are the
// images of the basis vectors.
#declare TorusAngle = -150 * T;
#declare Rx = vaxis_rotate(x, <1, 0, 1>, TorusAngle);
#declare Ry = vaxis_rotate(y, <1, 0, 1>, TorusAngle);
#declare Rz = vaxis_rotate(z, <1, 0, 1>, TorusAngle);

camera {
  perspective
  location <11, 9, -15>
  look_at <-1.2, 2.6, 0>
  right x * 640 / 360
  angle 58.504  // horizontal field of view for Spindle's vertical 35° at 16:9
}
light_source { <6, 14, -4> color rgb 1 }
background { color rgb <0.6, 0.7, 0.85> }

plane {
  y, 0
  pigment { checker color rgb <0.75, 0.75, 0.72> color rgb <0.45, 0.45, 0.43> }
  finish { diffuse 1 ambient 0.08 }
}

// The diamond torus (docs/conventions.md): P1..P4 = (1,2) (2,1) (3,2) (2,3) revolved about the axis.
lathe {
  linear_spline 5, <1, 2>, <2, 1>, <3, 2>, <2, 3>, <1, 2>
  pigment { color rgb <0.8, 0.75, 0.7> }
  finish { diffuse 1 specular 0.2 roughness 0.05 ambient 0.08 }
  translate <0, -2, 0>
  matrix <Rx.x, Rx.y, Rx.z, Ry.x, Ry.y, Ry.z, Rz.x, Rz.y, Rz.z, 0, 0, 0>
  translate <0, 2 + 1.3, 0>
}

// The vase: a cubic spline through the same points (first and last are control points).
lathe {
  cubic_spline 8, <0, -0.05>, <0, 0>, <0.9, 0.05>, <1.1, 0.8>, <0.7, 1.8>, <0.45, 2.4>, <0.6, 3.0>, <0.7, 3.4>
  pigment { color rgb <0.2, 0.35, 0.7> }
  finish { diffuse 1 specular 0.6 roughness 0.01 ambient 0.08 }
  rotate <0, 170 * T, 0>
  translate <-4, 0, -4>
}
