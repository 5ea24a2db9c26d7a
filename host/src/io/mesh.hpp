// Triangle meshes from the organised point grid (one point per camera pixel),
// for 3-D printing and CAD comparison.
//
// Triangulation: each cell of 2 x 2 neighbouring pixels gives two triangles
// when its four points are valid (split along the shorter diagonal), one
// when three are. A triangle is dropped when one of its edges is longer than
// max_edge_px times the typical point spacing (the median distance between
// valid horizontal neighbours): such an edge spans a depth edge (a step or
// a shadow), not the surface. Invalid pixels (NaN) never get a triangle.
// Faces are wound so that their normal points up (+z, towards the scanner
// above the reference plane). Vertex normals are the area-weighted mean of
// the normals of the faces around the vertex, unit length.
//
// Files:
//   mesh.ply  binary little-endian: vertex x y z (mm), nx ny nz, red green
//             blue (if colour), face list uchar int vertex_indices; only the
//             vertices that some face uses, in row-major pixel order
//   mesh.stl  binary STL: 80-byte header, triangle count, per triangle the
//             facet normal, three vertices (mm) and a zero attribute
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct MeshOptions {
	double max_edge_px = 8; // longest triangle edge, in typical point spacings
};

struct Mesh {
	std::vector<cv::Vec3f> vertices, normals; // mm; unit normals
	std::vector<cv::Vec3b> colours;           // RGB, empty without colour
	std::vector<cv::Vec3i> faces;             // vertex indices, wound counter-clockwise seen from +z
	std::vector<int> pixel;                   // pixel index (y * width + x) of each vertex
	double spacing_mm = 0;                    // the typical point spacing used for the edge test
	size_t dropped = 0;                       // triangles dropped at depth edges
};

// points: CV_32FC3 (mm, NaN invalid); colour: CV_8UC3 BGR or empty.
// Error::NoFringes when no triangle can be made.
Status make_mesh(const cv::Mat &points, const cv::Mat &colour, const MeshOptions &opt, Mesh &out);

// Per-pixel unit normals (CV_32FC3) of the organised grid, from the mesh's
// vertex normals; 0 where a pixel has no triangle.
cv::Mat pixel_normals(const Mesh &m, int width, int height);

// The files, in memory and written atomically (Error::Output).
std::string encode_mesh_ply(const Mesh &m);
std::string encode_mesh_stl(const Mesh &m);
Status write_mesh(const std::string &ply_path, const std::string &stl_path, const Mesh &m);

} // namespace fringe
