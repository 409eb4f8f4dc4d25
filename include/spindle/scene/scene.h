#pragma once
/// SceneDesc: the scene file as plain data, every value with its source position.
/// Made by the loader (scene_loader.h); render-ready objects are built from it elsewhere.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <map>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "spindle/error.h"
#include "spindle/scene/cryptomatte.h"
#include "spindle/scene/passes.h"
#include "spindle/scene/rotation.h"

namespace spindle {

/// AxisAngle: every key `axis` + `angle` about one axis, the angle linear in time (any
/// number of turns; slerp wherever consecutive keys are under 180° apart).
enum class RotationInterpolation { Slerp, Nlerp, Step, Squad, Euler, AxisAngle };
enum class VectorInterpolation { Linear, Step, CatmullRom };

/// One orientation key. Every form the user may write becomes `q` in the loader;
/// `euler`/`order` are kept for the `euler` interpolation mode only.
struct RotationKey {
  double time = 0;  ///< seconds
  glm::dquat q{1, 0, 0, 0};
  std::optional<glm::dvec3> eulerRadians;
  EulerOrder order = EulerOrder::XYZ;
  /// The key as written in `axis` + `angle` form: the unit axis, and the angle in radians
  /// (any number of turns: what interpolation axis_angle follows).
  std::optional<glm::dvec3> axis;
  double angleRadians = 0;
  SourceLoc loc;
};

struct RotationTrack {
  RotationInterpolation interpolation = RotationInterpolation::Slerp;
  /// squad with clamped controls: a key equal to a neighbour (as an orientation) is its
  /// own control, so that two equal keys hold exactly between them.
  bool clamp = false;
  std::vector<RotationKey> keys;  ///< strictly increasing time; empty = identity
};

struct VectorKey {
  double time = 0;  ///< seconds
  glm::dvec3 value{0};
  SourceLoc loc;
};

struct VectorTrack {
  VectorInterpolation interpolation = VectorInterpolation::Linear;
  /// catmull-rom with clamped tangents: flat at a key whose neighbour is equal, or that
  /// is a turning point, per component, so that equal keys hold and no key is overshot.
  bool clamp = false;
  std::vector<VectorKey> keys;  ///< strictly increasing time; empty = `fallback`
  glm::dvec3 fallback{0};
};

/// A keyed number (the camera's fov and lens): a vector track whose keys and fallback
/// carry the value in x, so that numbers interpolate exactly as vectors do.
struct ScalarTrack {
  VectorTrack track;
  explicit ScalarTrack(double value = 0) { track.fallback = glm::dvec3(value, 0, 0); }
  bool animated() const { return track.keys.size() > 1; }
};

/// A look-at camera's roll resolved on a fixed time grid t0 + k·step: the sign of
/// right = ±(forward × up) is carried along the grid once, so that the roll at any time
/// is the same whichever frames a process renders (animation.h, buildCameraRoll). Only
/// what the tracks cannot give again is kept: where the sign changes, and the few grid
/// points at the pole or where position meets look_at. The loader fills it.
struct CameraRoll {
  double fps = 0;     ///< the rate it was built for (0: not built)
  double t0 = 0, step = 1;
  size_t points = 0;  ///< grid points
  std::vector<size_t> signChanges;         ///< grid points from which the sign is the other one
  std::map<size_t, glm::dvec3> poleRight;  ///< right where forward × up vanishes
  std::map<size_t, glm::dvec3> heldForward;  ///< the last view direction where there is none
  /// The leading grid points whose up lies along the view with no roll before them to
  /// carry: their right vector is the fallback's, view × y (view × x within 26° of ±y).
  /// All of them for a camera that never leaves such an up.
  size_t fallbackPoints = 0;
};

struct CameraDesc {
  VectorTrack position;
  VectorTrack lookAt;                  ///< used unless `orientation` has keys
  RotationTrack orientation;           ///< identity looks along +y with +z up
  bool useOrientation = false;
  VectorTrack up;                      ///< a look-at camera's up; fallback (0, 0, 1)
  ScalarTrack fov{40};                 ///< vertical field of view, degrees
  /// Depth of field: the radius of a thin lens (0: a pinhole) and the distance, along the
  /// view, of the plane in focus (none: the distance to look_at at each time).
  ScalarTrack apertureRadius{0};
  std::optional<ScalarTrack> focusDistance;
  CameraDesc() { up.fallback = glm::dvec3(0, 0, 1); }
  SourceLoc loc;
  CameraRoll roll;                     ///< derived: buildCameraRoll(*this, fps)
};

enum class LightType { Point, Directional, Area };
enum class AreaShape { Rectangle, Sphere };

struct LightDesc {
  LightType type = LightType::Point;
  AreaShape shape = AreaShape::Rectangle;
  glm::dvec3 position{0};
  glm::dvec3 direction{0, 0, -1};  ///< directional: the way the light travels; area rectangle: facing
  glm::dvec3 color{1};
  double intensity = 1;            ///< point/area: W/sr-like intensity; directional: irradiance
  glm::dvec2 size{1, 1};           ///< rectangle width, height
  double radius = 0.5;             ///< sphere
  int samples = 8;                 ///< shadow rays per shading point for area lights
  SourceLoc loc;
};

/// A material: OpenPBR Surface's parameters, by their names there (scenes/README.md,
/// "Materials"). The keys of Spindle's first materials (color, specular, roughness,
/// reflectivity, emission) are read onto these by the rule documented there.
/// How a texture's (u, v) beyond [0, 1] reads it: repeats, its edge, black, mirrored.
enum class TextureWrap { Periodic, Clamp, Black, Mirror };
/// How a texture's values are read: `auto` takes 8- and 16-bit colour images as sRGB,
/// float images and every scalar parameter as linear.
enum class TextureColorspace { Auto, Srgb, Linear };

/// An image map: `{texture: FILE, uv_scale, uv_offset, uv_rotation, wrap, colorspace}`
/// (scenes/README.md, "Textures"). The lookup point is R(rotation) · (u·su, v·sv) +
/// offset, with (u, v) the surface's coordinates (docs/conventions.md, "Texture
/// coordinates").
struct TextureDesc {
  std::string path;  ///< as written (then through --path-map); relative: to the scene file's folder
  glm::dvec2 uvScale{1, 1}, uvOffset{0, 0};
  double uvRotation = 0;  ///< degrees, counter-clockwise
  TextureWrap wrap = TextureWrap::Periodic;
  TextureColorspace colorspace = TextureColorspace::Auto;
  /// A path with a frame token ('#' run, %04d) follows the frame: frame N reads the file
  /// of number N + frameOffset (an animated texture).
  bool animated = false;
  int frameOffset = 0;
  SourceLoc loc;  ///< the texture key's value (the file's name)
};

/// The material parameters a texture may drive (OpenPBR's names; the first materials'
/// keys map onto them).
enum class MaterialParam {
  BaseWeight, BaseColor, BaseMetalness, BaseDiffuseRoughness, SpecularWeight, SpecularColor, SpecularRoughness, SpecularIor,
  TransmissionWeight, TransmissionColor, CoatWeight, CoatColor, CoatRoughness, CoatIor, Count
};
/// Its scene key, and whether it is a colour (else a scalar).
const char* materialParamKey(MaterialParam p);
bool materialParamIsColor(MaterialParam p);

struct MaterialTexture {
  MaterialParam param = MaterialParam::BaseColor;
  TextureDesc texture;
};

struct MaterialDesc {
  std::string name;
  std::vector<MaterialTexture> textures;  ///< parameters given as `{texture: ...}`, in the file's order
  /// normal_map: {texture, strength} (tangent space, OpenGL's +y up); bump: {texture, height}.
  std::optional<TextureDesc> normalMap, bumpMap;
  double normalStrength = 1, bumpHeight = 0.01;
  double baseWeight = 1;
  glm::dvec3 baseColor{0.8};
  double baseMetalness = 0;
  double baseDiffuseRoughness = 0;
  double specularWeight = 1;
  glm::dvec3 specularColor{1};
  double specularRoughness = 0.3;
  double specularIor = 1.5;
  double transmissionWeight = 0;
  glm::dvec3 transmissionColor{1};
  double transmissionDepth = 0;  ///< 0: transmission_color tints at the surface
  double coatWeight = 0;
  glm::dvec3 coatColor{1};
  double coatRoughness = 0;
  double coatIor = 1.6;
  double emissionLuminance = 0;  ///< emitted radiance = luminance · colour (scene radiance units)
  glm::dvec3 emissionColor{1};
  bool thinWalled = false;
  double geometryOpacity = 1;  ///< the surface is there with this chance (a cut-out); 1: solid
  SourceLoc loc;

