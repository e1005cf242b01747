// The STL reader against data derived independently of it: every collision mesh of the URDF,
// scaled as its <collision> says, spans the box collision_boxes.yaml gives for its link, and
// encloses a positive volume (its triangles face out, mirrored ones too).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/stl_mesh.hpp"
#include "sim_test_support.hpp"

namespace {

using namespace sim_test;

// Divergence theorem over the triangles: positive when they wind counter-clockwise seen from outside.
double enclosed_volume(const sim::TriangleMesh& m) {
  double six_v = 0;
  for (size_t t = 0; t < m.triangles.size(); t += 3) {
    const auto p = [&](size_t k) { return Eigen::Vector3d(m.vertices.data() + 3 * m.triangles[t + k]); };
    six_v += p(0).dot(p(1).cross(p(2)));
  }
  return six_v / 6;
}

std::string errorOf(const std::string& path) {
  try {
    sim::load_stl(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StlMesh, CollisionMeshesSpanTheirLinksBoxesAndFaceOut) {
  const auto& meshes = inputs().robot.collision_meshes;
  ASSERT_EQ(meshes.size(), 47u);  // collision_boxes.yaml: 47 links are meshes, 5 primitives
  for (const sim::CollisionMesh& cm : meshes) {
    const sim::TriangleMesh m = sim::load_stl(cm.file, cm.scale);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int v = 0; v < m.vertexCount(); ++v) {
      const Eigen::Vector3d p = cm.X_link_mesh * Eigen::Vector3d(m.vertices.data() + 3 * v);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const sim::LinkBox& box = inputs().boxes.links.at(cm.link);
    EXPECT_LT((lo - box.min).cwiseAbs().maxCoeff(), 2e-6) << cm.link;
    EXPECT_LT((hi - box.max).cwiseAbs().maxCoeff(), 2e-6) << cm.link;
    EXPECT_GT(enclosed_volume(m), 0.0) << cm.link << " (" << cm.file << ", scale " << cm.scale.transpose() << ")";
  }
}

TEST(StlMesh, ReadsAsciiAndNamesABrokenFile) {
  const std::string dir = testing::TempDir();
  const std::string good = dir + "/tetrahedron.stl", cut = dir + "/cut.stl";
  // The unit corner tetrahedron, each face counter-clockwise seen from outside.
  const char* faces[4][3] = {{"0 0 0", "0 1 0", "1 0 0"}, {"0 0 0", "1 0 0", "0 0 1"},
                             {"0 0 0", "0 0 1", "0 1 0"}, {"1 0 0", "0 1 0", "0 0 1"}};
  {
    std::ofstream f(good);
    f << "solid tetrahedron\n";
    for (const auto& face : faces) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (const char* v : face) f << "vertex " << v << '\n';
      f << "endloop\nendfacet\n";
    }
    f << "endsolid tetrahedron\n";
  }
  const sim::TriangleMesh m = sim::load_stl(good, Eigen::Vector3d(2, 1, 1));
  EXPECT_EQ(m.triangleCount(), 4);
  EXPECT_NEAR(enclosed_volume(m), 2.0 / 6, 1e-12);
  std::ofstream(cut) << "solid cut\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  EXPECT_NE(errorOf(cut).find(cut), std::string::npos) << errorOf(cut);
  EXPECT_NE(errorOf(dir + "/absent.stl").find("absent.stl"), std::string::npos);
  std::filesystem::remove(good);
  std::filesystem::remove(cut);
}
