# Materials (OpenPBR Surface's parameters, scenes/README.md "materials"), path-traced: a
# wine glass (a solid of clear glass: a thin stem, a bowl with a wall thickness), a gold
# vase (a smooth conductor: base_color at normal incidence, specular_color at grazing), a
# coated ceramic bowl (a glossy clear coat over a rough blue glaze), and a rough steel
# torus, on a tiled floor under a sky and a soft sphere light. The vase turns and the
# torus tumbles as the frames go, so the reflections slide over them.
fps: 24
frames: 1-24
output: out/materials_####.png
render: {resolution: [640, 360], samples: 128, seed: 0, integrator: path, max_depth: 10, clamp: 8}
camera: {position: [0.5, -9.5, 3.6], look_at: [0.2, 0, 1.15], fov: 38}
lights:
  - {type: area, shape: sphere, position: [-4, -3, 7], radius: 1.2, intensity: 200, color: [1, 0.95, 0.88], samples: 2}
background: {top: [0.3, 0.45, 0.8], bottom: [0.7, 0.7, 0.72]}
materials:
  glass: {transmission_weight: 1, specular_roughness: 0, specular_ior: 1.5, base_color: [1, 1, 1]}
  gold: {base_metalness: 1, base_color: [1.0, 0.77, 0.34], specular_color: [1.0, 0.9, 0.75], specular_roughness: 0.12}
  ceramic: {base_color: [0.12, 0.25, 0.6], base_diffuse_roughness: 0.6, specular_roughness: 0.6,
            coat_weight: 1, coat_roughness: 0.04, coat_ior: 1.5}
  steel: {base_metalness: 1, base_color: [0.62, 0.62, 0.64], specular_color: [0.9, 0.9, 0.95], specular_roughness: 0.45}
  floor: {base_color: [0.7, 0.67, 0.62], specular_roughness: 0.7, specular_weight: 0.4}
  tile: {base_color: [0.25, 0.24, 0.23], specular_roughness: 0.7, specular_weight: 0.4}
ground: {height: 0, material: floor, checker: {size: 0.6, material: tile}}
shapes:
  wine_glass:
    # The glass's section, from the foot's centre round the outside to the rim and back
    # down the inside of the bowl to the axis: a solid of glass 0.03 thick at the rim.
    profile: [[0, 0], [0.62, 0], [0.64, 0.03], [0.3, 0.06], [0.07, 0.12], [0.05, 0.4], [0.05, 0.95],
              [0.12, 1.12], [0.42, 1.3], [0.62, 1.62], [0.66, 2.05], [0.6, 2.5], [0.57, 2.5], [0.625, 2.05],
              [0.585, 1.64], [0.4, 1.34], [0.12, 1.18], [0, 1.16]]
    segments: 128
  vase:
    profile: [[0, 0], [0.55, 0.04], [0.8, 0.5], [0.85, 1.0], [0.55, 1.7], [0.32, 2.1], [0.3, 2.4], [0.42, 2.6]]
    smooth: true
    segments: 128
  bowl:
    profile: [[0, 0.02], [0.45, 0.03], [0.9, 0.2], [1.2, 0.55], [1.3, 0.85]]
    smooth: true
    segments: 128
  torus:
    profile: [[0.55, 0], [0.75, -0.2], [0.95, 0], [0.75, 0.2]]
    closed: true
    smooth: true
    segments: 128
objects:
  - {name: wine_glass, shape: wine_glass, material: glass, translation: [-2.5, -0.4, 0.002]}  # (a hair above the ground: scenes/README.md)
  - name: vase
    shape: vase
    material: gold
    translation: [-0.4, 0.8, 0]
    rotation:
      keys:
        - {frame: 1, axis: [0, 0, 1], angle: 0}
        - {frame: 24, axis: [0, 0, 1], angle: 90}
  - {name: bowl, shape: bowl, material: ceramic, translation: [1.6, -0.6, 0]}
  - name: torus
    shape: torus
    material: steel
    translation: [3.3, 0.9, 0.97]
    rotation:
      keys:
        - {frame: 1, axis: [1, 0, 0], angle: 70}
        - {frame: 24, axis: [0.3, 1, 0], angle: 80}
