#include "sim/stl_mesh.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sim {
namespace {

// STL repeats each vertex in every triangle that uses it; the collider does not need them
// shared, so each triangle keeps its own three.
void add_triangle(TriangleMesh& m, const float (&v)[9]) {
  const uint32_t first = uint32_t(m.vertexCount());
  for (float c : v) m.vertices.push_back(double(c));
  for (uint32_t i = 0; i < 3; ++i) m.triangles.push_back(first + i);
}

TriangleMesh read_binary(const std::string& bytes, uint32_t n) {
  TriangleMesh m;
  for (uint32_t t = 0; t < n; ++t) {
    float v[9];
    std::memcpy(v, bytes.data() + 84 + 50 * size_t(t) + 12, sizeof v);  // after the facet normal
    add_triangle(m, v);
  }
  return m;
}

TriangleMesh read_ascii(const std::string& path, const std::string& text) {
  TriangleMesh m;
  std::istringstream in(text);
  std::string word;
  float v[9];
  int k = 0;
  while (in >> word) {
    if (word != "vertex") continue;
    if (!(in >> v[k] >> v[k + 1] >> v[k + 2]))
      throw std::runtime_error(fmt::format("{}: a 'vertex' without three numbers (not an STL file?)", path));
    k += 3;
    if (k == 9) add_triangle(m, v), k = 0;
  }
  if (k != 0) throw std::runtime_error(fmt::format("{}: its vertices do not make whole triangles", path));
  return m;
}

}  // namespace

TriangleMesh load_stl(const std::string& path, const Eigen::Vector3d& scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the STL file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  uint32_t n = 0;
  if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
  TriangleMesh m = bytes.size() >= 84 && bytes.size() == 84 + 50 * size_t(n) ? read_binary(bytes, n) : read_ascii(path, bytes);
  if (m.triangleCount() == 0) throw std::runtime_error(fmt::format("{}: no triangles", path));
  for (size_t i = 0; i < m.vertices.size(); ++i) m.vertices[i] *= scale[int(i % 3)];
  if (scale.prod() < 0)
    for (size_t t = 0; t < m.triangles.size(); t += 3) std::swap(m.triangles[t + 1], m.triangles[t + 2]);
  return m;
}

}  // namespace sim
