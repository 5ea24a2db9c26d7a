// Output writers (host/src/io): PLY (read back by an independent reader,
// Debian's python3-meshio), height PNG16 with tEXt, float TIFF, mask, surface
// colour, preview, profiles, report, write_outputs and its option strings,
// and clean failures (Error::Output, no file left) on unwritable folders and
// on a full file system (RLIMIT_FSIZE).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/scan_result.hpp"
#include "fringe/decode.h"
#include "io/atomic_file.hpp"
#include "io/colour.hpp"
#include "io/height_image.hpp"
#include "io/image_file.hpp"
#include "io/outputs.hpp"
#include "io/ply.hpp"
#include "io/preview.hpp"
#include "io/profile.hpp"
#include "io/report.hpp"
#include "io/tiff.hpp"

// Last: check.h defines a fail() macro that clashes with the C++ streams.
#include <check.h>

using namespace fringe;

namespace {

const int P = 16; // synthetic fringe period, px

// De Bruijn B(3, 3) (Lyndon words, the standard construction): runs of up to
// three equal colours, so the colour estimate must bridge long gaps.
std::vector<int> debruijn33()
{
	std::vector<int> a(4, 0), seq;
	std::function<void(int, int)> db = [&](int t, int p) {
		if (t > 3) {
			if (3 % p == 0)
				for (int j = 1; j <= p; j++)
					seq.push_back(a[j]);
		} else {
			a[t] = a[t - p];
			db(t + 1, p);
			for (int j = a[t - p] + 1; j < 3; j++) {
				a[t] = j;
				db(t + 1, t);
			}
		}
	};
	db(1, 1);
	return seq;
}

cv::Vec3b albedo_at(int x, int W)
{
	return x < W / 2 ? cv::Vec3b(60, 120, 200) : cv::Vec3b(180, 160, 40); // BGR
}

// A synthetic decoded frame of W x H: vertical fringes of period P in red,
// green and blue (De Bruijn B(3,3)) on a two-colour surface; a Gaussian bump
// on a tilted plane; a shadow rectangle and scattered invalid pixels.
// horizontal = true: the same with the coding direction along the columns.
ScanResult synthetic(int W, int H, bool horizontal = false, bool stages = true)
{
	ScanResult r;
	std::vector<int> seq = debruijn33();
	const int L = horizontal ? H : W; // coding length
	r.frame.create(H, W, CV_8UC3);
	r.height_mm.create(H, W, CV_32FC1);
	r.points.create(H, W, CV_32FC3);
	r.decode.phase.create(H, W, CV_32SC1);
	r.decode.flags.create(H, W, CV_8UC1);
	r.decode.quality.create(H, W, CV_8UC1);
	r.decode.confidence.create(H, W, CV_8UC1);
	if (stages) {
		r.decode.code.create(H, W, CV_8UC1);
		r.decode.norm.create(H, W, CV_16UC1);
		r.decode.wrapped.create(H, W, CV_16UC1);
		r.decode.order.create(H, W, CV_16UC1);
	}
	cv::RNG rng(1234);
	const float qnan = NAN;
	r.decode.valid = 0;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			int c = horizontal ? y : x; // position along the coding direction
			int i = c / P;
			double t = (c + 0.5) / P - i;
			double v = (1 - std::cos(2 * M_PI * t)) / 2;
			int code = seq[static_cast<size_t>(i) % seq.size()];
			cv::Vec3b al = albedo_at(horizontal ? y * W / L : x, W);
			cv::Vec3b px;
			for (int ch = 0; ch < 3; ch++) {
				// code 0 red (BGR channel 2), 1 green (1), 2 blue (0)
				bool lit = ch == 2 - code;
				double val = (lit ? al[ch] * v : 0) + rng.uniform(-2.0, 2.0) + 2;
				px[ch] = cv::saturate_cast<uint8_t>(val);
			}
			r.frame.at<cv::Vec3b>(y, x) = px;
			double dx = x - W * 0.6, dy = y - H * 0.45, s = std::min(W, H) * 0.2;
			double h = 5 + 10 * std::exp(-(dx * dx + dy * dy) / (2 * s * s)) + 0.01 * x - 0.02 * y;
			bool valid = !(x >= W / 8 && x < W / 4 && y >= H / 3 && y < H / 2) && (x * 7 + y * 13) % 97 != 0;
			r.height_mm.at<float>(y, x) = valid ? static_cast<float>(h) : qnan;
			r.points.at<cv::Vec3f>(y, x) = valid ? cv::Vec3f(static_cast<float>((x - W / 2) * 0.25),
									 static_cast<float>((y - H / 2) * 0.25),
									 static_cast<float>(h))
							     : cv::Vec3f(qnan, qnan, qnan);
			r.decode.phase.at<int32_t>(y, x) =
				valid ? static_cast<int32_t>(static_cast<uint32_t>((c + 0.5) / P * 65536.0))
				      : static_cast<int32_t>(FRINGE_PHASE_INVALID);
			r.decode.flags.at<uint8_t>(y, x) = valid ? FRINGE_PX_VALID : FRINGE_PX_DARK;
			r.decode.quality.at<uint8_t>(y, x) = static_cast<uint8_t>(100 + (x % 50));
			r.decode.confidence.at<uint8_t>(y, x) = valid ? static_cast<uint8_t>(1 + (x * 5 + y) % 255) : 0;
			r.decode.valid += valid;
			if (stages) {
				r.decode.code.at<uint8_t>(y, x) = static_cast<uint8_t>(code);
				r.decode.norm.at<uint16_t>(y, x) = static_cast<uint16_t>(v * 32768);
				r.decode.wrapped.at<uint16_t>(y, x) = static_cast<uint16_t>(t * 65536);
				r.decode.order.at<uint16_t>(y, x) = valid ? static_cast<uint16_t>(i) : FRINGE_ORDER_UNKNOWN;
			}
		}
	r.source = "synthetic";
	return r;
}

std::string tmpdir()
{
	char t[] = "/tmp/check_outputs.XXXXXX";
	ck_assert_ptr_nonnull(mkdtemp(t));
	return t;
}

std::vector<std::string> list_dir(const std::string &d)
{
	std::vector<std::string> out;
	DIR *dp = opendir(d.c_str());
	if (!dp)
		return out;
	while (dirent *e = readdir(dp))
		if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, ".."))
			out.push_back(e->d_name);
	closedir(dp);
	return out;
}

