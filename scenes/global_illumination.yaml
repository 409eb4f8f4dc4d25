# Global illumination (render.integrator: path). A white vase and a white bowl on a
# terracotta ground under a blue sky, beside a lamp that is itself a surface of
# revolution (an emitting globe on a stand). Light bounces: the ground's colour bleeds
# into the white, the bowl's inside is lit by its own walls, the lamp lights what faces
# it, and the sky lights everything that can see it. The vase turns as the frames go.
fps: 24
frames: 1-24
output: out/global_illumination_####.png
render: {resolution: [640, 360], samples: 64, seed: 0, integrator: path, max_depth: 6, clamp: 20}
camera: {position: [7.5, -9.5, 4.6], look_at: [0, 0, 1.1], fov: 36}
lights:
  - {type: directional, direction: [-0.45, -0.5, -0.75], intensity: 1.6, color: [1, 0.92, 0.8]}
background: {top: [0.25, 0.42, 0.8], bottom: [0.7, 0.75, 0.82]}
materials:
  white: {color: [0.85, 0.85, 0.85], specular: 0.15, roughness: 0.35}
  terracotta: {color: [0.55, 0.24, 0.13]}
  lamp: {color: [1, 1, 1], emission: [9, 7.5, 5]}
  brass: {color: [0.6, 0.45, 0.2], reflectivity: 0.3}
ground: {height: 0, material: terracotta}
shapes:
  vase:
    profile: [[0, 0], [0.8, 0.05], [1.0, 0.7], [0.55, 1.7], [0.35, 2.2], [0.5, 2.7]]
    smooth: true
    segments: 96
  bowl:
    profile: [[0, 0.05], [0.9, 0.12], [1.3, 0.6], [1.45, 1.1]]
    smooth: true
    segments: 96
  globe:
    # A circle of radius 0.5 from pole to pole.
    profile: [[0, -0.5], [0.1913, -0.4619], [0.3536, -0.3536], [0.4619, -0.1913], [0.5, 0], [0.4619, 0.1913], [0.3536, 0.3536], [0.1913, 0.4619], [0, 0.5]]
    smooth: true
    segments: 48
  stand:
    profile: [[0, 0], [0.5, 0], [0.5, 0.08], [0.08, 0.15], [0.06, 1.6], [0, 1.6]]
    segments: 48
objects:
  - name: vase
    shape: vase
    material: white
    translation: [-0.9, 0.6, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 24, axis: [0, 0, 1], angle: 90}
  - name: bowl
    shape: bowl
    material: white
    translation: [1.6, -1.2, 0]
  - name: stand
    shape: stand
    material: brass
    translation: [-2.6, -1.6, 0]
  - name: globe
    shape: globe
    material: lamp
    translation: [-2.6, -1.6, 2.05]
