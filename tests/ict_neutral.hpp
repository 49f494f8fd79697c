// The fixture of the tests on the shared faces: ICT-FaceKit's generic neutral (in
// ../shared/data/ict-facekit) in the default atlas, by its own 68 landmark indices. A clone
// without the shared data skips those tests with one message instead of failing.
#pragma once

#include <doctest/doctest.h>

#include <memory>
#include <string>
#include <vector>

#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "test_support.hpp"

namespace furrow::test {

// On the heap, because the locator refers to the mesh.
struct IctNeutral {
  std::string dir;  // the ict-facekit folder, for the other faces beside the neutral
  mesh::Mesh mesh;
  mesh::LandmarkSet truth;  // vertex_indices.json: the 68 points as vertex indices
  std::unique_ptr<mesh::SurfaceLocator> locator;
  std::vector<mesh::SurfacePoint> landmarks;  // every template vertex on the neutral
  mesh::Correspondence atlas;
};

// The neutral in the atlas; null, after a MESSAGE that the calling test case is skipped, when
// the shared ICT-FaceKit folder is absent. Use as
//   const auto ict = test::ict_neutral_or_skip();
//   if (!ict) return;
inline std::unique_ptr<IctNeutral> ict_neutral_or_skip() {
  const std::filesystem::path dir = shared_data_or_skip("ict-facekit");
  if (dir.empty()) return nullptr;
  auto n = std::make_unique<IctNeutral>();
  const mesh::FaceTemplate& t = mesh::default_face_template();
  n->dir = dir.string();
  n->mesh = mesh::read_mesh(n->dir + "/generic_neutral_mesh.obj");
  n->truth = mesh::read_landmarks(n->dir + "/vertex_indices.json", t);
  n->locator = std::make_unique<mesh::SurfaceLocator>(n->mesh);
  n->landmarks = mesh::place_on_surface(n->mesh, *n->locator, t, n->truth, "ICT indices");
  n->atlas = mesh::correspond(n->mesh, t, n->landmarks, "ICT neutral");
  return n;
}

}  // namespace furrow::test
