# The benchmark scene: the diamond torus slerping 150°
# about (1,1,0) and a smooth vase spinning about z, both instanced meshes of 128
# segments, on a ground plane, one point light with hard shadows; 640x360, 16 samples,
# 48 frames. tests/bench/bench_scene.pov is the same scene for POV-Ray 3.7.
fps: 24
frames: 1-48
output: out/bench_####.exr
render: {resolution: [640, 360], samples: 16, seed: 0}
camera: {position: [11, -15, 9], look_at: [-1.2, 0, 2.6], up: [0, 0, 1], fov: 35}
lights:
  - {type: point, position: [6, -4, 14], intensity: 500}
background: {top: [0.35, 0.5, 0.8], bottom: [0.8, 0.85, 0.9]}
ambient: [0.08, 0.09, 0.1]
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.2, roughness: 0.4}
  glaze: {color: [0.2, 0.35, 0.7], specular: 0.6, roughness: 0.15}
  floor_light: {color: [0.75, 0.75, 0.72]}
  floor_dark: {color: [0.45, 0.45, 0.43]}
ground: {height: 0, material: floor_light, checker: {size: 1, material: floor_dark}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 128}
  vase:
    profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.45, 2.4], [0.6, 3.0]]
    smooth: true
    segments: 128
objects:
  - name: torus
    shape: diamond
    material: clay
    pivot: [0, 0, 2]
    translation: [0, 0, 1.3]
    rotation:
      keys:
        - {frame: 1, axis: [1, 1, 0], angle: 0}
        - {frame: 48, axis: [1, 1, 0], angle: 150}
  - name: vase
    shape: vase
    material: glaze
    translation: [-4, -4, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 48, axis: [0, 0, 1], angle: 170}
