// Internals of collision/mesh_io.cpp, for tests: the message the importer child sends back.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "collision/triangle_mesh.h"

namespace droplet::collision::detail {

// Decodes a message from the importer child and returns its number of triangles; throws
// MeshError "<where>: ..." for an error message, and "<where>: the importer sent back
// malformed data (...)" for anything that is not a complete, consistent message.
std::size_t decode_import_message(const std::string& where, const std::string& data);

// What import_mesh does once the child has answered: decode `data`, then select the parts and
// materials, scale, turn, weld, drop degenerate triangles and report (the fuzzer's way in:
// fuzz/fuzz_mesh.cpp; the bytes a crashed or compromised importer could send).
ImportedMesh import_from_message(const std::string& where, const std::string& data,
                                 const MeshImportOptions& options);

// The message the child sends for `path`, made in this process (assimp runs here: for making
// the fuzzer's seeds from known good files only).
std::string import_message_in_process(const std::filesystem::path& path);

}  // namespace droplet::collision::detail
