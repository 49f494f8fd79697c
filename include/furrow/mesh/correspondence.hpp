// Bringing a face into the template's atlas (docs/method.md 1.1-1.3). The face region (the
// connected piece that carries the landmarks, cropped near them) is laid flat onto a disk
// (CGAL, mean value coordinates); the template's edges are traced as straight segments between
// the landmarks there, which cannot cross while every template triangle keeps its orientation,
// and the face is cut along them exactly (a constrained triangulation holding every mesh edge
// and every segment; CGAL). Each patch is then parameterized with a fixed border onto its atlas
// polygon (border by arc length along each template edge, interior by mean value coordinates).
// Afterwards every vertex of the face region has an atlas UV, and the same atlas UV on two faces
// marks corresponding points.
//
// A face of the same topology as one already in the atlas (registered meshes, blendshapes)
// takes that face's per-vertex atlas UVs: no cutting, no solve.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::mesh {

struct CorrespondOptions {
  // Keep input triangles within this multiple of a landmark's longest template edge (a head's
  // back, neck and sockets stay out of the flattening).
  double keep_radius = 0.8;
  // Keep a result that check_correspondence finds broken (its findings go to
  // CorrespondReport::problems) instead of refusing it.
  bool force = false;
  // Where the first tracing is broken and the mesh closes its mouth (a mouth bag, the inside of
  // a closed head), trace again with what lies behind the lips cut away (the inner-lip points
  // moved onto the cut's edge), and keep that when it passes.
  bool cut_closed_openings = true;
};

struct PatchReport {
  std::size_t triangles = 0;
  std::size_t flipped = 0;    // triangles whose atlas image is reversed or degenerate
  std::size_t collapsed = 0;  // unfolded, but flat onto a traced edge in the atlas (no area)
  double l2_stretch = 1;      // Sander et al. 2001, normalized so that 1 is isometric up to scale
  double max_anisotropy = 1;  // the largest ratio of a triangle's singular values
  bool uniform_weights = false;  // solved with Tutte's weights (mean value ones folded a needle)
};

struct CorrespondReport {
  std::size_t region_triangles = 0;  // input triangles kept around the face
  std::size_t closed_holes = 0;      // holes of the region closed to make it a disk
  // Openings the mesh closed (a mouth bag, the inside of a closed head), their enclosed surface
  // cut away before the second tracing: the opening and the triangles cut.
  std::vector<std::pair<std::string, std::size_t>> pockets_cut;
  std::size_t faces_in_atlas = 0, faces_dropped = 0;  // dropped: outside the chart or in openings
  std::size_t flipped = 0;
  bool flipped_orientation = false;  // the mesh's winding faced inwards
  std::vector<PatchReport> patches;
  // Template patches on the atlas's outer border that the face does not reach (a forehead cut
  // short): left out of the atlas, their texels uncovered. An inner patch is never missing.
  std::vector<std::size_t> missing_patches;
  // What check_correspondence found wrong, kept with `force` (empty when it passed), and what it
  // warns about (mesh/correspondence_check.hpp).
  std::vector<std::string> problems, warnings;
  // Where correspond()'s time went, stage by stage (seconds): the face region, the flattening,
  // the cut along the template, the patches' parameterization, the check.
  std::vector<std::pair<std::string, double>> stages;
};

struct Correspondence {
  // The working mesh: the face region cut along the template, with the face's own UVs per
  // corner when it has them.
  Mesh mesh;
  std::vector<std::int64_t>
      input_triangle;  // per working triangle: the input triangle it lies in, or -1
  std::size_t input_vertices = 0;
  std::vector<std::int64_t> input_vertex;  // per working vertex: the input vertex it is, or -1
  // Per working vertex: the input vertices it is made of, with weights summing to 1 (a point
  // inside an input triangle: its corners). A face of the same topology rebuilds the working
  // mesh from them exactly, and smooth normals interpolate through them.
  std::vector<std::vector<std::pair<std::uint32_t, double>>> vertex_weights;
  std::vector<Vec3> vertex_normal;  // per working vertex: the input's smooth normal there
  std::vector<Vec2> atlas_uv;       // per working vertex (meaningful where in_atlas)
  std::vector<std::uint8_t> in_atlas;
  std::vector<int> triangle_patch;  // per working triangle: its patch, or -1 (not in the atlas)
  std::vector<std::int64_t> landmark_vertex;  // per template vertex: its working vertex
  // The input's triangles (topology_hash): a face of the same vertex count but other
  // triangles or its vertices in another order is not of this topology. "" where unknown (a
  // correspondence file written before furrow recorded it).
  std::string input_topology;
  CorrespondReport report;

