// The faces and takes the frame tests transfer between (test_transfer.cpp, test_frame_graph.cpp):
// ICT-FaceKit's neutral and mouthSmile_L as the examples, identity000 as the target.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>

#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/sequence_input.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "ict_neutral.hpp"

namespace furrow::test {

// Details of one expression made here: the neutral and the expression baked in the atlas at
// `size`, then extracted.
inline pipeline::DetailMaps details_of(const ops::Target& target,
                                       const mesh::Correspondence& neutral_c,
                                       const mesh::Mesh& expression, const mesh::FaceTemplate& t,
                                       int size) {
  mesh::BakeOptions bo;
  bo.size = size;
  const auto n = mesh::bake(neutral_c, t, bo, "neutral");
  const auto e =
      mesh::bake(mesh::correspond_like(expression, neutral_c, "expression"), t, bo, "expression");
  pipeline::ExtractOptions eo;
  const auto s0 = pipeline::build_scales(target, n.normal, &n.support, eo);
  const auto si = pipeline::build_scales(target, e.normal, &e.support, eo);
  return pipeline::extract_expression(target, s0, si, eo);
}

// ICT's neutral and mouthSmile_L as the examples, identity000 as the target corresponded like
// the neutral: the faces the frame tests transfer between.
struct SmileOntoIdentity {
  std::unique_ptr<IctNeutral> ict;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  mesh::Mesh smile, id0;
  mesh::Correspondence c1;
  // The smile's details extracted at `size` and transferred onto identity000.
  pipeline::TransferSetup setup(const ops::Target& target, int size) const {
    return pipeline::prepare_transfer(
        {&t,
         &ict->mesh,
         &ict->atlas,
         {{"smile", details_of(target, ict->atlas, smile, t, size), "smile.exr", smile}},
         &id0,
         &c1});
  }
};
// Frames 1..count of the smile at weight step * frame.
inline pipeline::LoadedSequence smile_take(int count, float step) {
  pipeline::LoadedSequence take;
  take.sequence.names = {"smile"};
  take.sequence.source = "test";
  for (int f = 1; f <= count; ++f) {
    take.sequence.frames.push_back(f);
    take.sequence.weights.push_back({step * float(f)});
  }
  return take;
}

inline std::unique_ptr<SmileOntoIdentity> smile_onto_identity() {
  auto ict = ict_neutral_or_skip();
  if (!ict) return nullptr;
  auto f = std::make_unique<SmileOntoIdentity>();
  f->smile = mesh::read_mesh(ict->dir + "/mouthSmile_L.obj");
  f->id0 = mesh::read_mesh(ict->dir + "/identity000.obj");
  f->c1 = mesh::correspond_like(f->id0, ict->atlas, "identity000");
  f->ict = std::move(ict);
  return f;
}
inline std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
// Every file of a folder, by name, with its bytes.
inline std::map<std::string, std::string> folder_bytes(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    out[e.path().filename().string()] = file_bytes(e.path());
  return out;
}

}  // namespace furrow::test
