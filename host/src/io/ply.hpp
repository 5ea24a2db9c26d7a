// PLY point clouds (the format MeshLab, Open3D, CloudCompare and PCL read).
//
// Header written (binary little-endian by default, ASCII on request):
//   ply
//   format binary_little_endian 1.0        (or: format ascii 1.0)
//   comment libfringe point cloud, units mm
//   comment organised W H                  (organised mode only)
//   element vertex N
//   property float x                        world frame, mm
//   property float y
//   property float z
//   property uchar red                      surface colour, 0..255 (if colour is given)
//   property uchar green
//   property uchar blue
//   property uchar quality                  modulation U - L, DN (if asked for)
//   end_header
// Default: only valid points (x, y and z finite), in row-major pixel order.
// Organised: every pixel in row-major order (N = W * H), NaN coordinates and
// colour 0 where invalid, so vertex i is pixel (i % W, i / W).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/status.hpp"

namespace fringe {

struct PlyOptions {
	bool ascii = false;     // ASCII instead of binary little-endian
	bool organised = false; // every pixel, NaN where invalid
	bool quality = false;   // add the quality property (needs a quality plane)
};

// Encodes points (CV_32FC3 x, y, z mm, NaN where invalid), colour (CV_8UC3
// BGR, or empty for no colour) and quality (CV_8UC1, or empty) into PLY
// bytes. vertices (optional) receives the number of vertices written.
// Error::BadInput on a wrong type or size.
Status encode_ply(const cv::Mat &points, const cv::Mat &colour, const cv::Mat &quality,
		  const PlyOptions &opt, std::string &out, size_t *vertices = nullptr);

// encode_ply, written atomically to path (Error::Output if it cannot be).
Status write_ply(const std::string &path, const cv::Mat &points, const cv::Mat &colour,
		 const cv::Mat &quality, const PlyOptions &opt, size_t *vertices = nullptr);

} // namespace fringe
