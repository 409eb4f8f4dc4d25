# Textures and image-based light: a vase with a painted glaze (colour and roughness
# maps), a green glass bottle with a paper label (a partial sweep: the label's u runs
# over its 150°), a tiled floor (colour and normal maps), lit by a lat-long HDR studio
# (scenes/textures/studio.exr: a warm key to the right, a cool fill to the left, a rim light). The
# images are made by scenes/textures/make_textures.py; paths are relative to this file.
fps: 24
frames: 1-48
output: out/textures_####.png
render: {resolution: [640, 360], samples: 32, seed: 0}
camera: {position: [5.5, -7.5, 3.6], look_at: [0, 0, 1.1], fov: 36}
environment: {file: textures/studio.exr, rotation: 0, intensity: 0.5, samples: 4}
materials:
  glaze:
    base_color: {texture: textures/glaze.png}
    specular_roughness: {texture: textures/glaze_roughness.png}
    coat_weight: 0.3
  bottle_glass: {base_color: [0, 0, 0], transmission_weight: 1, transmission_color: [0.55, 0.8, 0.5], transmission_depth: 0.6,
                 specular_roughness: 0}
  label: {base_color: {texture: textures/label.png}, specular_weight: 0.2, specular_roughness: 0.6, geometry_thin_walled: true}
  tiles:
    base_color: {texture: textures/tiles.png, uv_scale: 0.5}
    specular_roughness: 0.35
    normal_map: {texture: textures/tiles_normal.png, uv_scale: 0.5, strength: 1}
ground: {height: 0, material: tiles}
shapes:
  vase:
    profile: [[0, 0], [0.55, 0], [0.6, 0.08], [0.95, 0.7], [0.9, 1.3], [0.45, 1.9], [0.42, 2.2], [0.55, 2.4], [0.5, 2.42]]
    smooth: true
  bottle:
    # A closed profile with wall thickness: outside up to the lip, inside back down.
    profile: [[0, 0], [0.5, 0], [0.5, 1.4], [0.2, 1.9], [0.16, 2.5], [0.13, 2.5], [0.13, 1.92], [0.45, 1.42], [0.45, 0.06], [0, 0.06]]
    closed: true
  label:
    # A band just outside the bottle, 150° of it: its u runs over the band, v up it.
    profile: [[0.505, 0.45], [0.505, 1.15]]
    sweep: 150
    segments: 64
objects:
  - name: vase
    shape: vase
    material: glaze
    translation: [-0.9, 0.6, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 48, axis: [0, 0, 1], angle: 90}
  - name: bottle
    shape: bottle
    material: bottle_glass
    translation: [1.1, -0.6, 0]
  - name: label
    shape: label
    material: label
    translation: [1.1, -0.6, 0]
    rotation: {axis: [0, 0, 1], angle: -150}
