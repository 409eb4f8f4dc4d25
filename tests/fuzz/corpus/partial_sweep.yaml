# Partial sweeps. A concave C-shaped profile revolved through 270° gets flat end caps
# (the profile polygon, triangulated); an open profile (a bowl) revolved through 200°
# stays open and is shaded on both sides. A rectangular area light gives soft shadows.
fps: 24
frames: 1-48
output: out/partial_sweep_####.png
render: {resolution: [640, 360], samples: 16, seed: 0}
camera: {position: [8, -10, 7], look_at: [0, 0, 1.2], fov: 38}
lights:
  - {type: area, shape: rectangle, position: [3, -3, 9], normal: [-0.3, 0.3, -1], size: [3, 3], intensity: 300, samples: 8}
background: {top: [0.3, 0.45, 0.75], bottom: [0.75, 0.8, 0.88]}
ambient: [0.06, 0.07, 0.08]
materials:
  terracotta: {color: [0.75, 0.35, 0.2], specular: 0.15, roughness: 0.5}
  cream: {color: [0.85, 0.82, 0.7], specular: 0.3, roughness: 0.3}
  floor: {color: [0.6, 0.6, 0.58]}
ground: {height: 0, material: floor}
shapes:
  # Concave closed profile (a C opening outward) revolved three quarters of a turn.
  ring:
    profile: [[1, 0], [2.4, 0], [2.4, 0.6], [1.6, 0.6], [1.6, 1.8], [2.4, 1.8], [2.4, 2.4], [1, 2.4]]
    closed: true
    sweep: 270
    segments: 72
  bowl:
    profile: [[0, 0.05], [0.9, 0.15], [1.3, 0.7], [1.45, 1.3]]
    smooth: true
    sweep: 200
objects:
  - name: ring
    shape: ring
    material: terracotta
    translation: [-1.2, 1.0, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: -60}
        - {frame: 48, axis: [0, 0, 1], angle: 120}
  - name: bowl
    shape: bowl
    material: cream
    translation: [2.6, -2.2, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 30}
        - {frame: 48, axis: [0, 0, 1], angle: -150}
