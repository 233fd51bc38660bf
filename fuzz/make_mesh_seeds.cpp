// Writes the importer messages of the committed meshes (meshes/*) as seeds of fuzz_mesh:
//   make_mesh_seeds OUT_FOLDER MESH...
// Each seed is an option byte (0: metres, z up, everything selected) and the message.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "collision/mesh_io_detail.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: make_mesh_seeds OUT_FOLDER MESH...\n";
    return 2;
  }
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path mesh = argv[i];
    const std::string message = droplet::collision::detail::import_message_in_process(mesh);
    std::ofstream out(std::filesystem::path(argv[1]) / (mesh.filename().string() + ".msg"),
                      std::ios::binary);
    out << '\0' << message;
    if (!out) return 1;
  }
  return 0;
}
