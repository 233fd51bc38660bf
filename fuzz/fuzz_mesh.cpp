// libFuzzer harness: mesh import after the importer (collision/mesh_io.cpp). assimp reads a
// file in a forked child that sends the flattened triangles back through a pipe; a crash or a
// hang of assimp is contained there (tests/test_mesh_io.cpp). What this process does with the
// bytes that come back is ours: decode them, select parts and materials, scale, turn to z up,
// check the coordinate range, weld, drop degenerate triangles, count edges and holes. The input
// is those bytes, as a crashed, confused or hostile importer could send them.
// Input: byte 0 picks the options (scale, up axis, a part or material to select), the rest is
// the message. Bad input must end in a MeshError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "collision/mesh_io_detail.h"
#include "collision/triangle_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace droplet::collision;
  MeshImportOptions options;
  const std::uint8_t pick = data[0];
  options.scale = (pick & 3) == 0 ? 1.0 : (pick & 3) == 1 ? 0.001 : (pick & 3) == 2 ? 0.0254 : 1e9;
  options.up_axis = (pick & 4) ? UpAxis::y : UpAxis::z;
  if (pick & 8) options.parts = {"Cube"};
  if (pick & 16) options.materials = {"steel"};
  const std::string message(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const ImportedMesh imported = detail::import_from_message("fuzz.obj", message, options);
    // What import promises: triangles of existing vertices, one part each, finite coordinates
    // within the range, and a report that adds up.
    const TriangleMesh& mesh = imported.mesh;
    if (mesh.triangles.empty() || mesh.part.size() != mesh.triangles.size()) std::abort();
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || std::size_t(t[k]) >= mesh.vertices.size()) std::abort();
    for (const auto& v : mesh.vertices)
      if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxSurfaceCoordinate) std::abort();
    if (imported.report.triangles != mesh.triangles.size()) std::abort();
  } catch (const MeshError&) {
  }
  return 0;
}
