// Private to the mesh layer: the CGAL surface mesh and solver that the parameterizations use
// (include only from the .cpp files that run CGAL).
#pragma once

#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

namespace furrow::mesh::cgal {

using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexDescriptor = boost::graph_traits<SurfaceMesh>::vertex_descriptor;
using HalfedgeDescriptor = boost::graph_traits<SurfaceMesh>::halfedge_descriptor;
// A direct sparse LU: the mean value system is not symmetric, and an iterative solve stopped
// short can fold slivers that the exact solution keeps unfolded.
using DirectSolver = CGAL::Eigen_solver_traits<
    Eigen::SparseLU<CGAL::Eigen_sparse_matrix<double>::EigenType, Eigen::COLAMDOrdering<int>>>;

}  // namespace furrow::mesh::cgal
