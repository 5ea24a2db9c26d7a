// PLY point clouds (the format MeshLab, Open3D, CloudCompare and PCL read).
//
// Header written (binary little-endian by default, ASCII on request):
//   ply
//   format binary_little_endian 1.0        (or: format ascii 1.0)
//   comment libfringe point cloud, units mm
//   obj_info num_cols W                    (organised only)
//   obj_info num_rows H
//   element vertex N
//   property float x                        world frame, mm
//   property float y
//   property float z
//   property float nx                       unit normal (if normals are given; 0 0 0 unknown)
//   property float ny
//   property float nz
//   property uchar red                      surface colour, 0..255 (if colour is given)
//   property uchar green
//   property uchar blue
//   property float quality                  0..1, the confidence plane / 255 (if asked for; float, as MeshLab reads it)
//   element range_grid W*H                  (organised only)
//   property list uchar int vertex_indices
//   end_header
// Default: only valid points (x, y and z finite), in row-major pixel order.
// Organised: the Stanford range-grid convention (the Stanford 3D Scanning
// Repository's range scans; PCL's PLY reader turns it into an organised
// W x H cloud): the valid points as above, then one range_grid entry per
// pixel in row-major order listing 0 vertices (invalid) or 1 (its index).
// Readers that do not know range_grid (MeshLab, Open3D, trimesh) see the
// valid points, no NaN. organised_nan instead writes every pixel as a vertex
// (N = W * H, NaN coordinates and colour 0 where invalid; vertex i is pixel
// (i % W, i / W)) with the same obj_info lines.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct PlyOptions {
	bool ascii = false;     // ASCII instead of binary little-endian
	bool organised = false; // the pixel grid: range_grid element (see above)
	bool organised_nan = false; // with organised: every pixel a vertex, NaN where invalid
	bool quality = false;   // add the quality property (needs a quality plane)
};

// Encodes points (CV_32FC3 x, y, z mm, NaN where invalid), colour (CV_8UC3
// BGR, or empty for no colour), quality (CV_8UC1, or empty) and normals
// (CV_32FC3 unit normals, or empty) into PLY bytes. vertices (optional)
// receives the number of vertices written. Error::BadInput on a wrong type
// or size.
Status encode_ply(const cv::Mat &points, const cv::Mat &colour, const cv::Mat &quality,
		  const PlyOptions &opt, std::string &out, size_t *vertices = nullptr,
		  const cv::Mat &normals = cv::Mat());

// encode_ply, written atomically to path (Error::Output if it cannot be).
Status write_ply(const std::string &path, const cv::Mat &points, const cv::Mat &colour,
		 const cv::Mat &quality, const PlyOptions &opt, size_t *vertices = nullptr,
		 const cv::Mat &normals = cv::Mat());

} // namespace fringe
