# A camera fly-around: the camera circles the seed's torus once on a Catmull-Rom path,
# rising and falling as it goes, always looking at the torus. The torus stands still
# and the sphere light's soft shadow stays put while the view turns.
fps: 24
frames: 1-48
output: out/camera_flyaround_####.png
render: {resolution: [640, 360], samples: 16, seed: 0}
camera:
  position:
    interpolation: catmull-rom
    keys:
      - {frame: 1, value: [14, 0, 4]}
      - {frame: 13, value: [0, 14, 8]}
      - {frame: 25, value: [-14, 0, 11]}
      - {frame: 37, value: [0, -14, 8]}
      - {frame: 48, value: [14, -2, 4]}
  look_at: [0, 0, 2]
  up: [0, 0, 1]
  fov: 40
lights:
  - {type: area, shape: sphere, position: [5, 5, 12], radius: 1.2, intensity: 500, samples: 6}
background: {top: [0.3, 0.45, 0.75], bottom: [0.75, 0.8, 0.88]}
ambient: [0.06, 0.07, 0.08]
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.2, roughness: 0.4}
  floor: {color: [0.72, 0.72, 0.7]}
  floor_dark: {color: [0.42, 0.42, 0.4]}
ground: {height: 0, material: floor, checker: {size: 1, material: floor_dark}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 64}
objects:
  - name: torus
    shape: diamond
    material: clay
    translation: [0, 0, -0.9]
