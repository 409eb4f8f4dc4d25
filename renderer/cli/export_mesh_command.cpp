// `spindle export-mesh SCENE --frame F -o scene.obj`: the frame's meshes as OBJ + MTL.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "spindle/error.h"
#include "spindle/geometry/obj_export.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/support/atomic_file.h"

namespace spindle::cli {

int runExportMesh(const ExportMeshArgs& a) {
  namespace fs = std::filesystem;
  std::string ext = fs::path(a.output).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".obj") throw UsageError("export-mesh: -o names an .obj file (got '" + a.output + "')");
  if (!(a.groundSize > 0) || !std::isfinite(a.groundSize)) throw UsageError("--ground-size must be > 0");
  const SceneDesc scene = loadMappedScene(a.scene, a.pathMap, nullptr, LoadLimits{a.maxTriangles});
  checkRenderable(scene);
  const double frame = a.frame ? *a.frame : static_cast<double>(scene.frames.frames.front());
  if (!std::isfinite(frame)) throw UsageError("--frame must be a number");
  const fs::path mtl = fs::path(a.output).replace_extension(".mtl");
  const ObjExport e = exportFrameAsObj(scene, frame, mtl.filename().string(), a.groundSize / 2);
  if (fs::path(a.output).has_parent_path()) {
    std::error_code ec;
    fs::create_directories(fs::path(a.output).parent_path(), ec);
    if (ec) throw UsageError("export-mesh: cannot make the folder of '" + a.output + "': " + ec.message());
  }
  writeTextAtomically(mtl.string(), e.mtl);
  writeTextAtomically(a.output, e.obj);
  std::fprintf(stderr, "export-mesh: frame %g, %d objects, %d vertices, %d triangles -> %s (+ %s)\n", frame, e.objects, e.vertices,
               e.triangles, a.output.c_str(), mtl.filename().c_str());
  return kExitOk;
}

}  // namespace spindle::cli