void rm_rf(const std::string &d)
{
	for (const std::string &f : list_dir(d)) {
		std::string p = d + "/" + f;
		struct stat st;
		if (lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
			rm_rf(p);
		else
			unlink(p.c_str());
	}
	rmdir(d.c_str());
}

bool exists(const std::string &p)
{
	struct stat st;
	return stat(p.c_str(), &st) == 0;
}

std::string slurp(const std::string &p)
{
	std::string s;
	ck_assert(read_file_bytes(p, s).is_ok());
	return s;
}

// Runs the independent reader on a PLY file; returns its stdout.
std::string independent_read(const std::string &ply)
{
	const char *script = access("common/ply_dump.py", R_OK) == 0 ? "common/ply_dump.py" : "tests/common/ply_dump.py";
	std::string cmd = "/usr/bin/python3 " + std::string(script) + " '" + ply + "' 2>&1";
	FILE *f = popen(cmd.c_str(), "r");
	ck_assert_ptr_nonnull(f);
	std::string out;
	char buf[65536];
	size_t n;
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		out.append(buf, n);
	int rc = pclose(f);
	ck_assert_msg(rc == 0, "the independent PLY reader (python3-meshio) failed: %.400s", out.c_str());
	return out;
}

struct Vertex {
	float x, y, z;
	int r = -1, g = -1, b = -1;
	float q = -1; // quality, 0..1
};

std::vector<Vertex> parse_dump(const std::string &dump, std::string &props)
{
	std::istringstream in(dump);
	std::string word;
	size_t n;
	in >> word >> n;
	ck_assert_str_eq(word.c_str(), "vertices");
	std::getline(in, props);
	std::getline(in, props);
	std::istringstream ps(props);
	std::vector<std::string> names;
	ps >> word; // "properties"
	while (ps >> word)
		names.push_back(word);
	std::vector<Vertex> v(n);
	for (size_t i = 0; i < n; i++) {
		std::string t;
		for (size_t j = 0; j < names.size(); j++) {
			in >> t;
			if (j < 3) {
				float f = std::strtof(t.c_str(), nullptr);
				(j == 0 ? v[i].x : j == 1 ? v[i].y : v[i].z) = f;
			} else {
				int k = std::atoi(t.c_str());
				if (names[j] == "red")
					v[i].r = k;
				else if (names[j] == "green")
					v[i].g = k;
				else if (names[j] == "blue")
					v[i].b = k;
				else if (names[j] == "quality")
					v[i].q = std::strtof(t.c_str(), nullptr);
			}
		}
	}
	ck_assert_msg(static_cast<bool>(in), "short dump from the reader");
	return v;
}

bool same_float(float a, float b)
{
	return (std::isnan(a) && std::isnan(b)) || a == b;
}

// Compares a reader's vertices with the result, valid points (or all, organised).
void expect_vertices(const std::vector<Vertex> &v, const ScanResult &r, const cv::Mat &colour, bool organised,
		     bool quality)
{
	size_t i = 0;
	for (int y = 0; y < r.points.rows; y++)
		for (int x = 0; x < r.points.cols; x++) {
			cv::Vec3f p = r.points.at<cv::Vec3f>(y, x);
			bool ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
			if (!ok && !organised)
				continue;
			ck_assert_msg(i < v.size(), "fewer vertices than valid points");
			const Vertex &q = v[i++];
			ck_assert_msg(same_float(q.x, p[0]) && same_float(q.y, p[1]) && same_float(q.z, p[2]),
				      "vertex %zu (pixel %d,%d): %g %g %g, expected %g %g %g", i - 1, x, y, q.x, q.y,
				      q.z, p[0], p[1], p[2]);
			// z is the height map's value at that pixel.
			ck_assert(same_float(q.z, r.height_mm.at<float>(y, x)));
			if (!colour.empty()) {
				cv::Vec3b c = ok ? colour.at<cv::Vec3b>(y, x) : cv::Vec3b(0, 0, 0);
				ck_assert_msg(q.r == c[2] && q.g == c[1] && q.b == c[0], "colour of vertex %zu", i - 1);
			} else {
				ck_assert_int_eq(q.r, -1);
			}
			if (quality)
				ck_assert_msg(q.q == (ok ? r.decode.quality.at<uint8_t>(y, x) / 255.0f : 0.0f),
					      "quality of vertex %zu: %g", i - 1, q.q); // the plane / 255
			else
				ck_assert(q.q == -1.0f);
		}
	ck_assert_uint_eq(i, v.size());
}

} // namespace

START_TEST(ply_binary_ascii_agree_with_independent_reader)
{
	ScanResult r = synthetic(96, 64);
	std::string d = tmpdir();
	cv::Mat colour;
	ck_assert(estimate_colour(r.frame, r.decode, ColourOptions(), colour).is_ok());
	for (int variant = 0; variant < 4; variant++) {
		PlyOptions o;
		o.quality = variant >= 2;
		cv::Mat c = variant == 3 ? cv::Mat() : colour;
		std::string bin = d + "/b.ply", asc = d + "/a.ply";
		size_t nb = 0, na = 0;
		ck_assert(write_ply(bin, r.points, c, r.decode.quality, o, &nb).is_ok());
		o.ascii = true;
		ck_assert(write_ply(asc, r.points, c, r.decode.quality, o, &na).is_ok());
		ck_assert_uint_eq(nb, na);
		ck_assert_uint_eq(nb, static_cast<size_t>(cv::countNonZero(r.height_mm == r.height_mm)));
		std::string pb, pa;
		std::vector<Vertex> vb = parse_dump(independent_read(bin), pb);
		std::vector<Vertex> va = parse_dump(independent_read(asc), pa);
		ck_assert_str_eq(pb.c_str(), pa.c_str());
		ck_assert_uint_eq(vb.size(), nb);
		expect_vertices(vb, r, c, false, o.quality);
		expect_vertices(va, r, c, false, o.quality);
		// Header: what MeshLab and Open3D expect.
		std::string hb = slurp(bin).substr(0, 400), ha = slurp(asc).substr(0, 400);
		ck_assert(hb.rfind("ply\nformat binary_little_endian 1.0\n", 0) == 0);
		ck_assert(ha.rfind("ply\nformat ascii 1.0\n", 0) == 0);
		ck_assert(hb.find("element vertex " + std::to_string(nb) + "\nproperty float x\nproperty float y\n"
				  "property float z\n") != std::string::npos);
		ck_assert_int_eq(hb.find("property uchar red\nproperty uchar green\nproperty uchar blue\n") !=
					 std::string::npos,
				 !c.empty());
		// Binary size: header + 12 (xyz) + 3 (rgb) + 4 (float quality) bytes per vertex.
		size_t hdr = slurp(bin).find("end_header\n") + 11;
		ck_assert_uint_eq(slurp(bin).size(), hdr + nb * (12 + (c.empty() ? 0 : 3) + (o.quality ? 4 : 0)));
		ck_assert_int_eq(hb.find("property float quality\n") != std::string::npos, o.quality);
	}
	rm_rf(d);
}
END_TEST

