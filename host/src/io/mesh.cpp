#include "io/mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "io/atomic_file.hpp"

namespace fringe {
namespace {

bool finite3(const cv::Vec3f &p)
{
	return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

double dist(const cv::Vec3f &a, const cv::Vec3f &b)
{
	return cv::norm(cv::Vec3d(a) - cv::Vec3d(b));
}

void put(std::string &out, const void *p, size_t n)
{
	out.append(static_cast<const char *>(p), n);
}

void put_f32(std::string &out, float v)
{
	uint32_t u;
	std::memcpy(&u, &v, 4);
	const uint8_t b[4] = {uint8_t(u), uint8_t(u >> 8), uint8_t(u >> 16), uint8_t(u >> 24)};
	put(out, b, 4);
}

void put_u32(std::string &out, uint32_t u)
{
	const uint8_t b[4] = {uint8_t(u), uint8_t(u >> 8), uint8_t(u >> 16), uint8_t(u >> 24)};
	put(out, b, 4);
}

cv::Vec3d face_normal(const Mesh &m, const cv::Vec3i &f) // not normalised: |n| = 2 x area
{
	cv::Vec3d a(m.vertices[size_t(f[0])]), b(m.vertices[size_t(f[1])]), c(m.vertices[size_t(f[2])]);
	return (b - a).cross(c - a);
}

} // namespace

Status make_mesh(const cv::Mat &points, const cv::Mat &colour, const MeshOptions &opt, Mesh &out)
{
	if (points.empty() || points.type() != CV_32FC3)
		return {Error::BadInput, "mesh: no point grid"};
	const bool has_colour = !colour.empty() && colour.type() == CV_8UC3 && colour.size() == points.size();
	const int w = points.cols, h = points.rows;
	out = Mesh();
	// Typical spacing: median distance between valid horizontal neighbours.
	std::vector<float> gaps;
	for (int y = 0; y < h; y += std::max(1, h / 64)) {
		const cv::Vec3f *p = points.ptr<cv::Vec3f>(y);
		for (int x = 0; x + 1 < w; x++)
			if (finite3(p[x]) && finite3(p[x + 1]))
				gaps.push_back(float(dist(p[x], p[x + 1])));
	}
	if (gaps.empty())
		return {Error::NoFringes, "mesh: no two neighbouring valid points"};
	std::nth_element(gaps.begin(), gaps.begin() + long(gaps.size() / 2), gaps.end());
	out.spacing_mm = gaps[gaps.size() / 2];
	const double max_edge = opt.max_edge_px * out.spacing_mm;

	std::vector<int> index(size_t(w) * size_t(h), -1); // pixel -> vertex, -1 unused
	auto vertex = [&](int x, int y) {
		int &v = index[size_t(y) * size_t(w) + size_t(x)];
		if (v < 0) {
			v = int(out.vertices.size());
			out.vertices.push_back(points.at<cv::Vec3f>(y, x));
			out.pixel.push_back(y * w + x);
			if (has_colour) {
				const cv::Vec3b c = colour.at<cv::Vec3b>(y, x);
				out.colours.push_back(cv::Vec3b(c[2], c[1], c[0]));
			}
		}
		return v;
	};
	// Candidate triangles first (pixel coordinates), vertices numbered after.
	std::vector<std::array<cv::Point, 3>> tris;
	auto consider = [&](cv::Point a, cv::Point b, cv::Point c) {
		const cv::Vec3f &pa = points.at<cv::Vec3f>(a), &pb = points.at<cv::Vec3f>(b), &pc = points.at<cv::Vec3f>(c);
		if (!finite3(pa) || !finite3(pb) || !finite3(pc))
			return;
		if (dist(pa, pb) > max_edge || dist(pb, pc) > max_edge || dist(pc, pa) > max_edge) {
			out.dropped++;
			return;
		}
		tris.push_back({a, b, c});
	};
	for (int y = 0; y + 1 < h; y++) {
		const cv::Vec3f *r0 = points.ptr<cv::Vec3f>(y), *r1 = points.ptr<cv::Vec3f>(y + 1);
		for (int x = 0; x + 1 < w; x++) {
			const cv::Point p00(x, y), p10(x + 1, y), p01(x, y + 1), p11(x + 1, y + 1);
			const bool v00 = finite3(r0[x]), v10 = finite3(r0[x + 1]), v01 = finite3(r1[x]), v11 = finite3(r1[x + 1]);
			const int n = v00 + v10 + v01 + v11;
			if (n == 4) {
				if (dist(r0[x], r1[x + 1]) <= dist(r0[x + 1], r1[x])) {
					consider(p00, p10, p11);
					consider(p00, p11, p01);
				} else {
					consider(p00, p10, p01);
					consider(p10, p11, p01);
				}
			} else if (n == 3) {
				if (!v00)
					consider(p10, p11, p01);
				else if (!v10)
					consider(p00, p11, p01);
				else if (!v01)
					consider(p00, p10, p11);
				else
					consider(p00, p10, p01);
			}
		}
	}
	if (tris.empty())
		return {Error::NoFringes, "mesh: no triangle (every cell has an invalid corner or spans a depth edge)"};
	out.faces.reserve(tris.size());
	for (const auto &t : tris) {
		cv::Vec3i f(vertex(t[0].x, t[0].y), vertex(t[1].x, t[1].y), vertex(t[2].x, t[2].y));
		if (face_normal(out, f)[2] < 0)
			std::swap(f[1], f[2]);
		out.faces.push_back(f);
	}
	std::vector<cv::Vec3d> acc(out.vertices.size(), cv::Vec3d(0, 0, 0));
	for (const cv::Vec3i &f : out.faces) {
		const cv::Vec3d n = face_normal(out, f);
		for (int i = 0; i < 3; i++)
			acc[size_t(f[i])] += n;
	}
	out.normals.resize(acc.size());
	for (size_t i = 0; i < acc.size(); i++) {
		const double l = cv::norm(acc[i]);
		out.normals[i] = l > 0 ? cv::Vec3f(acc[i] / l) : cv::Vec3f(0, 0, 1);
	}
	return Status::ok();
}

cv::Mat pixel_normals(const Mesh &m, int width, int height)
{
	cv::Mat n(height, width, CV_32FC3, cv::Scalar(0, 0, 0));
	for (size_t i = 0; i < m.pixel.size(); i++)
		n.at<cv::Vec3f>(m.pixel[i] / width, m.pixel[i] % width) = m.normals[i];
	return n;
}

std::string encode_mesh_ply(const Mesh &m)
{
	const bool c = !m.colours.empty();
	std::string out = "ply\nformat binary_little_endian 1.0\ncomment libfringe mesh, units mm\n";
	out += "element vertex " + std::to_string(m.vertices.size()) + "\n";
	out += "property float x\nproperty float y\nproperty float z\n";
	out += "property float nx\nproperty float ny\nproperty float nz\n";
	if (c)
		out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
	out += "element face " + std::to_string(m.faces.size()) + "\n";
	out += "property list uchar int vertex_indices\nend_header\n";
	out.reserve(out.size() + m.vertices.size() * (c ? 27 : 24) + m.faces.size() * 13);
	for (size_t i = 0; i < m.vertices.size(); i++) {
		for (int k = 0; k < 3; k++)
			put_f32(out, m.vertices[i][k]);
		for (int k = 0; k < 3; k++)
			put_f32(out, m.normals[i][k]);
		if (c)
			put(out, &m.colours[i][0], 3);
	}
	for (const cv::Vec3i &f : m.faces) {
		out += char(3);
		for (int k = 0; k < 3; k++)
			put_u32(out, uint32_t(f[k]));
	}
	return out;
}

std::string encode_mesh_stl(const Mesh &m)
{
	std::string out(80, ' ');
	const char title[] = "libfringe mesh, units mm";
	std::memcpy(&out[0], title, sizeof title - 1);
	put_u32(out, uint32_t(m.faces.size()));
	out.reserve(out.size() + m.faces.size() * 50);
	for (const cv::Vec3i &f : m.faces) {
		cv::Vec3d n = face_normal(m, f);
		const double l = cv::norm(n);
		if (l > 0)
			n /= l;
		for (int k = 0; k < 3; k++)
			put_f32(out, float(n[k]));
		for (int i = 0; i < 3; i++)
			for (int k = 0; k < 3; k++)
				put_f32(out, m.vertices[size_t(f[i])][k]);
		out += std::string(2, '\0');
	}
	return out;
}

Status write_mesh(const std::string &ply_path, const std::string &stl_path, const Mesh &m)
{
	Status s = write_atomic_bytes(ply_path, encode_mesh_ply(m));
	if (s)
		s = write_atomic_bytes(stl_path, encode_mesh_stl(m));
	return s;
}

} // namespace fringe
