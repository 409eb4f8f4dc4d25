# The lecture note's example: the diamond torus (profile P1..P4 revolved about x3),
# turning by SLERP between two orientations over 48 frames, beside a smooth vase that
# spins about its axis, on a checkered ground plane lit by one point light.
fps: 24
frames: 1-48
output: out/seed_torus_####.png
render: {resolution: [640, 360], samples: 16, seed: 0}
camera: {position: [11, -15, 9], look_at: [-1.2, 0, 2.6], up: [0, 0, 1], fov: 35}
lights:
  - {type: point, position: [6, -4, 14], intensity: 500, color: [1, 1, 1]}
background: {top: [0.35, 0.5, 0.8], bottom: [0.8, 0.85, 0.9]}
ambient: [0.08, 0.09, 0.1]
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.2, roughness: 0.4}
  glaze: {color: [0.2, 0.35, 0.7], specular: 0.5, roughness: 0.4}
  floor_light: {color: [0.75, 0.75, 0.72]}
  floor_dark: {color: [0.45, 0.45, 0.43]}
ground: {height: 0, material: floor_light, checker: {size: 1, material: floor_dark}}
shapes:
  # The diamond P1 (1,0,2), P2 (2,0,1), P3 (3,0,2), P4 (2,0,3) as (r, z) (docs/conventions.md).
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, sweep: 360, segments: 64}
  vase:
    profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.45, 2.4], [0.6, 3.0]]
    smooth: true
objects:
  - name: torus
    shape: diamond
    material: clay
    pivot: [0, 0, 2]          # the centre of the diamond ring: it turns in place
    rotation:
      interpolation: slerp
      keys:
        - {frame: 1, axis: [1, 1, 0], angle: 0}
        - {frame: 48, axis: [1, 1, 0], angle: 150}
    translation: {keys: [{frame: 1, value: [0, 0, 1.3]}]}
    scale: {keys: [{frame: 1, value: [1, 1, 1]}]}
  - name: vase
    shape: vase
    material: glaze
    translation: [-4, -4, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 48, axis: [0, 0, 1], angle: 170}