START_TEST(ply_organised)
{
	ScanResult r = synthetic(48, 32);
	std::string d = tmpdir();
	cv::Mat colour = r.frame;
	size_t valid = 0;
	for (int y = 0; y < 32; y++)
		for (int x = 0; x < 48; x++)
			valid += std::isfinite(r.points.at<cv::Vec3f>(y, x)[2]);
	ck_assert(valid > 0 && valid < 48u * 32u);
	for (int ascii = 0; ascii < 2; ascii++) {
		// organised_nan: every pixel a vertex, NaN where invalid.
		PlyOptions o;
		o.organised = o.organised_nan = true;
		o.ascii = ascii;
		o.quality = true;
		size_t n = 0;
		ck_assert(write_ply(d + "/o.ply", r.points, colour, r.decode.quality, o, &n).is_ok());
		ck_assert_uint_eq(n, 48u * 32u);
		std::string text = slurp(d + "/o.ply");
		ck_assert(text.find("\nobj_info num_cols 48\nobj_info num_rows 32\n") < text.find("end_header"));
		std::string props;
		std::vector<Vertex> v = parse_dump(independent_read(d + "/o.ply"), props);
		ck_assert_uint_eq(v.size(), 48u * 32u);
		expect_vertices(v, r, colour, true, true);
	}
	{
		// organised: the valid vertices (no NaN), then the range grid:
		// per pixel a count byte (0 or 1) and, for 1, the vertex index.
		PlyOptions o;
		o.organised = true;
		size_t n = 0;
		ck_assert(write_ply(d + "/g.ply", r.points, colour, cv::Mat(), o, &n).is_ok());
		ck_assert_uint_eq(n, valid);
		std::string text = slurp(d + "/g.ply");
		size_t hdr = text.find("end_header\n") + 11;
		ck_assert(text.find("\nelement range_grid 1536\nproperty list uchar int vertex_indices\n") < hdr);
		ck_assert(text.find("\nobj_info num_cols 48\nobj_info num_rows 32\n") < hdr);
		ck_assert_uint_eq(text.size(), hdr + valid * 15 + 48u * 32u + 4 * valid);
		const unsigned char *g = reinterpret_cast<const unsigned char *>(text.data()) + hdr + valid * 15;
		uint32_t next = 0;
		for (int y = 0; y < 32; y++)
			for (int x = 0; x < 48; x++) {
				const bool ok = std::isfinite(r.points.at<cv::Vec3f>(y, x)[2]);
				ck_assert_uint_eq(*g++, ok ? 1u : 0u);
				if (ok) {
					uint32_t idx = uint32_t(g[0]) | uint32_t(g[1]) << 8 | uint32_t(g[2]) << 16 |
						       uint32_t(g[3]) << 24;
					ck_assert_uint_eq(idx, next++);
					g += 4;
				}
			}
	}
	// Wrong planes are refused.
	PlyOptions o;
	std::string bytes;
	ck_assert_int_eq(static_cast<int>(encode_ply(r.height_mm, cv::Mat(), cv::Mat(), o, bytes).code()),
			 static_cast<int>(Error::BadInput));
	o.quality = true;
	ck_assert_int_eq(static_cast<int>(encode_ply(r.points, cv::Mat(), cv::Mat(), o, bytes).code()),
			 static_cast<int>(Error::BadInput));
	rm_rf(d);
}
END_TEST

// A 20 x 10 grid, 1 mm apart, z = 0 on the left half and 30 mm (a step)
// on the right, one invalid pixel: no triangle touches the invalid pixel or
// spans the step, every face faces up, vertex normals are unit length.
START_TEST(mesh_from_grid)
{
	const int w = 20, h = 10;
	cv::Mat pts(h, w, CV_32FC3);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			pts.at<cv::Vec3f>(y, x) = cv::Vec3f(float(x), float(-y), x < 10 ? 0.f : 30.f);
	const float nan = std::numeric_limits<float>::quiet_NaN();
	pts.at<cv::Vec3f>(4, 4) = cv::Vec3f(nan, nan, nan);
	Mesh m;
	ck_assert(make_mesh(pts, cv::Mat(), MeshOptions(), m).is_ok());
	// Per side 9 x 9 cells x 2, minus the 4 cells around (4, 4) that lose a corner (one triangle each).
	ck_assert_uint_eq(m.faces.size(), 2 * 9 * 9 * 2 - 4);
	ck_assert_uint_eq(m.dropped, 2 * 9); // the 9 cells across the step
	ck_assert_uint_eq(m.vertices.size(), size_t(w * h - 1));
	ck_assert(std::fabs(m.spacing_mm - 1) < 1e-6);
	for (const cv::Vec3i &f : m.faces) {
		float z0 = m.vertices[size_t(f[0])][2];
		cv::Vec3d a(m.vertices[size_t(f[0])]), b(m.vertices[size_t(f[1])]), c(m.vertices[size_t(f[2])]);
		ck_assert((b - a).cross(c - a)[2] > 0);
		for (int i = 0; i < 3; i++)
			ck_assert(m.vertices[size_t(f[i])][2] == z0 && m.pixel[size_t(f[i])] != 4 * w + 4);
	}
	for (const cv::Vec3f &n : m.normals)
		ck_assert(std::fabs(cv::norm(n) - 1) < 1e-6 && n[2] > 0.999f);
	const std::string stl = encode_mesh_stl(m), ply = encode_mesh_ply(m);
	ck_assert_uint_eq(stl.size(), 84 + 50 * m.faces.size());
	ck_assert(ply.find("element face " + std::to_string(m.faces.size()) + "\n") != std::string::npos);
	ck_assert_uint_eq(ply.size() - (ply.find("end_header\n") + 11), m.vertices.size() * 24 + m.faces.size() * 13);
	// Nothing valid: NoFringes.
	cv::Mat none(h, w, CV_32FC3, cv::Scalar(nan, nan, nan));
	ck_assert(make_mesh(none, cv::Mat(), MeshOptions(), m).code() == Error::NoFringes);
}
END_TEST

