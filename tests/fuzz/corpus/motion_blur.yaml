# Motion blur along the SLERP arc and a rack focus. The diamond torus turns 360° about
# a tilted axis in 24 frames (15° a frame, its shutter open for half of each), the vase
# spins three turns, and the camera's focus moves from the vase (frame 1) to the torus
# (frame 24) through a wide lens.
fps: 24
frames: 1-24
output: out/motion_blur_####.png
render:
  resolution: [640, 360]
  samples: 64
  seed: 0
  motion_blur: {shutter: 0.5, position: center}
camera:
  position: [11, -15, 9]
  look_at: [-1.2, 0, 2.6]
  fov: 35
  aperture_radius: 0.25
  focus_distance:
    interpolation: catmull-rom
    keys:
      - {frame: 1, value: 16.5}     # the vase
      - {frame: 24, value: 20.5}    # the torus
lights:
  - {type: point, position: [6, -4, 14], intensity: 500, color: [1, 1, 1]}
background: {top: [0.35, 0.5, 0.8], bottom: [0.8, 0.85, 0.9]}
ambient: [0.08, 0.09, 0.1]
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.2, roughness: 0.4}
  glaze: {color: [0.2, 0.35, 0.7], specular: 0.5, roughness: 0.4}
  stripe: {color: [0.85, 0.3, 0.15], specular: 0.3, roughness: 0.3}
  floor_light: {color: [0.75, 0.75, 0.72]}
  floor_dark: {color: [0.45, 0.45, 0.43]}
ground: {height: 0, material: floor_light, checker: {size: 1, material: floor_dark}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, sweep: 360, segments: 64}
  # A vase with a slice cut away, so that its spin shows.
  vase:
    profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.45, 2.4], [0.6, 3.0]]
    smooth: true
    sweep: 270
objects:
  - name: torus
    shape: diamond
    material: clay
    pivot: [0, 0, 2]
    translation: [0, 0, 1.3]
    rotation:
      interpolation: slerp
      keys:
        - {frame: 1, axis: [1, 1, 0], angle: 0}
        - {frame: 9, axis: [1, 1, 0], angle: 120}
        - {frame: 17, axis: [1, 1, 0], angle: 240}
        - {frame: 25, axis: [1, 1, 0], angle: 360}
  - name: vase
    shape: vase
    material: glaze
    translation: [-4, -4, 0]
    rotation:   # 45° a frame: keys 90° apart (SLERP takes the short arc between keys)
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 3, axis: [0, 0, 1], angle: 90}
        - {frame: 5, axis: [0, 0, 1], angle: 180}
        - {frame: 7, axis: [0, 0, 1], angle: 270}
        - {frame: 9, axis: [0, 0, 1], angle: 360}
        - {frame: 11, axis: [0, 0, 1], angle: 450}
        - {frame: 13, axis: [0, 0, 1], angle: 540}
        - {frame: 15, axis: [0, 0, 1], angle: 630}
        - {frame: 17, axis: [0, 0, 1], angle: 720}
        - {frame: 19, axis: [0, 0, 1], angle: 810}
        - {frame: 21, axis: [0, 0, 1], angle: 900}
        - {frame: 23, axis: [0, 0, 1], angle: 990}
        - {frame: 25, axis: [0, 0, 1], angle: 1080}