  glm::dvec3 emission() const { return emissionLuminance * emissionColor; }
};

struct ShapeDesc {
  std::string name;
  std::vector<glm::dvec2> profile;  ///< (r, z) points, r >= 0
  bool closed = false;
  bool smooth = false;        ///< Catmull-Rom curve through the points
  double sweepDegrees = 360;  ///< (0, 360]
  int segments = 0;           ///< 0 = derived from `tolerance`
  double tolerance = 0;       ///< chordal tolerance in scene units; 0 = 0.2% of the profile's size
  /// meshTriangles (profile.h), counted once by the loader; 0 when the shape was made
  /// in code: whoever needs it counts it then.
  std::uint64_t triangles = 0;
  SourceLoc loc;
};

struct ObjectDesc {
  std::string name;
  int shape = -1;     ///< index into SceneDesc::shapes
  int material = -1;  ///< index into SceneDesc::materials
  RotationTrack rotation;
  VectorTrack translation;
  VectorTrack scale;  ///< fallback (1,1,1)
  glm::dvec3 pivot{0};  ///< the object-space point that rotation and scale keep fixed
  SourceLoc loc;
};

struct GroundDesc {
  bool enabled = false;
  double height = 0;
  int material = -1;
  int checkerMaterial = -1;  ///< second material of the checker, -1 = none
  double checkerSize = 1;
};

struct BackgroundDesc {
  glm::dvec3 top{0.60, 0.70, 0.85};     ///< colour looking straight up
  glm::dvec3 bottom{0.60, 0.70, 0.85};  ///< colour looking at the horizon and below
};

/// environment: a lat-long (equirectangular) map of the light from far away, z up: the
/// centre column faces +x, the left edge is longitude +180°, the top row latitude +90°
/// (as Blender reads one); radiance = map × intensity; turned by `rotation` about +z.
struct EnvironmentDesc {
  bool enabled = false;
  std::string path;  ///< as TextureDesc::path
  double rotation = 0;  ///< degrees, counter-clockwise about +z
  double intensity = 1;
  int samples = 4;      ///< under `direct`: light samples per shading point
  TextureColorspace colorspace = TextureColorspace::Auto;  ///< auto: an 8- or 16-bit image is sRGB, a float one linear
  bool animated = false;  ///< as TextureDesc's: a frame token in the path
  int frameOffset = 0;
  SourceLoc loc;        ///< the file's
};

enum class ExrPixelType { Half, Float };

/// render.exr.parts: one part for every channel, or the colour (part `rgba`, at the
/// file's compression) and the data (part `data`: passes, Cryptomatte, always ZIP, so
/// lossless whatever the colour's compression). Auto: single while the compression is
/// lossless, multi otherwise (exrLossless).
enum class ExrParts { Auto, Single, Multi };

/// Whether OpenEXR's compression `name` keeps every value (none, rle, zips, zip, piz).
inline bool exrLossless(const std::string& name) {
  return name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz";
}

/// Where the shutter of frame f opens: centred on f, from f, or ending at f.
enum class ShutterPosition { Center, Start, End };

/// render.motion_blur: the shutter is open for `shutter` frames (0 < S <= 2).
struct MotionBlurSettings {
  double shutter = 0.5;
  ShutterPosition position = ShutterPosition::Center;
  SourceLoc loc;
  /// The frame times [open, close] the shutter of `frame` spans.
  double openAt(double frame) const {
    return position == ShutterPosition::Center ? frame - shutter / 2 : position == ShutterPosition::Start ? frame : frame - shutter;
  }
  double closeAt(double frame) const { return openAt(frame) + shutter; }
};

/// render.color: the working colour space the scene's colours and the EXR's are in, and
/// (with an OpenColorIO config) the display, view and look a PNG is shown through.
/// Without a config: the built-in lin_rec709_scene, and PNG by the sRGB curve.
struct ColorSettings {
  std::string config;      ///< the .ocio file as written (--path-map maps it); empty: none
  std::string configPath;  ///< ... as read: relative to the scene file's folder unless absolute
  std::string workingSpace = "lin_rec709_scene";  ///< with a config and none given: empty until checkColorSettings names its scene_linear role
  std::string display, view, look;  ///< empty: the config's default display, its default view; no look
  int configLine = 0, configCol = 0;  ///< where `config` is written (0: not)
  int spaceLine = 0, spaceCol = 0, displayLine = 0, displayCol = 0, viewLine = 0, viewCol = 0, lookLine = 0, lookCol = 0;
  bool any() const { return !config.empty(); }
};

/// One of render.exr.attributes: the user's own header attribute (EXR only).
struct ExrUserAttribute {
  enum class Kind { Int, Float, String };
  std::string name;
  Kind kind = Kind::String;
  double number = 0;  ///< Int, Float
  std::string text;   ///< String
};

/// render.cryptomatte: ID mattes by name (cryptomatte.h), `levels` ranks per pixel
/// (levels / 2 RGBA channel sets per layer), in every EXR the run writes.
struct CryptomatteSettings {
  bool object = false, material = false;  ///< the layers: CryptoObject, CryptoMaterial
  int levels = 6;
  bool any() const { return object || material; }
  bool has(CryptomatteKind k) const { return k == CryptomatteKind::Object ? object : material; }
};

/// render.integrator: `direct` (lights, shadows and mirrors; `ambient` stands in for
/// bounced light) or `path` (unidirectional path tracing: light bounces between surfaces).
enum class Integrator { Direct, Path };
/// render.light_sampling, under `path`: how light sources are found. `mis` (default)
/// combines light sampling and BSDF sampling by multiple importance sampling; `light`
/// and `bsdf` use one of them alone (the same image in expectation, noisier: a check on
/// the estimators, and a way to see which one a scene's noise comes from).
enum class LightSampling { Mis, Light, Bsdf };

struct RenderSettings {
  int width = 640;
  int height = 360;
  int samples = 16;
  std::uint64_t seed = 0;
  /// direct: mirror bounces (0-16, default 2); path: scattering events after the camera
  /// hit, as Cycles' max bounces (0-64, default 8; 0 is direct light only).
  int maxDepth = 4;
  Integrator integrator = Integrator::Direct;
  LightSampling lightSampling = LightSampling::Mis;
  /// render.clamp, under `path`: a sample's light from the second bounce on is scaled
  /// down so that its largest channel is at most this (Cycles' "clamp indirect"); 0: off.
  double clamp = 0;
  PassSet passes;  ///< render.passes: the extra channels (passes.h)
  CryptomatteSettings cryptomatte;
  ColorSettings color;
  /// render.noise_threshold: adaptive sampling, a pixel stops once its error estimate is
  /// under this (Cycles' convention); 0: every pixel takes `samples`.
  double noiseThreshold = 0;
  int minSamples = 0;  ///< render.min_samples: before a pixel may stop; 0: samples / 8, at least 4
  std::optional<MotionBlurSettings> motionBlur;  ///< none: every frame an instant
  ExrPixelType exrPixelType = ExrPixelType::Half;
  std::string exrCompression = "zip";
  int exrZipLevel = 0;  ///< zlib level 1-9 for zip/zips; 0 = the library's default (4)
  ExrParts exrParts = ExrParts::Auto;
  std::vector<ExrUserAttribute> exrAttributes;  ///< render.exr.attributes, in the file's order
  /// render.depth.sky: the depth pass's value where no surface is (default +inf).
  double depthSky = std::numeric_limits<double>::infinity();
  /// Whether a frame with data channels is written as two parts (ExrParts).
  bool exrMultiPart() const { return exrParts == ExrParts::Multi || (exrParts == ExrParts::Auto && !exrLossless(exrCompression)); }
  int pngBitDepth = 8;
  bool pngAlpha = true;  ///< false: RGB only (a transparent film's RGB is then over black)
  /// render.film.transparent: false (default), every pixel opaque (A = 1) with the sky in
  /// RGB; true, camera rays that reach the sky add nothing (RGB 0) and A is the coverage by
  /// geometry, RGB premultiplied by it (mirrors still reflect the sky).
  bool filmTransparent = false;
};

struct FrameRange {
  std::vector<int> frames;  ///< the scene's default frame list
  std::string spec;
};

struct SceneDesc {
  std::string file;         ///< path as given
  std::uint64_t contentHash = 0;  ///< FNV-1a of the file bytes (EXR metadata)
  double fps = 24;
  FrameRange frames;
  std::string output = "out/frame_####.exr";
  SourceLoc outputLoc;      ///< where `output` was written (the file, when it was not)
  RenderSettings render;
  CameraDesc camera;
  std::vector<LightDesc> lights;
  std::vector<MaterialDesc> materials;
  std::vector<ShapeDesc> shapes;
  std::vector<ObjectDesc> objects;
  GroundDesc ground;
  BackgroundDesc background;
  EnvironmentDesc environment;  ///< in place of `background` when enabled
  glm::dvec3 ambient{0};  ///< constant light from everywhere, unshadowed (0: physically plain direct light)
  /// What the scene asks for that it will not get, "file:line:col: message" each (the
  /// commands print them as warnings; the scene is still valid).
  std::vector<std::string> warnings;

  /// Seconds at `frame`: (frame - 1) / fps, fresh for every frame so chunks agree.
  double timeOfFrame(double frame) const { return (frame - 1.0) / fps; }
};

}  // namespace spindle