START_TEST(height_png16_round_trip_and_text)
{
	ScanResult r = synthetic(96, 64);
	std::string d = tmpdir();
	HeightPngInfo info;
	ck_assert(write_height_png(d + "/h.png", r.height_mm, HeightPngOptions(), &info).is_ok());
	// Range ~ 5 .. 16 mm fits 65533 steps of 1 um: the automatic scale is 0.001 mm.
	ck_assert(std::fabs(info.scale_mm - 0.001) < 1e-12);
	ck_assert_int_eq(info.clipped, 0);
	ck_assert(std::fabs(std::remainder(info.offset_mm, info.scale_mm)) < 1e-9);

	// The tEXt chunks are there with valid CRCs (our chunk walker checks them).
	std::string png = slurp(d + "/h.png");
	std::map<std::string, std::string> text;
	ck_assert(png_read_text(png, text).is_ok());
	ck_assert_str_eq(text["fringe:scale_mm"].c_str(), "0.001");
	ck_assert(std::fabs(std::strtod(text["fringe:offset_mm"].c_str(), nullptr) - info.offset_mm) < 1e-12);
	ck_assert_str_eq(text["fringe:invalid"].c_str(), "0");
	ck_assert(text["Software"].rfind("libfringe ", 0) == 0);

	// Raw values through OpenCV's reader: value = round((h - offset) / scale), 0 invalid.
	cv::Mat raw = cv::imread(d + "/h.png", cv::IMREAD_UNCHANGED);
	ck_assert_int_eq(raw.type(), CV_16UC1);
	cv::Mat back;
	HeightPngInfo rinfo;
	ck_assert(read_height_png(d + "/h.png", back, &rinfo).is_ok());
	ck_assert_uint_eq(rinfo.text.size(), text.size());
	double worst = 0;
	for (int y = 0; y < r.height_mm.rows; y++)
		for (int x = 0; x < r.height_mm.cols; x++) {
			float h = r.height_mm.at<float>(y, x);
			uint16_t v = raw.at<uint16_t>(y, x);
			if (std::isnan(h)) {
				ck_assert_int_eq(v, 0);
				ck_assert(std::isnan(back.at<float>(y, x)));
				continue;
			}
			ck_assert_int_eq(v, static_cast<int>(std::round((h - info.offset_mm) / info.scale_mm)));
			worst = std::max(worst, std::fabs(back.at<float>(y, x) - static_cast<double>(h)));
		}
	// Documented precision: scale / 2 (plus float rounding of a ~16 mm value).
	ck_assert_msg(worst <= info.scale_mm / 2 + 4e-6, "worst round-trip error %g mm", worst);

	// A fixed encoding: heights outside it are 0 and counted.
	HeightPngOptions fixed;
	fixed.scale_mm = 0.0001;
	fixed.offset_mm = 5.0;
	ck_assert(write_height_png(d + "/f.png", r.height_mm, fixed, &info).is_ok());
	ck_assert_int_gt(info.clipped, 0);
	ck_assert(read_height_png(d + "/f.png", back, &rinfo).is_ok());
	ck_assert(std::fabs(rinfo.scale_mm - 0.0001) < 1e-15 && rinfo.offset_mm == 5.0);
	long valid_back = cv::countNonZero(back == back), valid = cv::countNonZero(r.height_mm == r.height_mm);
	ck_assert_int_eq(valid_back + info.clipped, valid);

	// A corrupt tEXt byte breaks its CRC: BadInput, not garbage.
	size_t at = png.find("fringe:scale_mm");
	png[at + 16] = '9';
	ck_assert(write_atomic_bytes(d + "/bad.png", png).is_ok());
	ck_assert_int_eq(static_cast<int>(read_height_png(d + "/bad.png", back).code()),
			 static_cast<int>(Error::BadInput));
	// A PNG without our chunks is not a height PNG; a missing file is NotFound.
	ck_assert(write_image(d + "/plain.png", raw).is_ok());
	ck_assert_int_eq(static_cast<int>(read_height_png(d + "/plain.png", back).code()),
			 static_cast<int>(Error::BadInput));
	ck_assert_int_eq(static_cast<int>(read_height_png(d + "/none.png", back).code()),
			 static_cast<int>(Error::NotFound));
	rm_rf(d);
}
END_TEST

START_TEST(png_crc_known_value)
{
	// CRC-32 of "123456789" is 0xCBF43926 (the check value of the PNG/zlib CRC);
	// IEND's chunk CRC is 0xAE426082.
	ck_assert_uint_eq(png_crc32(reinterpret_cast<const uint8_t *>("123456789"), 9), 0xCBF43926u);
	ck_assert_uint_eq(png_crc32(reinterpret_cast<const uint8_t *>("IEND"), 4), 0xAE426082u);
}
END_TEST

START_TEST(height_tiff_and_mask)
{
	ScanResult r = synthetic(96, 64);
	std::string d = tmpdir();
	ck_assert(write_height_tiff(d + "/h.tiff", r.height_mm).is_ok());
	cv::Mat back;
	ck_assert(read_height_image(d + "/h.tiff", back).is_ok());
	ck_assert_int_eq(back.type(), CV_32FC1);
	ck_assert(back.size() == r.height_mm.size());
	for (int y = 0; y < back.rows; y++)
		for (int x = 0; x < back.cols; x++)
			ck_assert(same_float(back.at<float>(y, x), r.height_mm.at<float>(y, x)));
	// Our TIFF: Deflate, several strips, ImageDescription and Software; libtiff
	// (through OpenCV) reads it back bit for bit, NaN included.
	{
		cv::Mat big(500, 300, CV_32FC1);
		for (int y = 0; y < big.rows; y++)
			for (int x = 0; x < big.cols; x++)
				big.at<float>(y, x) = (x + y) % 7 == 0 ? std::numeric_limits<float>::quiet_NaN()
									: float(std::sin(x * 0.05) * 20 + y * 0.01);
		std::string bytes;
		ck_assert(encode_float_tiff(big, "units: mm", bytes).is_ok());
		ck_assert(bytes.find("units: mm") != std::string::npos && bytes.find("fringe ") != std::string::npos);
		ck_assert(bytes.size() < size_t(500 * 300 * 4));
		std::vector<uint8_t> buf(bytes.begin(), bytes.end());
		cv::Mat rb = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
		ck_assert(rb.type() == CV_32FC1 && rb.size() == big.size());
		for (int y = 0; y < rb.rows; y++)
			for (int x = 0; x < rb.cols; x++)
				ck_assert(same_float(rb.at<float>(y, x), big.at<float>(y, x)));
	}
	// read_height_image also decodes our PNG with its scale.
	ck_assert(write_height_png(d + "/h.png", r.height_mm, HeightPngOptions()).is_ok());
	ck_assert(read_height_image(d + "/h.png", back).is_ok());
	ck_assert_int_eq(cv::countNonZero(back == back), cv::countNonZero(r.height_mm == r.height_mm));

	ck_assert(write_mask_png(d + "/m.png", r.height_mm).is_ok());
	cv::Mat m = cv::imread(d + "/m.png", cv::IMREAD_UNCHANGED);
	ck_assert_int_eq(m.type(), CV_8UC1);
	for (int y = 0; y < m.rows; y++)
		for (int x = 0; x < m.cols; x++)
			ck_assert_int_eq(m.at<uint8_t>(y, x), std::isfinite(r.height_mm.at<float>(y, x)) ? 255 : 0);
	// An 8-bit image has no unit: not a height image.
	ck_assert(read_height_image(d + "/m.png", back).code() == Error::BadInput);
	// Wrong type refused.
	ck_assert_int_eq(static_cast<int>(write_height_tiff(d + "/x.tiff", r.points).code()),
			 static_cast<int>(Error::BadInput));
	ck_assert(!exists(d + "/x.tiff"));
	rm_rf(d);
}
END_TEST

