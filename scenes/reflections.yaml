# Orientations built from pairs of reflection planes (docs/conventions.md, "Reflections"): reflecting in the plane
# with normal n1, then in the plane with normal n2, is the rotation q = n2 n1 by twice
# the angle between the planes, about the line where they meet. The vase turns from the
# identity (two equal planes) through 2·30° about z to 2·30° about x. A
# mirror ball beside it reflects the scene.
fps: 24
frames: 1-48
output: out/reflections_####.png
render: {resolution: [640, 360], samples: 16, seed: 0, max_depth: 3}
camera: {position: [7, -9, 5], look_at: [0, 0, 1.4], fov: 40}
lights:
  - {type: point, position: [5, -6, 10], intensity: 300}
  - {type: directional, direction: [0.4, 0.6, -1], intensity: 0.6, color: [1, 0.95, 0.85]}
background: {top: [0.25, 0.4, 0.7], bottom: [0.8, 0.82, 0.85]}
ambient: [0.05, 0.05, 0.06]
materials:
  porcelain: {color: [0.9, 0.88, 0.82], specular: 0.5, roughness: 0.2}
  mirror: {color: [0.9, 0.9, 0.9], reflectivity: 0.85}
  floor: {color: [0.7, 0.68, 0.62]}
  floor_dark: {color: [0.35, 0.33, 0.3]}
ground: {height: 0, material: floor, checker: {size: 0.8, material: floor_dark}}
shapes:
  vase:
    profile: [[0, 0], [0.8, 0.05], [1.0, 0.7], [0.55, 1.7], [0.35, 2.2], [0.5, 2.7]]
    smooth: true
  ball:
    # A semicircle of radius 1 from pole to pole.
    profile: [[0, -1], [0.3827, -0.9239], [0.7071, -0.7071], [0.9239, -0.3827], [1, 0], [0.9239, 0.3827], [0.7071, 0.7071], [0.3827, 0.9239], [0, 1]]
    smooth: true
objects:
  - name: vase
    shape: vase
    material: porcelain
    pivot: [0, 0, 1.3]
    translation: [-1.2, 0.6, 0.15]
    rotation:
      interpolation: slerp
      keys:
        - {frame: 1, reflections: [[1, 0, 0], [1, 0, 0]]}
        - {frame: 24, reflections: [[1, 0, 0], [0.866025, 0.5, 0]]}
        - {frame: 48, reflections: [[0, 1, 0], [0, 0.866025, 0.5]]}
  - name: ball
    shape: ball
    material: mirror
    translation: [1.6, -0.8, 1]
