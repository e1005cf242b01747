// Emits a robot's kernel library: one header, straight-line kernels spread over a fixed
// number of shards (so the build knows the file names and compiles them in parallel), and
// the composed kernels (Lie group, sensitivities) with the table of all kernels.
#pragma once

#include <map>
#include <string>

#include "codegen/robot_model.hpp"

namespace codegen {

inline constexpr const char* kGeneratorVersion = "0.1.0";

struct Provenance {
  std::string urdf_path, urdf_hash;
  std::string options_path, options_hash;
};

struct LibraryStats {
  std::size_t kernels = 0;
  std::size_t operations = 0;
};

// Relative path -> file contents.
using FileSet = std::map<std::string, std::string>;

FileSet generate_library(const RobotModel& model, const Provenance& provenance, int shards, LibraryStats* stats);

// FNV-1a 64-bit of a file's bytes, as 16 hex digits.
std::string file_hash(const std::string& path);

}  // namespace codegen