// Colour estimate against the known albedo, away from the albedo edge.
static void check_colour(bool horizontal)
{
	const int W = horizontal ? 120 : 384, H = horizontal ? 384 : 120;
	ScanResult r = synthetic(W, H, horizontal);
	CodingAxis axis;
	double period;
	ck_assert(measure_fringes(r.decode, axis, period).is_ok());
	ck_assert(axis == (horizontal ? CodingAxis::Columns : CodingAxis::Rows));
	ck_assert_msg(std::fabs(period - P) < 0.05, "period %g", period);
	cv::Mat c;
	ck_assert(estimate_colour(r.frame, r.decode, ColourOptions(), c).is_ok());
	double sum[3] = {0, 0, 0};
	int worst = 0;
	long n = 0;
	const int L = horizontal ? H : W;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			int pos = horizontal ? y : x;
			if (std::abs(pos - L / 2) < 6 * P)
				continue;
			cv::Vec3b al = albedo_at(horizontal ? y * W / L : x, W), e = c.at<cv::Vec3b>(y, x);
			for (int ch = 0; ch < 3; ch++) {
				int err = std::abs(static_cast<int>(e[ch]) - static_cast<int>(al[ch]));
				sum[ch] += err;
				worst = std::max(worst, err);
			}
			n++;
		}
	for (int ch = 0; ch < 3; ch++)
		ck_assert_msg(sum[ch] / n < 4.0, "channel %d: mean error %.2f DN", ch, sum[ch] / n);
	ck_assert_msg(worst <= 10, "worst colour error %d DN", worst);
	// The frame itself is far off (the fringes): the estimate is not a copy.
	double raw = cv::norm(r.frame, c, cv::NORM_L1) / (3.0 * W * H);
	ck_assert_msg(raw > 30, "frame vs estimate differ by only %.1f DN", raw);
}

START_TEST(colour_estimate_rows)
{
	check_colour(false);
}
END_TEST

START_TEST(colour_estimate_columns)
{
	check_colour(true);
}
END_TEST

START_TEST(colour_without_fringes)
{
	ScanResult r = synthetic(64, 32);
	r.decode.phase.setTo(cv::Scalar(static_cast<int32_t>(FRINGE_PHASE_INVALID)));
	cv::Mat c;
	ck_assert_int_eq(static_cast<int>(estimate_colour(r.frame, r.decode, ColourOptions(), c).code()),
			 static_cast<int>(Error::NoFringes));
	// Given axis and period, it needs no decode.
	ColourOptions o;
	o.axis = CodingAxis::Rows;
	o.period_px = P;
	ck_assert(estimate_colour(r.frame, r.decode, o, c).is_ok());
}
END_TEST

static std::vector<std::vector<std::string>> read_csv(const std::string &path)
{
	std::vector<std::vector<std::string>> rows;
	std::istringstream in(slurp(path));
	std::string line;
	while (std::getline(in, line)) {
		std::vector<std::string> f;
		std::string cell;
		std::istringstream ls(line);
		while (std::getline(ls, cell, ','))
			f.push_back(cell);
		rows.push_back(f);
	}
	return rows;
}

START_TEST(profile_csv_matches_map)
{
	ScanResult r = synthetic(96, 64);
	std::string d = tmpdir();
	std::vector<std::string> written;
	ProfileSpec row, col, line;
	ck_assert(ProfileSpec::parse("row:20", row).is_ok());
	ck_assert(ProfileSpec::parse("col:57", col).is_ok());
	ck_assert(ProfileSpec::parse("line:0,0,95,63", line).is_ok());
	ck_assert(row.name() == "row20");
	ck_assert(col.name() == "col57");
	ck_assert(line.name() == "line_0_0_95_63");
	for (const ProfileSpec *s : {&row, &col, &line})
		ck_assert(write_profile(d, r.height_mm, r.points, *s, &written).is_ok());
	ck_assert_uint_eq(written.size(), 6);
	for (const std::string &w : written)
		ck_assert_msg(exists(w), "%s", w.c_str());

	auto rows = read_csv(d + "/profile_row20.csv");
	const std::string head = rows[0][0] + "," + rows[0][1] + "," + rows[0][2] + "," + rows[0][3];
	ck_assert_str_eq(head.c_str(), "distance_px,x_mm,y_mm,height_mm");
	ck_assert_uint_eq(rows.size(), 97);
	for (int x = 0; x < 96; x++) {
		const auto &f = rows[static_cast<size_t>(x) + 1];
		ck_assert_uint_eq(f.size(), 4);
		ck_assert(std::strtod(f[0].c_str(), nullptr) == x);
		float h = r.height_mm.at<float>(20, x);
		ck_assert(same_float(std::strtof(f[3].c_str(), nullptr), h));
		ck_assert(same_float(std::strtof(f[1].c_str(), nullptr), r.points.at<cv::Vec3f>(20, x)[0]));
		ck_assert(same_float(std::strtof(f[2].c_str(), nullptr), r.points.at<cv::Vec3f>(20, x)[1]));
	}
	rows = read_csv(d + "/profile_col57.csv");
	ck_assert_uint_eq(rows.size(), 65);
	for (int y = 0; y < 64; y++)
		ck_assert(same_float(std::strtof(rows[static_cast<size_t>(y) + 1][3].c_str(), nullptr),
				     r.height_mm.at<float>(y, 57)));
	// The diagonal: ends exact, samples one px apart, inner samples bilinear.
	rows = read_csv(d + "/profile_line_0_0_95_63.csv");
	double len = std::hypot(95.0, 63.0);
	ck_assert_uint_eq(rows.size(), static_cast<size_t>(std::ceil(len)) + 2);
	ck_assert(same_float(std::strtof(rows[1][3].c_str(), nullptr), r.height_mm.at<float>(0, 0)));
	ck_assert(same_float(std::strtof(rows.back()[3].c_str(), nullptr), r.height_mm.at<float>(63, 95)));
	ck_assert(std::fabs(std::strtod(rows.back()[0].c_str(), nullptr) - len) < 1e-6);
	std::vector<ProfileSample> s;
	ck_assert(sample_profile(r.height_mm, r.points, line, s).is_ok());
	for (size_t i = 0; i < s.size(); i++) {
		double t = s[i].distance_px / len, x = 95 * t, y = 63 * t;
		int ix = static_cast<int>(x), iy = static_cast<int>(y);
		double h00 = r.height_mm.at<float>(iy, ix), h10 = r.height_mm.at<float>(iy, std::min(ix + 1, 95));
		double h01 = r.height_mm.at<float>(std::min(iy + 1, 63), ix),
		       h11 = r.height_mm.at<float>(std::min(iy + 1, 63), std::min(ix + 1, 95));
		double fx = x - ix, fy = y - iy;
		double e = (1 - fx) * (1 - fy) * h00 + fx * (1 - fy) * h10 + (1 - fx) * fy * h01 + fx * fy * h11;
		if (std::isfinite(e))
			ck_assert_msg(std::fabs(e - s[i].height_mm) < 1e-6, "sample %zu: %g vs %g", i,
				      s[i].height_mm, e);
	}
	// Bad specs.
	ProfileSpec bad;
	for (const char *t : {"row", "row:", "row:1.5", "col:x", "line:1,2,3", "line:1,1,1,1", "diag:3", "row:4,5"})
		ck_assert_msg(ProfileSpec::parse(t, bad).code() == Error::Usage, "%s accepted", t);
	ck_assert(ProfileSpec::parse("row:64", bad).is_ok());
	ck_assert(sample_profile(r.height_mm, r.points, bad, s).code() == Error::Usage);
	ck_assert(ProfileSpec::parse("line:0,0,96,10", bad).is_ok());
	ck_assert(sample_profile(r.height_mm, r.points, bad, s).code() == Error::Usage);
	// Without points: x, y nan, plot in px.
	ck_assert(sample_profile(r.height_mm, cv::Mat(), row, s).is_ok());
	ck_assert(std::isnan(s[0].x_mm) && std::isfinite(s[0].height_mm));
	rm_rf(d);
}
END_TEST

