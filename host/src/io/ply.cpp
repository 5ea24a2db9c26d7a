#include "io/ply.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "io/atomic_file.hpp"

namespace fringe {

static bool valid_point(const cv::Vec3f &p)
{
	return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// Little-endian float whatever the host's byte order.
static void put_f32(std::string &out, float v)
{
	uint32_t u;
	std::memcpy(&u, &v, 4);
	char b[4] = {static_cast<char>(u), static_cast<char>(u >> 8), static_cast<char>(u >> 16),
		     static_cast<char>(u >> 24)};
	out.append(b, 4);
}

// Shortest text that reads back as the same float (std::to_chars), "nan"
// for NaN (MeshLab, Open3D and numpy all accept it).
static char *put_f32_text(char *p, char *end, float v)
{
	if (std::isnan(v)) {
		std::memcpy(p, "nan", 3);
		return p + 3;
	}
	return std::to_chars(p, end, v).ptr;
}

static char *put_u8_text(char *p, char *end, uint8_t v)
{
	*p++ = ' ';
	return std::to_chars(p, end, static_cast<unsigned>(v)).ptr;
}

Status encode_ply(const cv::Mat &points, const cv::Mat &colour, const cv::Mat &quality,
		  const PlyOptions &opt, std::string &out, size_t *vertices, const cv::Mat &normals)
{
	if (points.empty() || points.type() != CV_32FC3)
		return {Error::BadInput, "point cloud: the points plane is missing or not CV_32FC3"};
	const bool has_colour = !colour.empty();
	if (has_colour && (colour.type() != CV_8UC3 || colour.size() != points.size()))
		return {Error::BadInput, "point cloud: the colour plane is not CV_8UC3 of the points' size"};
	if (opt.quality && (quality.type() != CV_8UC1 || quality.size() != points.size()))
		return {Error::BadInput, "point cloud: quality asked for but the quality plane is not CV_8UC1 of "
					 "the points' size"};
	const bool has_normals = !normals.empty();
	if (has_normals && (normals.type() != CV_32FC3 || normals.size() != points.size()))
		return {Error::BadInput, "point cloud: the normals plane is not CV_32FC3 of the points' size"};
	const int w = points.cols, h = points.rows;
	const bool every = opt.organised && opt.organised_nan; // a vertex per pixel, NaN where invalid
	const bool grid = opt.organised && !opt.organised_nan;  // valid vertices + a range_grid element

	size_t n = 0;
	if (every) {
		n = static_cast<size_t>(w) * static_cast<size_t>(h);
	} else {
		for (int y = 0; y < h; y++) {
			const cv::Vec3f *p = points.ptr<cv::Vec3f>(y);
			for (int x = 0; x < w; x++)
				n += valid_point(p[x]);
		}
	}

	out.clear();
	out += "ply\n";
	out += opt.ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
	out += "comment libfringe point cloud, units mm\n";
	if (opt.organised)
		out += "obj_info num_cols " + std::to_string(w) + "\nobj_info num_rows " + std::to_string(h) + "\n";
	out += "element vertex " + std::to_string(n) + "\n";
	out += "property float x\nproperty float y\nproperty float z\n";
	if (has_normals)
		out += "property float nx\nproperty float ny\nproperty float nz\n";
	if (has_colour)
		out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
	if (opt.quality)
		out += "property float quality\n"; // float: what MeshLab reads as per-vertex quality
	if (grid)
		out += "element range_grid " + std::to_string(size_t(w) * size_t(h)) +
		       "\nproperty list uchar int vertex_indices\n";
	out += "end_header\n";

	const size_t bytes_per = 12 + (has_normals ? 12 : 0) + (has_colour ? 3 : 0) + (opt.quality ? 4 : 0);
	out.reserve(out.size() + n * (opt.ascii ? 48 : bytes_per));
	const float qnan = std::numeric_limits<float>::quiet_NaN();
	uint32_t next_index = 0; // vertex index of the next valid pixel (range grid)
	for (int y = 0; y < h; y++) {
		const cv::Vec3f *p = points.ptr<cv::Vec3f>(y);
		const cv::Vec3b *c = has_colour ? colour.ptr<cv::Vec3b>(y) : nullptr;
		const uint8_t *q = opt.quality ? quality.ptr<uint8_t>(y) : nullptr;
		const cv::Vec3f *nr = has_normals ? normals.ptr<cv::Vec3f>(y) : nullptr;
		for (int x = 0; x < w; x++) {
			bool ok = valid_point(p[x]);
			if (!ok && !every)
				continue;
			cv::Vec3f v = ok ? p[x] : cv::Vec3f(qnan, qnan, qnan);
			cv::Vec3f nv = nr && ok ? nr[x] : cv::Vec3f(0, 0, 0);
			// BGR in memory, red green blue in the file.
			uint8_t rgb[3] = {0, 0, 0};
			if (c && ok) {
				rgb[0] = c[x][2];
				rgb[1] = c[x][1];
				rgb[2] = c[x][0];
			}
			uint8_t qv = q && ok ? q[x] : 0;
			if (opt.ascii) {
				char line[192], *e = line + sizeof line, *wp = line; // 7 floats of <= 16 chars, 3 bytes
				for (int i = 0; i < 3; i++) {
					if (i)
						*wp++ = ' ';
					wp = put_f32_text(wp, e, v[i]);
				}
				for (int i = 0; nr && i < 3; i++) {
					*wp++ = ' ';
					wp = put_f32_text(wp, e, nv[i]);
				}
				if (c)
					for (int i = 0; i < 3; i++)
						wp = put_u8_text(wp, e, rgb[i]);
				if (q) {
					*wp++ = ' ';
					wp = put_f32_text(wp, e, qv / 255.0f);
				}
				*wp++ = '\n';
				out.append(line, static_cast<size_t>(wp - line));
			} else {
				for (int i = 0; i < 3; i++)
					put_f32(out, v[i]);
				for (int i = 0; nr && i < 3; i++)
					put_f32(out, nv[i]);
				if (c)
					out.append(reinterpret_cast<const char *>(rgb), 3);
				if (q)
					put_f32(out, qv / 255.0f);
			}
		}
	}
	// The range grid (Stanford's convention for range scans, read by PCL as
	// an organised cloud): per pixel in row-major order 0 or 1 vertex index.
	for (int y = 0; grid && y < h; y++) {
		const cv::Vec3f *p = points.ptr<cv::Vec3f>(y);
		for (int x = 0; x < w; x++) {
			const bool ok = valid_point(p[x]);
			if (opt.ascii) {
				out += ok ? "1 " + std::to_string(next_index) + "\n" : std::string("0\n");
			} else {
				out += static_cast<char>(ok ? 1 : 0);
				if (ok) {
					const uint32_t u = next_index;
					const char b[4] = {static_cast<char>(u), static_cast<char>(u >> 8),
							   static_cast<char>(u >> 16), static_cast<char>(u >> 24)};
					out.append(b, 4);
				}
			}
			next_index += ok;
		}
	}
	if (vertices)
		*vertices = n;
	return Status::ok();
}

Status write_ply(const std::string &path, const cv::Mat &points, const cv::Mat &colour,
		 const cv::Mat &quality, const PlyOptions &opt, size_t *vertices, const cv::Mat &normals)
{
	std::string bytes;
	Status s = encode_ply(points, colour, quality, opt, bytes, vertices, normals);
	if (!s)
		return s.context(path);
	s = write_atomic_bytes(path, bytes);
	if (!s && s.code() != Error::Output && s.code() != Error::Interrupted)
		s = Status(Error::Output, s.message());
	return s;
}

} // namespace fringe
