// Internals of collision/mesh_io.cpp, for tests: the message the importer child sends back.
#pragma once

#include <cstddef>
#include <string>

namespace droplet::collision::detail {

// Decodes a message from the importer child and returns its number of triangles; throws
// MeshError "<where>: ..." for an error message, and "<where>: the importer sent back
// malformed data (...)" for anything that is not a complete, consistent message.
std::size_t decode_import_message(const std::string& where, const std::string& data);

}  // namespace droplet::collision::detail