START_TEST(preview_and_report_render)
{
	ScanResult r = synthetic(160, 120);
	cv::Mat img;
	PreviewOptions po;
	ck_assert(render_preview(r.height_mm, po, img).is_ok());
	ck_assert_int_gt(img.cols, 160 * 4); // enlarged to ~480 px tall, plus the bar
	// The bar's top is the Turbo map's high end (red), its bottom the low (dark blue).
	// Find the bar: the column right of the map with the most saturated colours.
	double lo, hi;
	ck_assert(height_range(r.height_mm, po, lo, hi));
	ck_assert(lo < hi && lo > 2.0 && hi < 17.0); // 5 + 10 bump + 0.01 x - 0.02 y
	cv::Mat ramp(2, 1, CV_32FC1);
	ramp.at<float>(0) = static_cast<float>(hi);
	ramp.at<float>(1) = static_cast<float>(lo);
	cv::Mat ends = false_colour(ramp, lo, hi);
	ck_assert(ends.at<cv::Vec3b>(0)[2] > 100 && ends.at<cv::Vec3b>(0)[0] < 60); // red-ish
	ck_assert(ends.at<cv::Vec3b>(1)[0] > 40 && ends.at<cv::Vec3b>(1)[2] < 80);  // blue-ish
	std::vector<double> t = nice_ticks(4.93, 16.2, 8);
	ck_assert(t.size() >= 3 && t.size() <= 8);
	ck_assert(std::fabs(t[0] - 6) < 1e-9 && std::fabs(t[1] - 8) < 1e-9);
	ck_assert(tick_label(0.25, 0.05) == "0.25");

	ReportOptions ro;
	ck_assert(render_report(r, ro, img).is_ok());
	ck_assert_int_eq(img.cols, 4 * (320 + 6) + 6); // tiles: 160 px enlarged at most 2x, 6 px gaps
	// Without stage planes it still renders (grey "not recorded" tiles).
	ScanResult bare = synthetic(160, 120, false, false);
	cv::Mat img2;
	ck_assert(render_report(bare, ro, img2).is_ok());
	ck_assert(img2.size() == img.size());
	ck_assert_int_gt(cv::norm(img, img2, cv::NORM_L1), 0);
	ScanResult empty;
	ck_assert(render_report(empty, ro, img).code() == Error::BadInput);

	// Example images of a larger synthetic surface, when asked for.
	if (const char *dir = std::getenv("FRINGE_OUTPUT_EXAMPLES")) {
		ScanResult big = synthetic(640, 480);
		OutputOptions o;
		ck_assert(parse_output_options({{"outputs", "all"}, {"profile", "row:216;line:0,479,639,0"}}, o).is_ok());
		ck_assert(write_outputs(big, o, dir, nullptr).is_ok());
	}
}
END_TEST

START_TEST(output_options_parse)
{
	OutputOptions o;
	ck_assert(o.ply && o.height_png && o.height_tiff && o.mask && o.preview && !o.report);
	ck_assert(parse_output_options({{"outputs", "ply-ascii,organised,preview"},
					{"profile", "row:480; col:3 line:0,0,1279,959"},
					{"png-scale", "0.01"},
					{"png-offset", "-20"},
					{"range", "-1.5:12"},
					{"unrelated", "x"}},
				       o)
			  .is_ok());
	ck_assert(o.ply && o.ply_opt.ascii && o.ply_opt.organised && !o.ply_opt.quality && o.preview);
	ck_assert(!o.height_png && !o.height_tiff && !o.mask && !o.report);
	ck_assert_uint_eq(o.profiles.size(), 3);
	ck_assert(o.profiles[0].kind == ProfileSpec::Row && o.profiles[0].y0 == 480);
	ck_assert(o.profiles[1].kind == ProfileSpec::Column && o.profiles[1].x0 == 3);
	ck_assert(o.profiles[2].kind == ProfileSpec::Line && o.profiles[2].x1 == 1279 && o.profiles[2].y1 == 959);
	ck_assert(o.png.scale_mm == 0.01 && o.png.offset_mm == -20);
	ck_assert(o.preview_opt.lo_mm == -1.5 && o.preview_opt.hi_mm == 12);
	OutputOptions f;
	ck_assert(parse_output_options({{"outputs", "png16"}, {"ascii", "1"}, {"organised", "1"}}, f).is_ok());
	ck_assert(f.ply && f.ply_opt.ascii && f.ply_opt.organised && f.height_png && !f.height_tiff);
	OutputOptions a;
	ck_assert(parse_output_options({{"outputs", "all"}}, a).is_ok());
	ck_assert(a.ply && a.height_png && a.height_tiff && a.mask && a.preview && a.report && !a.mesh && !a.ply_opt.ascii);
	// Bad values are Usage errors naming the option; out is left untouched.
	const std::map<std::string, std::string> bad[] = {
		{{"outputs", "ply,pcd"}}, {{"outputs", ""}},        {{"profile", "row:x"}},   {{"profile", " "}},
		{{"png-scale", "0"}},     {{"png-scale", "abc"}},   {{"png-offset", "1mm"}}, {{"range", "3:1"}},
		{{"range", "5"}},
	};
	for (const auto &b : bad) {
		OutputOptions t;
		Status s = parse_output_options(b, t);
		ck_assert_msg(s.code() == Error::Usage, "accepted %s=%s", b.begin()->first.c_str(),
			      b.begin()->second.c_str());
		ck_assert_msg(s.message().find("--" + b.begin()->first) != std::string::npos, "%s",
			      s.message().c_str());
		ck_assert(t.ply && t.profiles.empty());
	}
	for (const std::string &k : output_option_keys())
		ck_assert(std::string(output_options_help()).find("--" + k) != std::string::npos);
}
END_TEST

