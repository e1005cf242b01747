// Triangle meshes from STL files (binary or ASCII), for ODE's trimesh collision geometry.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace sim {

struct TriangleMesh {
  std::vector<double> vertices;     // x, y, z per vertex (m)
  std::vector<uint32_t> triangles;  // three vertex indices per triangle, counter-clockwise seen from outside
  int vertexCount() const { return int(vertices.size() / 3); }
  int triangleCount() const { return int(triangles.size() / 3); }
};

// Reads path (a binary file is one whose size is 84 + 50 per triangle; any other is read as ASCII)
// and scales its vertices; a scale that mirrors (negative product) reverses every triangle's
// winding so that the normals still point out. Throws std::runtime_error naming the file.
TriangleMesh load_stl(const std::string& path, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace sim
