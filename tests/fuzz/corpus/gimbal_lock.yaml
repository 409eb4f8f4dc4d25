# Gimbal lock, side by side. Both notched rings have the same two key orientations,
# given as Euler angles (order xyz, R = Rz(c) Ry(b) Rx(a)). The left one interpolates
# the angles themselves and passes through b = 90°, where x and z turn about the same
# line; the right one slerps between the same orientations on the short arc.
fps: 24
frames: 1-48
output: out/gimbal_lock_####.png
render: {resolution: [640, 360], samples: 16, seed: 0}
camera: {position: [0, -16, 6], look_at: [0, 0, 2.2], fov: 40}
lights:
  - {type: point, position: [4, -8, 12], intensity: 450}
background: {top: [0.3, 0.4, 0.6], bottom: [0.7, 0.75, 0.8]}
ambient: [0.06, 0.06, 0.07]
materials:
  euler: {color: [0.8, 0.3, 0.25], specular: 0.3, roughness: 0.35}
  slerp: {color: [0.25, 0.55, 0.8], specular: 0.3, roughness: 0.35}
  floor: {color: [0.7, 0.7, 0.68]}
  floor_dark: {color: [0.5, 0.5, 0.48]}
ground: {height: 0, material: floor, checker: {size: 1, material: floor_dark}}
shapes:
  # A ring with a 60° gap, so every orientation reads at a glance.
  notched: {profile: [[0.9, -0.35], [1.8, -0.35], [1.8, 0.35], [0.9, 0.35]], closed: true, sweep: 300, segments: 60}
objects:
  - name: euler_path
    shape: notched
    material: euler
    translation: [-3.2, 0, 2.3]
    rotation:
      interpolation: euler
      keys:
        - {frame: 1, euler: [0, 0, 0], order: xyz}
        - {frame: 48, euler: [90, 180, 90], order: xyz}
  - name: slerp_path
    shape: notched
    material: slerp
    translation: [3.2, 0, 2.3]
    rotation:
      interpolation: slerp
      keys:
        - {frame: 1, euler: [0, 0, 0], order: xyz}
        - {frame: 48, euler: [90, 180, 90], order: xyz}