START_TEST(write_outputs_full_set)
{
	ScanResult r = synthetic(96, 64);
	std::string d = tmpdir() + "/new/sub"; // created if missing
	OutputOptions o;
	ck_assert(parse_output_options({{"outputs", "all,quality,mesh"}, {"profile", "row:10;line:0,0,95,63"}}, o).is_ok());
	std::vector<std::string> written;
	OutputSummary sum;
	ck_assert(write_outputs(r, o, d, &written, &sum).is_ok());
	// By name, then the manifest written last.
	const char *names[] = {"cloud.ply", "height.png", "height.tiff", "mask.png", "mesh.ply", "mesh.stl", "preview.png",
			       "profile_line_0_0_95_63.csv", "profile_line_0_0_95_63.png", "profile_row10.csv",
			       "profile_row10.png", "quality.tiff", "report.png", "summary.json"};
	ck_assert_uint_eq(written.size(), 14);
	for (size_t i = 0; i < 14; i++) {
		const std::string want = d + "/" + names[i];
		ck_assert_str_eq(written[i].c_str(), want.c_str());
		ck_assert(exists(written[i]));
	}
	ck_assert_uint_eq(list_dir(d).size(), 14); // no temporary files left
	ck_assert_uint_eq(list_dir(d + "/..").size(), 1); // nor beside the folder
	const std::string man = slurp(d + "/summary.json");
	ck_assert_msg(man.find("\"format\":\"fringe-result\"") == 1 && man.find("\"frame\":\"synthetic\"") != std::string::npos &&
			      man.find("{\"name\":\"cloud.ply\",\"bytes\":") != std::string::npos,
		      "%s", man.c_str());
	ck_assert(sum.ply_colour);
	ck_assert_uint_eq(sum.vertices, static_cast<size_t>(cv::countNonZero(r.height_mm == r.height_mm)));
	std::string props;
	std::vector<Vertex> v = parse_dump(independent_read(d + "/cloud.ply"), props);
	ck_assert_str_eq(props.c_str(), "properties x y z red green blue quality");
	ck_assert_uint_eq(v.size(), sum.vertices);
	// The cloud's quality and quality.tiff: the confidence / 255 where valid, NaN elsewhere.
	cv::Mat qt = cv::imread(d + "/quality.tiff", cv::IMREAD_UNCHANGED);
	ck_assert(qt.type() == CV_32FC1 && qt.size() == r.height_mm.size());
	size_t vi = 0;
	for (int y = 0; y < qt.rows; y++)
		for (int x = 0; x < qt.cols; x++) {
			float hq = qt.at<float>(y, x);
			if (!std::isfinite(r.height_mm.at<float>(y, x))) {
				ck_assert(std::isnan(hq));
				continue;
			}
			ck_assert(hq == r.decode.confidence.at<uint8_t>(y, x) / 255.0f);
			ck_assert(v[vi++].q == hq);
		}
	cv::Mat img = cv::imread(d + "/preview.png");
	ck_assert(!img.empty());
	// No height map: BadInput; nothing asked for but the cloud: works without.
	ScanResult nh = r;
	nh.height_mm.release();
	ck_assert(write_outputs(nh, o, d, nullptr).code() == Error::BadInput);
	OutputOptions only_ply;
	ck_assert(parse_output_options({{"outputs", "ply"}}, only_ply).is_ok());
	ck_assert(write_outputs(nh, only_ply, d, nullptr).is_ok());
	rm_rf(d.substr(0, d.size() - 8));
}
END_TEST

// Every writer, given a path it cannot create, fails with Error::Output and
// leaves no file.
START_TEST(writers_fail_cleanly_on_bad_folder)
{
	ScanResult r = synthetic(64, 48);
	std::string d = tmpdir();
	ck_assert(write_atomic_bytes(d + "/file", "x").is_ok());
	const std::string bad = d + "/file/sub"; // a folder under a regular file
	PlyOptions po;
	ck_assert(write_ply(bad + "/c.ply", r.points, r.frame, r.decode.quality, po).code() == Error::Output);
	ck_assert(write_height_png(bad + "/h.png", r.height_mm, HeightPngOptions()).code() == Error::Output);
	ck_assert(write_height_tiff(bad + "/h.tiff", r.height_mm).code() == Error::Output);
	ck_assert(write_mask_png(bad + "/m.png", r.height_mm).code() == Error::Output);
	ck_assert(write_preview(bad + "/p.png", r.height_mm, PreviewOptions()).code() == Error::Output);
	ck_assert(write_report(bad + "/r.png", r, ReportOptions()).code() == Error::Output);
	ProfileSpec ps;
	ck_assert(ProfileSpec::parse("row:3", ps).is_ok());
	ck_assert(write_profile(bad, r.height_mm, r.points, ps).code() == Error::Output);
	OutputOptions o;
	ck_assert(write_outputs(r, o, bad, nullptr).code() == Error::Output);
	ck_assert(write_outputs(r, o, d + "/file", nullptr).code() == Error::Output);
	ck_assert_uint_eq(list_dir(d).size(), 1);
	rm_rf(d);
}
END_TEST

// A full file system (RLIMIT_FSIZE: writes past the limit fail with EFBIG):
// each writer fails with Error::Output and leaves neither the file nor its
// temporary, and an existing file of that name is left as it was.
START_TEST(writers_fail_cleanly_when_full)
{
	ScanResult r = synthetic(160, 120);
	std::string d = tmpdir();
	ck_assert(write_atomic_bytes(d + "/cloud.ply", "old").is_ok());
	signal(SIGXFSZ, SIG_IGN);
	struct rlimit old, lim;
	ck_assert_int_eq(getrlimit(RLIMIT_FSIZE, &old), 0);
	lim = old;
	lim.rlim_cur = 1024; // every output of a 160 x 120 frame is larger
	ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &lim), 0);
	PlyOptions po;
	Status s[8];
	s[0] = write_ply(d + "/cloud.ply", r.points, r.frame, r.decode.quality, po);
	po.ascii = true;
	s[1] = write_ply(d + "/a.ply", r.points, r.frame, r.decode.quality, po);
	s[2] = write_height_png(d + "/h.png", r.height_mm, HeightPngOptions());
	s[3] = write_height_tiff(d + "/h.tiff", r.height_mm);
	s[4] = write_preview(d + "/p.png", r.height_mm, PreviewOptions());
	s[5] = write_report(d + "/r.png", r, ReportOptions());
	ProfileSpec ps;
	ck_assert(ProfileSpec::parse("line:0,0,159,119", ps).is_ok());
	s[6] = write_profile(d, r.height_mm, r.points, ps);
	s[7] = write_outputs(r, OutputOptions(), d + "/out", nullptr);
	ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &old), 0);
	for (int i = 0; i < 8; i++)
		ck_assert_msg(s[i].code() == Error::Output, "writer %d: %s (%s)", i, error_name(s[i].code()),
			      s[i].message().c_str());
	std::vector<std::string> left = list_dir(d);
	std::string all;
	for (const std::string &f : left)
		all += f + " ";
	ck_assert_msg(left.size() == 1, "left behind: %s", all.c_str()); // cloud.ply (old); out/ not published
	ck_assert(slurp(d + "/cloud.ply") == "old");
	rm_rf(d);
}
END_TEST

