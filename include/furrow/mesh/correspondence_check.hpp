// Whether a correspondence is broken (docs/templates.md "Checks"): measures that a good face
// keeps within bounds and a misplaced landmark breaks (a lip patch that takes in the mouth's
// inside, a lid patch over the eye). mesh::correspond runs it on every face it traces, refuses a
// broken result unless told to keep it (CorrespondOptions::force, `--force`) and reports the
// warnings (CorrespondReport::warnings): a few flipped triangles.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/correspondence.hpp"

namespace furrow::mesh {

struct CorrespondCheckBounds {
  // Refused (the result is broken beyond doubt):
  // Sander's L2 stretch of a patch's atlas map (1: isometric up to scale); every good face
  // tried stays within 4.2, a lip patch that takes in the mouth's inside reaches 7 to 27.
  double l2_stretch = 6.0;
  // Flipped triangles in a patch's atlas image beyond this many, or this share of its
  // triangles, whichever is more (rounding next to a cut can flip one or two on a good face,
  // and does so on one compiler and not another; a broken lip patch flips dozens). Fewer are
  // warned about.
  std::size_t flipped = 4;
  double flipped_share = 0.01;

  // A patch's surface against the flat polygon its corner landmarks span: a curved nose or lip
  // stays within 10 on the ICT-FaceKit faces; the thin bands under Lee Perry-Smith's lower lids
  // reach 29 (they take in the fold under the lid; masked). A patch that swallows the mouth's
  // inside reaches 54 to 152 (Lee Perry-Smith's upper lip before its closed mouth was cut open).
  double area_ratio = 40.0;
  // The share of a patch's atlas area on triangles that close a hole of the cropped face (an
  // opening: the mouth, an eye, a hole in a scan): a patch across an opening. Good faces reach
  // 0.28 (ICT-FaceKit's frowns); a lip patch across the mouth 0.48 to 0.7.
  double opening_share = 0.45;
  // The surface in the atlas against all patches' landmark polygons together (good faces:
  // 1.03 to 1.28; Lee Perry-Smith with the inside of its closed head: 1.62).
  double region_area_ratio = 1.4;
};

struct PatchCheck {
  double area = 0;           // surface in the patch
  double landmark_area = 0;  // the flat polygon of its corner landmarks
  double area_ratio = 1;     // area / landmark_area
  double opening_share = 0;  // of area, on triangles that close a hole
  std::size_t flipped = 0, triangles = 0;
  double l2_stretch = 1;
};

struct CorrespondCheck {
  std::vector<PatchCheck> patches;  // per template patch (zero area where missing)
  double region_area_ratio = 1;
  // One line per finding, naming the patch, the measure, its value and its bound: problems
  // break the correspondence, warnings are reported beside it.
  std::vector<std::string> problems, warnings;
  bool passed() const { return problems.empty(); }
};

// "patch P (region: its corner names)", as every correspondence message names a patch.
std::string patch_label(const FaceTemplate& t, std::size_t p);

CorrespondCheck check_correspondence(const Correspondence& c, const FaceTemplate& t,
                                     const CorrespondCheckBounds& bounds = {});

}  // namespace furrow::mesh