  // The face region as a mesh whose UVs are the atlas UVs (only triangles in the atlas).
  Mesh atlas_mesh() const;
  // Per input vertex: its atlas UV, valid where input_in_atlas().
  std::vector<Vec2> input_uv() const;
  std::vector<std::uint8_t> input_in_atlas() const;
};

// SHA-256 (hex) of a mesh's topology: per source polygon (Mesh::triangle_polygon; else per
// triangle), in order, its vertex indices. What a correspondence records of its input; it does
// not depend on how quads were split.
std::string topology_hash(const Mesh& mesh);

// Throws InputError naming `what` when a template edge cannot be traced, a patch's paths do
// not enclose a disk, or the parameterization fails.
Correspondence correspond(const Mesh& face, const FaceTemplate& t,
                          const std::vector<SurfacePoint>& landmarks, const std::string& what,
                          const CorrespondOptions& options = {});

// The fast path: `face` has the topology of `reference`'s input (blendshapes, registered
// scans): the reference's working mesh is rebuilt on it from the vertex weights, with the same
// atlas UVs and patches. Throws InputError naming `what` when the vertex counts differ.
Correspondence correspond_like(const Mesh& face, const Correspondence& reference,
                               const std::string& what);

// A face whose own per-vertex UVs are the atlas (`input_uv`, valid where `valid`): its working
// mesh is its own triangles that lie in the atlas.
Correspondence correspond_by_uvs(const Mesh& face, const FaceTemplate& t,
                                 const std::vector<Vec2>& input_uv,
                                 const std::vector<std::uint8_t>& valid, const std::string& what);

// A face of disk topology (one piece, one border once holes are closed) laid flat, as the
// correspondence does before tracing: least squares conformal, or mean value coordinates onto
// a circle where that would fold. Per vertex of `face`, in [-1, 1]^2 (vertices on no triangle
// get (0, 0)); `conformal` tells which map was used. Throws InputError naming `what` otherwise.
std::vector<Vec2> flatten_disk(const Mesh& face, const std::string& what,
                               bool* conformal = nullptr);

// Where atlas point `uv` lies on a face in the atlas: the working triangle and barycentric
// coordinates (triangle -1 when no triangle covers it), found through a uniform grid.
class AtlasLocator {
 public:
  explicit AtlasLocator(const Correspondence& c, int grid = 256);
  // Nearest covering triangle; within `tolerance` (atlas units) of a triangle counts as on it.
  bool locate(const Vec2& uv, std::uint32_t& triangle, std::array<double, 3>& bary,
              double tolerance = 1e-6) const;
  Vec3 position(std::uint32_t triangle, const std::array<double, 3>& bary) const;

 private:
  const Correspondence* m_c;
  int m_grid;
  std::vector<std::vector<std::uint32_t>> m_cells;
};

// Saving a correspondence (JSON, docs/templates.md): per input vertex its atlas UV, patch and
// barycentric coordinates in the patch; the working mesh (triangles, vertex weights, atlas UVs,
// patches, own UVs per corner); the report.
void write_correspondence(const std::string& path, const Correspondence& c, const FaceTemplate& t,
                          const std::string& mesh_path);
// Reads it back for `face` (the mesh it was made from, or one of the same topology), through
// correspond_like.
Correspondence read_correspondence(const std::string& path, const Mesh& face,
                                   const FaceTemplate& t);

}  // namespace furrow::mesh