// A result folder is replaced as a whole, never mixed; what is not ours is
// refused and left alone; a symlink planted under an output name is
// replaced, not followed; temporary names of dead processes are removed.
START_TEST(result_dir_as_a_unit)
{
	ScanResult r = synthetic(64, 48);
	std::string d = tmpdir(), t = d + "/res";
	OutputOptions all, tiff;
	ck_assert(parse_output_options({{"outputs", "all"}}, all).is_ok());
	ck_assert(parse_output_options({{"outputs", "tiff"}}, tiff).is_ok());
	ck_assert(write_outputs(r, all, t, nullptr).is_ok());
	ck_assert_uint_eq(list_dir(t).size(), 7);
	ck_assert(write_outputs(r, tiff, t, nullptr).is_ok()); // the new set only
	std::vector<std::string> now = list_dir(t);
	std::sort(now.begin(), now.end());
	ck_assert_uint_eq(now.size(), 2);
	ck_assert_str_eq(now[0].c_str(), "height.tiff");
	ck_assert_str_eq(now[1].c_str(), "summary.json");
	ck_assert_uint_eq(list_dir(d).size(), 1); // the old set and the private folder are gone
	// A failing run (a plane missing) leaves the previous set as it was.
	ScanResult nh = r;
	nh.height_mm.release();
	ck_assert(write_outputs(nh, all, t, nullptr).code() == Error::BadInput);
	ck_assert_uint_eq(list_dir(t).size(), 2);
	// An unpublished ResultDir leaves nothing.
	{
		ResultDir rd;
		ck_assert(rd.open(d + "/never").is_ok());
		ck_assert(write_atomic_bytes(rd.path("a.txt"), "a").is_ok());
		ck_assert_uint_eq(list_dir(d).size(), 2);
	}
	ck_assert_uint_eq(list_dir(d).size(), 1);
	// A folder of other files, a symlink, a file: refused, untouched.
	ck_assert_int_eq(mkdir((d + "/mine").c_str(), 0755), 0);
	ck_assert(write_atomic_bytes(d + "/mine/notes.txt", "mine").is_ok());
	Status s = write_outputs(r, tiff, d + "/mine", nullptr);
	ck_assert_msg(s.code() == Error::Output && s.message().find("not a fringe result") != std::string::npos, "%s",
		      s.message().c_str());
	ck_assert_uint_eq(list_dir(d + "/mine").size(), 1);
	ck_assert_int_eq(symlink((d + "/mine").c_str(), (d + "/link").c_str()), 0);
	s = write_outputs(r, tiff, d + "/link", nullptr);
	ck_assert_msg(s.code() == Error::Output && s.message().find("symbolic link") != std::string::npos, "%s",
		      s.message().c_str());
	ck_assert(write_outputs(r, tiff, d + "/mine/notes.txt", nullptr).code() == Error::Output);
	ck_assert(slurp(d + "/mine/notes.txt") == "mine");
	// A symlink planted under an output file name is replaced, its target untouched.
	ck_assert_int_eq(symlink((d + "/mine/notes.txt").c_str(), (d + "/planted.txt").c_str()), 0);
	ck_assert(write_atomic_bytes(d + "/planted.txt", "new").is_ok());
	ck_assert(slurp(d + "/mine/notes.txt") == "mine");
	struct stat st;
	ck_assert_int_eq(lstat((d + "/planted.txt").c_str(), &st), 0);
	ck_assert(S_ISREG(st.st_mode));
	// Leftovers of a dead process (pid 4194301 is not running): removed by
	// the next result written beside them; a live process's are kept.
	ck_assert_int_eq(mkdir((d + "/.res.tmp-4194301-0123ab").c_str(), 0700), 0);
	ck_assert(write_atomic_bytes(d + "/.res.tmp-4194301-0123ab/height.png", "x").is_ok());
	ck_assert(write_atomic_bytes(d + "/.cloud.tmp4194302.ply", "x").is_ok());
	const std::string live = d + "/.other.tmp-" + std::to_string(getppid()) + "-00ff";
	ck_assert(write_atomic_bytes(live, "x").is_ok());
	ck_assert(write_outputs(r, tiff, t, nullptr).is_ok());
	ck_assert(!exists(d + "/.res.tmp-4194301-0123ab"));
	ck_assert(!exists(d + "/.cloud.tmp4194302.ply"));
	ck_assert(exists(live));
	rm_rf(d);
}
END_TEST

static Suite *outputs_suite()
{
	Suite *s = suite_create("outputs");
	TCase *ply = tcase_create("ply");
	tcase_set_timeout(ply, 60);
	tcase_add_test(ply, ply_binary_ascii_agree_with_independent_reader);
	tcase_add_test(ply, ply_organised);
	tcase_add_test(ply, mesh_from_grid);
	suite_add_tcase(s, ply);
	TCase *img = tcase_create("height images");
	tcase_add_test(img, png_crc_known_value);
	tcase_add_test(img, height_png16_round_trip_and_text);
	tcase_add_test(img, height_tiff_and_mask);
	suite_add_tcase(s, img);
	TCase *col = tcase_create("colour");
	tcase_add_test(col, colour_estimate_rows);
	tcase_add_test(col, colour_estimate_columns);
	tcase_add_test(col, colour_without_fringes);
	suite_add_tcase(s, col);
	TCase *pic = tcase_create("pictures");
	tcase_set_timeout(pic, 30);
	tcase_add_test(pic, profile_csv_matches_map);
	tcase_add_test(pic, preview_and_report_render);
	suite_add_tcase(s, pic);
	TCase *out = tcase_create("write_outputs");
	tcase_set_timeout(out, 30);
	tcase_add_test(out, output_options_parse);
	tcase_add_test(out, write_outputs_full_set);
	tcase_add_test(out, writers_fail_cleanly_on_bad_folder);
	tcase_add_test(out, result_dir_as_a_unit);
	tcase_add_test(out, writers_fail_cleanly_when_full);
	suite_add_tcase(s, out);
	return s;
}

int main()
{
	SRunner *sr = srunner_create(outputs_suite());
	srunner_run_all(sr, CK_NORMAL);
	int failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
