#include "calib/calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <system_error>
#include <thread>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "io/atomic_file.hpp"
#include "io/image_file.hpp"
#include "io/pattern_file.hpp"
#include "io/plane_codec.hpp"
#include "io/yaml_guard.hpp"

namespace fringe::calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char *kFormat = "fringe-calibration";
// The last line of every complete file; a missing one means truncation.
constexpr const char *kEndKey = "end";
constexpr const char *kEndValue = "fringe-calibration-end";

Status bad(const std::string &m) { return {Error::Calibration, "calibration: " + m}; }

// The projector model as the file's scalar list (key projector, names in
// projector_names).
constexpr const char *kProjectorNames = "coding_axis f_px c_px R00 R01 R02 R10 R11 R12 R20 R21 R22 C_x C_y C_z "
					"rms_px views corners";
std::vector<double> projector_values(const ProjectorModel &p)
{
	std::vector<double> v{double(p.coding_axis), p.f_px, p.c_px};
	for (int i = 0; i < 9; i++)
		v.push_back(p.R(i / 3, i % 3));
	for (int i = 0; i < 3; i++)
		v.push_back(p.C(i));
	v.push_back(p.rms_px);
	v.push_back(double(p.views));
	v.push_back(double(p.corners));
	return v;
}
Status projector_from_values(const std::vector<double> &v, ProjectorModel &p)
{
	if (v.size() != 18)
		return bad("wrong size: the projector model has " + std::to_string(v.size()) + " values, expected 18");
	for (double x : v)
		if (!std::isfinite(x))
			return bad("non-finite value (NaN or inf) in the projector model");
	p = ProjectorModel();
	if (v[0] != 0 && v[0] != 1)
		return bad("out of range: projector coding axis " + std::to_string(v[0]));
	p.coding_axis = int(v[0]);
	p.f_px = v[1];
	p.c_px = v[2];
	for (int i = 0; i < 9; i++)
		p.R(i / 3, i % 3) = v[3 + i];
	for (int i = 0; i < 3; i++)
		p.C(i) = v[12 + i];
	p.rms_px = v[15];
	p.views = int(v[16]);
	p.corners = long(v[17]);
	if (!(p.f_px > 0))
		return bad("out of range: projector focal length " + std::to_string(p.f_px) + " px");
	if ((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || !(p.R.determinant() > 0))
		return bad("the projector's R is not a rotation");
	if (!(p.C.z() > 0))
		return bad("the projector is not above the plane (C_z " + std::to_string(p.C.z()) + " mm)");
	p.fitted = true;
	return Status::ok();
}

// FNV-1a, 64 bit.
class Hasher {
public:
	void bytes(const void *p, size_t n)
	{
		const uint8_t *b = static_cast<const uint8_t *>(p);
		for (size_t i = 0; i < n; i++) {
			h_ ^= b[i];
			h_ *= 0x100000001b3ull;
		}
	}
	template <typename T> void pod(const T &v) { bytes(&v, sizeof v); }
	void str(const std::string &s)
	{
		pod(static_cast<uint64_t>(s.size()));
		bytes(s.data(), s.size());
	}
	void mat(const cv::Mat &m)
	{
		pod(static_cast<int32_t>(m.rows));
		pod(static_cast<int32_t>(m.cols));
		pod(static_cast<int32_t>(m.type()));
		for (int r = 0; r < m.rows; r++)
			bytes(m.ptr(r), m.cols * m.elemSize());
	}
	template <typename T> void vec(const std::vector<T> &v)
	{
		pod(static_cast<uint64_t>(v.size()));
		bytes(v.data(), v.size() * sizeof(T));
	}
	uint64_t value() const { return h_; }

private:
	uint64_t h_ = 0xcbf29ce484222325ull;
};

// The compact file (docs/FORMATS.md, "Calibration file"): magic, layout, header length,
// the text header, three map blocks, the end marker.
constexpr char kMagic[] = "\x89" "FCAL\r\n\x1a\n";
constexpr size_t kMagicLen = sizeof kMagic - 1;
constexpr uint32_t kCompactLayout = 1;
constexpr size_t kPreamble = kMagicLen + 8; // magic, layout u32, header bytes u32
constexpr char kTrailer[] = "FCAL-END";
constexpr size_t kTrailerLen = sizeof kTrailer - 1;
// The maps, in file order: the fields of struct fringe_height_px.
constexpr const char *kMapNames[3] = {"ref_q16", "s_q30", "m_um"};
constexpr size_t kNameLen = 8;                          // name, NUL padded
constexpr size_t kBlockHead = kNameLen + 4 + 4 + 4 + 8 + 8; // name, cols, rows, coding, bytes, CRC-32
// Their codings (io/plane_codec.hpp): s_q30 by coding 2 with m_um as its
// partner, the others by coding 1 (which an s_q30 of layout 1 files has).
constexpr uint32_t kCodings[3] = {1, 2, 1};
constexpr int kPartner[3] = {-1, 2, -1}; // the map a coding 2 map is predicted with

bool is_compact(const std::string &bytes) { return bytes.compare(0, kMagicLen, kMagic) == 0; }

// A map block's checksum: CRC-32 (zlib's, a few GB/s) of its head up to the
// checksum field and its data.
uint64_t block_crc(const char *head, const char *data, size_t size)
{
	uLong c = crc32(0L, reinterpret_cast<const Bytef *>(head), kBlockHead - 8);
	for (size_t at = 0; at < size;) { // crc32 takes at most UINT_MAX bytes at a time
		const uInt n = static_cast<uInt>(std::min<size_t>(size - at, 1u << 30));
		c = crc32(c, reinterpret_cast<const Bytef *>(data + at), n);
		at += n;
	}
	return c;
}

void put32(std::string &s, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		s += static_cast<char>(v >> (8 * i));
}
void put64(std::string &s, uint64_t v)
{
	for (int i = 0; i < 8; i++)
		s += static_cast<char>(v >> (8 * i));
}
uint64_t get_le(const char *p, int n)
{
	uint64_t v = 0;
	for (int i = n - 1; i >= 0; i--)
		v = v << 8 | static_cast<uint8_t>(p[i]);
	return v;
}

std::string hex64(uint64_t v)
{
	char b[17];
	std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
	return b;
}

} // namespace

const char *model_name(ModelType t)
{
	switch (t) {
	case ModelType::None: return "none";
	case ModelType::Geometric: return "geometric";
	case ModelType::PerPixel: return "per-pixel";
	}
	return "unknown";
}

std::string utc_now_iso8601()
{
	std::time_t t = std::time(nullptr);
	std::tm tm{};
	gmtime_r(&t, &tm);
	char b[32];
	std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
	return b;
}

cv::Mat Calibration::reference_fringes() const
{
	if (!reference.compact)
		return phase_to_fringes(reference.measured_q16);
	PixelFrame frame(width, height, &camera);
	cv::Mat f = reference.model.render(frame);
	const double top = static_cast<double>(pattern.count);
	for (int v = 0; v < f.rows; v++) {
		double *p = f.ptr<double>(v);
		const uint8_t *c = reference.coverage.empty() ? nullptr : reference.coverage.ptr<uint8_t>(v);
		for (int u = 0; u < f.cols; u++)
			if ((c && !c[u]) || !(p[u] >= 0.0 && p[u] < top))
				p[u] = kNaN;
	}
	return f;
}

Status Calibration::build()
{
	height_px.assign(size_t(width) * height, fringe_height_px{FRINGE_PHASE_INVALID, 0, 0});
	height_valid = 0;
	if (a.empty() || b.empty())
		return bad("no height model");
	cv::Mat ref = reference_fringes();
	for (int v = 0; v < static_cast<int>(height); v++)
		for (int u = 0; u < static_cast<int>(width); u++) {
			double pr = ref.at<double>(v, u);
			double aa = a.at<float>(v, u), bb = b.at<float>(v, u);
			if (!std::isfinite(pr) || aa == 0.0 || bb == 0.0)
				continue;
			uint32_t q16 = static_cast<uint32_t>(std::lround(pr * 65536.0));
			fringe_height_px px;
			if (fringe_height_px_from_model(aa, bb, q16, &px) == 0) {
				height_px[size_t(v) * width + u] = px;
				height_valid++;
			}
		}
	if (height_valid == 0)
		return bad("the height model is usable at no pixel");
	build_rays();
	return Status::ok();
}

void Calibration::build_rays(bool exact)
{
	// Camera rays, so a point costs two multiply-adds at run time:
	// X = C + (h - C_z) * (d_x / d_z, d_y / d_z, 1) for the pixel's ray d,
	// NaN where the ray does not reach the plane.
	ray_xy.assign(camera.valid() ? size_t(width) * height * 2 : 0, std::numeric_limits<float>::quiet_NaN());
	if (ray_xy.empty())
		return;
	// A ray costs an undistortion (up to 20 iterations). Unless exact, the
	// rays are computed exactly at the corners of cells of kCell x kCell
	// pixels and interpolated bilinearly inside. Bilinear interpolation
	// reproduces 1, u, v and u v; for a function quadratic within the cell
	// its error is largest at the cell's centre or the middle of an edge,
	// so the cell is checked there (exact against interpolated): if a ray
	// is off by more than tol (kRayToleranceMm over the largest distance
	// |h - C_z| in the volume) or any of these rays misses the plane, the
	// cell is split in four, down to 2 x 2, below that exact per pixel.
	constexpr uint32_t kCell = 16;
	const double reach = std::max(std::abs(volume_mm[0] - camera.C.z()), std::abs(volume_mm[1] - camera.C.z()));
	const double tol = kRayToleranceMm / std::max(reach, 1.0);
	// The ray d's (d_x / d_z, d_y / d_z); false where it misses the plane.
	auto to_plane = [this](const Eigen::Vector3d &d, double &x, double &y) {
		if (!(std::abs(d.z()) > 1e-9 && d.z() * (0.0 - camera.C.z()) > 0))
			return false;
		x = d.x() / d.z();
		y = d.y() / d.z();
		return true;
	};
	auto ray = [&](double u, double v, double &x, double &y) { return to_plane(camera.ray(u, v), x, y); };
	auto exact_rows = [&](uint32_t u0, uint32_t u1, uint32_t v0, uint32_t v1) {
		constexpr int L = CameraModel::kRayLanes;
		double u[L];
		Eigen::Vector3d d[L];
		for (uint32_t v = v0; v < v1; v++)
			for (uint32_t x0 = u0; x0 < u1; x0 += L) {
				const int n = static_cast<int>(std::min<uint32_t>(L, u1 - x0));
				for (int l = 0; l < n; l++)
					u[l] = double(x0 + l);
				camera.rays(u, double(v), n, d);
				for (int l = 0; l < n; l++) {
					const size_t i = size_t(v) * width + x0 + l;
					double x, y;
					if (to_plane(d[l], x, y)) {
						ray_xy[2 * i] = static_cast<float>(x);
						ray_xy[2 * i + 1] = static_cast<float>(y);
					}
				}
			}
	};
	// The cell of g x g pixels at (u0, v0), clipped to the image.
	std::function<void(uint32_t, uint32_t, uint32_t)> cell = [&](uint32_t u0, uint32_t v0, uint32_t g) {
		const uint32_t u1 = std::min(width, u0 + g), v1 = std::min(height, v0 + g);
		if (g <= 2)
			return exact_rows(u0, u1, v0, v1);
		const double U = u0, V = v0, G = g;
		double cx[4], cy[4]; // corners: (U, V), (U + G, V), (U, V + G), (U + G, V + G)
		bool ok = true;
		for (int j = 0; j < 4 && ok; j++)
			ok = ray(U + (j & 1) * G, V + (j >> 1) * G, cx[j], cy[j]);
		// Checked at the centre and the four edges' middles, (s, t) in cell units.
		static constexpr double kCheck[5][2] = {{0.5, 0.5}, {0.5, 0}, {0, 0.5}, {1, 0.5}, {0.5, 1}};
		for (int j = 0; j < 5 && ok; j++) {
			const double s = kCheck[j][0], t = kCheck[j][1];
			double x, y;
			ok = ray(U + s * G, V + t * G, x, y);
			const double ix = (1 - t) * ((1 - s) * cx[0] + s * cx[1]) + t * ((1 - s) * cx[2] + s * cx[3]);
			const double iy = (1 - t) * ((1 - s) * cy[0] + s * cy[1]) + t * ((1 - s) * cy[2] + s * cy[3]);
			ok = ok && std::hypot(x - ix, y - iy) <= tol;
		}
		if (!ok) {
			const uint32_t h = g / 2;
			for (uint32_t j = 0; j < 4; j++)
				if (u0 + (j & 1) * h < u1 && v0 + (j >> 1) * h < v1)
					cell(u0 + (j & 1) * h, v0 + (j >> 1) * h, h);
			return;
		}
		for (uint32_t v = v0; v < v1; v++) {
			const double t = (v - V) / G;
			const double lx = (1 - t) * cx[0] + t * cx[2], rx = (1 - t) * cx[1] + t * cx[3];
			const double ly = (1 - t) * cy[0] + t * cy[2], ry = (1 - t) * cy[1] + t * cy[3];
			for (uint32_t u = u0; u < u1; u++) {
				const double s = (u - U) / G;
				const size_t i = size_t(v) * width + u;
				ray_xy[2 * i] = static_cast<float>(lx + s * (rx - lx));
				ray_xy[2 * i + 1] = static_cast<float>(ly + s * (ry - ly));
			}
		}
	};
	// Bands of cell rows on the machine's cores (each cell is its own: any
	// split gives the same values).
	auto band = [&](uint32_t r0, uint32_t r1) {
		for (uint32_t r = r0; r < r1; r++) {
			if (exact)
				exact_rows(0, width, r * kCell, std::min(height, (r + 1) * kCell));
			else
				for (uint32_t u0 = 0; u0 < width; u0 += kCell)
					cell(u0, r * kCell, kCell);
		}
	};
	const uint32_t rows = (height + kCell - 1) / kCell;
	const uint32_t bands = std::max(1u, std::min({std::thread::hardware_concurrency(), 8u, rows / 4}));
	std::vector<std::thread> workers;
	try {
		for (uint32_t j = 1; j < bands; j++)
			workers.emplace_back(band, rows * j / bands, rows * (j + 1) / bands);
	} catch (const std::system_error &) { // no thread: this one does the rest
	}
	band(0, workers.empty() ? rows : rows / bands);
	const uint32_t done = workers.empty() ? rows : rows * uint32_t(workers.size() + 1) / bands;
	for (std::thread &t : workers)
		t.join();
	if (done < rows)
		band(done, rows);
}

fringe_height_map Calibration::height_map() const
{
	fringe_height_map m{};
	m.width = width;
	m.height = height;
	m.px = height_px.data();
	m.zmin_um = static_cast<int32_t>(std::lround(volume_mm[0] * 1000.0));
	m.zmax_um = static_cast<int32_t>(std::lround(volume_mm[1] * 1000.0));
	return m;
}

void default_volume(const std::vector<double> &heights, double volume_mm[2])
{
	double lo = 0, hi = 0;
	for (double h : heights) {
		lo = std::min(lo, h);
		hi = std::max(hi, h);
	}
	const double margin = std::max(10.0, 1.5 * (hi - lo));
	volume_mm[0] = lo - margin;
	volume_mm[1] = hi + margin;
}

fringe_decode_config decode_config(const Calibration &cal)
{
	fringe_decode_config c{};
	c.pattern = &cal.pattern;
	c.mode = FRINGE_MODE_COLOUR;
	c.width = cal.width;
	c.height = cal.height;
	c.orientation = cal.pattern.orientation;
	c.period_q16 = cal.period_q16;
	c.demod = cal.demod;
	c.classify.k = cal.k;
	for (int i = 0; i < FRINGE_MAX_K && i < 6; i++)
		c.classify.centre_turn16[i] = cal.hue_centre_turn16[i];
	if (cal.phase_corr.size() == FRINGE_PHASE_CORR_SIZE)
		c.phase_corr_turn16 = cal.phase_corr.data();
	if (cal.colour_mix.measured && cal.colour_stage)
		c.colour = colour_stage_config(cal.colour_mix);
	return c;
}

Status make_decoder(const Calibration &cal, Decoder &dec, unsigned threads)
{
	return dec.init(decode_config(cal), threads);
}

Status render_pattern(const fringe_pattern &pat, const std::vector<uint8_t> &profile, RgbImage &out)
{
	uint32_t len = pat.orientation == FRINGE_HORIZONTAL ? pat.height : pat.width;
	if (!profile.empty() && profile.size() != size_t(3) * len)
		return {Error::Internal, "render_pattern: profile has " + std::to_string(profile.size()) +
						 " bytes, the pattern needs " + std::to_string(3 * len)};
	return fringe::render_pattern(pat, profile.empty() ? nullptr : profile.data(), out);
}

// The camera-side fringe spacing of a frame against the calibration's, as
// seen - 1 (0.25: 25 % wider), from the median width of the complete fringes
// the decoder found (DecodeResult::period_q16); NaN when too few showed. Not
// a verdict by itself: a plane tilted by 35 degrees changes it by about 15 %
// (more or less with its side), heights within a scanner's range by a few per
// cent (the shipped scenes: -5 % .. +1 %); it names the likely cause when the
// heights do not fit the head.
static double period_change(const Calibration &cal, const ScanResult &r)
{
	if (r.decode.period_q16 == 0 || cal.period_q16 == 0)
		return kNaN;
	return double(r.decode.period_q16) / double(cal.period_q16) - 1.0;
}

// Another pattern's fringes are wider or narrower than the calibration's by
// more than this; with heights outside the volume, the message says so.
constexpr double kPeriodTolerance = 0.15;

Status check_frame(const Calibration &, const ScanResult &r)
{
	if (r.decode.valid == 0)
		return {Error::NoFringes, (r.source.empty() ? std::string("frame") : r.source) +
						  ": no pixel could be decoded (black, saturated, out of focus, or "
						  "not lit by this calibration's pattern); nothing written"};
	return Status::ok();
}

Status apply_begin(const Calibration &cal, ScanResult &res)
{
	if (cal.height_px.size() != size_t(cal.width) * cal.height)
		return bad("height map not built (call build() or load())");
	res.height_mm.create(int(cal.height), int(cal.width), CV_32FC1);
	res.points.create(int(cal.height), int(cal.width), CV_32FC3);
	return Status::ok();
}

Status apply_rows(const Calibration &cal, ScanResult &res, uint32_t y0, uint32_t y1, ApplyCounts &n)
{
	const int w = static_cast<int>(cal.width);
	fringe_height_map map = cal.height_map();
	uint8_t *flags = res.decode.flags.empty() ? nullptr : res.decode.flags.data;
	// libfringe's int32 um go into the float plane, each converted in place.
	int32_t *hum = reinterpret_cast<int32_t *>(res.height_mm.data);
	int32_t valid = fringe_height_rows(&map, reinterpret_cast<const uint32_t *>(res.decode.phase.data), flags, y0,
					   y1, hum);
	if (valid < 0)
		return {Error::Internal, std::string("height: ") + fringe_strerror(valid)};
	n.valid += valid;
	const float nanf = std::numeric_limits<float>::quiet_NaN();
	const bool cam = cal.ray_xy.size() == size_t(w) * cal.height * 2;
	const double cx = cal.camera.C.x(), cy = cal.camera.C.y(), cz = cal.camera.C.z();
	for (int v = int(y0); v < int(y1); v++) {
		float *hp = res.height_mm.ptr<float>(v);
		cv::Vec3f *pp = res.points.ptr<cv::Vec3f>(v);
		uint32_t *ph = res.decode.phase.ptr<uint32_t>(v);
		const uint8_t *fl = flags ? flags + size_t(v) * w : nullptr;
		uint8_t *conf = res.decode.confidence.empty() ? nullptr : res.decode.confidence.ptr<uint8_t>(v);
		const float *ray = cam ? &cal.ray_xy[size_t(v) * w * 2] : nullptr;
		long out_of_volume = 0; // counted here, not in n: the bands' counts share a cache line
		for (int u = 0; u < w; u++) {
			int32_t um;
			std::memcpy(&um, &hp[u], sizeof um);
			const uint8_t f = fl ? fl[u] : uint8_t(FRINGE_PX_VALID);
			out_of_volume += (f & FRINGE_PX_RANGE) != 0;
			if (um == FRINGE_HEIGHT_INVALID || !(f & FRINGE_PX_VALID)) {
				hp[u] = nanf;
				pp[u] = cv::Vec3f(nanf, nanf, nanf);
				ph[u] = FRINGE_PHASE_INVALID; // the phase plane agrees with the flags (outside the volume too)
				if (conf)
					conf[u] = 0;
				continue;
			}
			double hmm = um / 1000.0;
			hp[u] = static_cast<float>(hmm);
			const float *r = ray ? ray + size_t(u) * 2 : nullptr;
			if (r && std::isfinite(r[0]))
				pp[u] = cv::Vec3f(static_cast<float>(cx + (hmm - cz) * r[0]),
						  static_cast<float>(cy + (hmm - cz) * r[1]), static_cast<float>(hmm));
			else
				pp[u] = cv::Vec3f(nanf, nanf, nanf);
		}
		n.out_of_volume += out_of_volume;
	}
	return Status::ok();
}

Status apply_end(const Calibration &cal, ScanResult &res, const ApplyCounts &n)
{
	res.projector_period_px = cal.pattern.period_q16 / 65536.0;
	if (res.decode.flags.empty() || fringe_height_check(uint64_t(n.valid), uint64_t(n.out_of_volume)) != FRINGE_ERR_MISMATCH)
		return Status::ok();
	res.height_mm.release();
	res.points.release();
	const std::string src = res.source.empty() ? std::string("frame") : res.source;
	const double share = 100.0 * double(n.out_of_volume) / double(n.out_of_volume + n.valid);
	const double dp = period_change(cal, res);
	char m[480];
	if (std::isfinite(dp) && std::fabs(dp) > kPeriodTolerance)
		std::snprintf(m, sizeof m,
			      ": %.0f %% of the decoded pixels give heights outside the calibration's measurement "
			      "volume (%.1f .. %.1f mm) and the fringes are %+.0f %% wider than calibrated: a frame of "
			      "another pattern, or the wrong calibration; nothing written",
			      share, cal.volume_mm[0], cal.volume_mm[1], 100.0 * dp);
	else
		std::snprintf(m, sizeof m,
			      ": %.0f %% of the decoded pixels give heights outside the calibration's measurement "
			      "volume (%.1f .. %.1f mm): a frame the calibration does not fit (scaled by another lens "
			      "or camera distance, flipped, the pattern image itself, another head), or a scene "
			      "outside the volume (calibrate with --volume); nothing written",
			      share, cal.volume_mm[0], cal.volume_mm[1]);
	return {Error::NoFringes, src + m};
}

Status apply(const Calibration &cal, ScanResult &res)
{
	const DecodeResult &d = res.decode;
	if (d.phase.empty() || d.phase.cols != static_cast<int>(cal.width) || d.phase.rows != static_cast<int>(cal.height))
		return bad("decoded frame is " + std::to_string(d.phase.cols) + "x" + std::to_string(d.phase.rows) +
			   ", the calibration is for " + std::to_string(cal.width) + "x" + std::to_string(cal.height));
	ApplyCounts n;
	Status s = apply_begin(cal, res);
	if (s)
		s = apply_rows(cal, res, 0, cal.height, n);
	return s ? apply_end(cal, res, n) : s;
}

// ---- the file ------------------------------------------------------------

uint64_t content_hash(const Calibration &c, const std::vector<uint64_t> *map_digests)
{
	Hasher H;
	H.pod(static_cast<int32_t>(kFileVersion));
	H.str(c.created);
	H.str(c.note);
	H.pod(c.width);
	H.pod(c.height);
	const fringe_pattern &p = c.pattern;
	H.pod(p.width);
	H.pod(p.height);
	H.pod(p.orientation);
	H.pod(p.period_q16);
	H.pod(p.k);
	H.pod(p.n);
	H.pod(p.v_lo);
	H.pod(p.v_hi);
	H.bytes(p.colors, sizeof p.colors);
	H.pod(p.count);
	H.bytes(p.seq, std::min<size_t>(p.count, FRINGE_MAX_FRINGES));
	H.vec(c.profile);
	H.pod(c.k);
	H.bytes(c.hue_centre_turn16, sizeof c.hue_centre_turn16);
	H.pod(c.period_q16);
	H.pod(c.demod);
	H.vec(c.phase_corr);
	if (c.colour_mix.measured) { // absent from older files, so hashed only when present
		H.bytes(c.colour_mix.m, sizeof c.colour_mix.m);
		H.pod(c.colour_stage);
	}
	H.pod(c.reference.compact);
	H.bytes(c.reference.model.p, sizeof c.reference.model.p);
	H.pod(c.reference.model.uses_camera);
	H.pod(c.reference.model_rms_percent);
	if (!map_digests) {
		H.mat(c.reference.measured_q16);
		H.mat(c.reference.coverage);
	}
	H.pod(static_cast<int32_t>(c.model));
	const GeometricModel &g = c.geometric;
	for (double v : {g.h_p, g.h_c, g.q, g.X_p, g.C_s, g.A, g.B, g.u0, g.u1, g.axis[0], g.axis[1],
			 g.ref_fit_rms_fringes})
		H.pod(v);
	H.pod(g.h_c_fitted);
	H.vec(g.target_rms_mm);
	if (!map_digests) {
		H.mat(c.a);
		H.mat(c.b);
	} else {
		H.vec(*map_digests); // the compact file's map blocks' CRC-32s
	}
	const CameraModel &m = c.camera;
	H.pod(m.width);
	H.pod(m.height);
	for (double v : {m.fx, m.fy, m.cx, m.cy, m.k1, m.k2})
		H.pod(v);
	if (m.p1 != 0 || m.p2 != 0 || m.k3 != 0) // hashed only when present: files without them keep their checksum
		for (double v : {m.p1, m.p2, m.k3})
			H.pod(v);
	for (int i = 0; i < 9; i++)
		H.pod(m.R(i / 3, i % 3));
	for (int i = 0; i < 3; i++)
		H.pod(m.C(i));
	if (c.projector.fitted) // absent from older files, so hashed only when present
		for (double v : projector_values(c.projector))
			H.pod(v);
	H.vec(c.target_heights_mm);
	H.vec(c.target_rms_mm);
	H.pod(c.phase_error_percent);
	H.pod(c.volume_mm[0]);
	H.pod(c.volume_mm[1]);
	return H.value();
}

namespace {

void write_doubles(cv::FileStorage &fs, const char *key, const std::vector<double> &v)
{
	fs << key << "[:";
	for (double x : v)
		fs << x;
	fs << "]";
}

// Base64 mode cannot write an empty array: an empty list instead, and an
// empty matrix is left out (it reads back as empty).
template <typename T> void write_vec(cv::FileStorage &fs, const char *key, const std::vector<T> &v)
{
	if (v.empty())
		fs << key << "[" << "]";
	else
		fs << key << v;
}

void write_mat(cv::FileStorage &fs, const char *key, const cv::Mat &m)
{
	if (!m.empty())
		fs << key << m;
}

// The text form: every field of c, with the per-pixel maps when
// maps_inline (the YAML file), without them for the compact file's header.
// The one writer of the fields for both forms.
Status write_text(const Calibration &c, bool maps_inline, uint64_t checksum, std::string &text)
{
	try {
		cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::BASE64);
		fs << "format" << kFormat;
		fs << "version" << kFileVersion;
		fs << "created" << c.created;
		fs << "note" << c.note;
		fs << "camera_width" << static_cast<int>(c.width) << "camera_height" << static_cast<int>(c.height);
		const fringe_pattern &p = c.pattern;
		fs << "pattern" << "{";
		fs << "width" << static_cast<int>(p.width) << "height" << static_cast<int>(p.height);
		fs << "orientation" << static_cast<int>(p.orientation);
		fs << "period_q16" << static_cast<double>(p.period_q16);
		fs << "k" << p.k << "n" << p.n << "v_lo" << p.v_lo << "v_hi" << p.v_hi;
		fs << "colors" << std::vector<uint8_t>(&p.colors[0][0], &p.colors[0][0] + sizeof p.colors);
		fs << "count" << static_cast<int>(p.count);
		fs << "seq" << std::vector<uint8_t>(p.seq, p.seq + std::min<uint32_t>(p.count, FRINGE_MAX_FRINGES));
		fs << "}";
		write_vec(fs, "profile", c.profile);
		fs << "hue_k" << c.k;
		fs << "hue_centre_turn16" << std::vector<int>(c.hue_centre_turn16, c.hue_centre_turn16 + FRINGE_MAX_K);
		fs << "period_q16" << static_cast<double>(c.period_q16);
		fs << "demod" << static_cast<int>(c.demod);
		write_vec(fs, "phase_corr_turn16", std::vector<int>(c.phase_corr.begin(), c.phase_corr.end()));
		if (c.colour_mix.measured) {
			write_doubles(fs, "colour_mixing", std::vector<double>(&c.colour_mix.m[0][0], &c.colour_mix.m[0][0] + 9));
			fs << "colour_stage" << static_cast<int>(c.colour_stage);
		}
		fs << "reference" << "{";
		fs << "compact" << static_cast<int>(c.reference.compact);
		write_doubles(fs, "model", std::vector<double>(c.reference.model.p, c.reference.model.p + 5));
		fs << "model_uses_camera" << static_cast<int>(c.reference.model.uses_camera);
		fs << "model_rms_percent" << c.reference.model_rms_percent;
		if (maps_inline) {
			write_mat(fs, "measured_q16", c.reference.measured_q16);
			write_mat(fs, "coverage", c.reference.coverage);
		}
		fs << "}";
		fs << "model" << "{";
		fs << "type" << model_name(c.model);
		const GeometricModel &g = c.geometric;
		write_doubles(fs, "geometric", {g.h_p, g.h_c, g.q, g.X_p, g.C_s, g.A, g.B, g.u0, g.u1, g.axis[0],
						g.axis[1], g.ref_fit_rms_fringes});
		fs << "geometric_names" << "h_p h_c q X_p C_s A B u0 u1 axis_x axis_y ref_fit_rms_fringes";
		fs << "h_c_fitted" << static_cast<int>(g.h_c_fitted);
		write_doubles(fs, "geometric_target_rms_mm", g.target_rms_mm);
		if (maps_inline) {
			write_mat(fs, "a", c.a);
			write_mat(fs, "b", c.b);
		}
		fs << "}";
		const CameraModel &m = c.camera;
		fs << "camera" << "{";
		fs << "width" << static_cast<int>(m.width) << "height" << static_cast<int>(m.height);
		if (m.p1 != 0 || m.p2 != 0 || m.k3 != 0)
			write_doubles(fs, "intrinsics", {m.fx, m.fy, m.cx, m.cy, m.k1, m.k2, m.p1, m.p2, m.k3});
		else
			write_doubles(fs, "intrinsics", {m.fx, m.fy, m.cx, m.cy, m.k1, m.k2});
		cv::Mat R(3, 3, CV_64FC1), C(3, 1, CV_64FC1);
		for (int i = 0; i < 9; i++)
			R.at<double>(i / 3, i % 3) = m.R(i / 3, i % 3);
		for (int i = 0; i < 3; i++)
			C.at<double>(i) = m.C(i);
		fs << "R" << R << "C" << C;
		fs << "}";
		if (c.projector.fitted) {
			write_doubles(fs, "projector", projector_values(c.projector));
			fs << "projector_names" << kProjectorNames;
		}
		fs << "report" << "{";
		write_doubles(fs, "target_heights_mm", c.target_heights_mm);
		write_doubles(fs, "target_rms_mm", c.target_rms_mm);
		fs << "phase_error_percent" << c.phase_error_percent;
		fs << "}";
		write_doubles(fs, "volume_mm", {c.volume_mm[0], c.volume_mm[1]});
		fs << "checksum" << hex64(checksum);
		fs << kEndKey << kEndValue;
		text = fs.releaseAndGetString();
	} catch (const cv::Exception &e) {
		return {Error::Output, "calibration: cannot serialise: " + std::string(e.what())};
	}
	return Status::ok();
}

} // namespace

Status to_text(const Calibration &c, std::string &text)
{
	return write_text(c, true, content_hash(c), text);
}

Status to_compact(const Calibration &c, std::string &bytes)
{
	const size_t n = size_t(c.width) * c.height;
	if (n == 0 || c.height_px.size() != n)
		return {Error::Internal, "calibration: no height map to write"};
	std::vector<uint32_t> planes[3];
	for (int k = 0; k < 3; k++) {
		planes[k].resize(n);
		for (size_t i = 0; i < n; i++) {
			const fringe_height_px &p = c.height_px[i];
			planes[k][i] = k == 0 ? p.ref_phase_q16 : static_cast<uint32_t>(k == 1 ? p.s_q30 : p.m_um);
		}
	}
	std::vector<uint64_t> digests;
	std::string blocks;
	for (int k = 0; k < 3; k++) {
		std::string block(kNameLen, '\0');
		block.replace(0, std::strlen(kMapNames[k]), kMapNames[k]);
		put32(block, c.width);
		put32(block, c.height);
		put32(block, kCodings[k]);
		std::string data;
		Status s = encode_plane(planes[k].data(), c.width, c.height, data,
					kCodings[k] == 2 ? planes[kPartner[k]].data() : nullptr);
		if (!s)
			return s;
		put64(block, data.size());
		const uint64_t crc = block_crc(block.data(), data.data(), data.size());
		digests.push_back(crc);
		put64(block, crc);
		blocks += block;
		blocks += data;
	}
	std::string text;
	Status s = write_text(c, false, content_hash(c, &digests), text);
	if (!s)
		return s;
	bytes.assign(kMagic, kMagicLen);
	put32(bytes, kCompactLayout);
	put32(bytes, static_cast<uint32_t>(text.size()));
	bytes += text;
	bytes += blocks;
	bytes.append(kTrailer, kTrailerLen);
	return Status::ok();
}

bool is_yaml_name(const std::string &path)
{
	auto ends = [&](const char *e) {
		size_t n = std::strlen(e);
		return path.size() > n && path.compare(path.size() - n, n, e) == 0;
	};
	return ends(".yaml") || ends(".yml");
}

Status save(const Calibration &c, const std::string &path)
{
	std::string text;
	const bool yaml = is_yaml_name(path);
	if (yaml && (c.a.empty() || c.b.empty()))
		return {Error::Calibration, "calibration " + path + ": not written: this calibration came from a compact "
					    "file, which holds the library's fixed-point maps and not the model's a and "
					    "b; it cannot be written as YAML (keep the compact file)"};
	Status s = yaml ? to_text(c, text) : to_compact(c, text);
	if (!s)
		return s;
	// Never write a file that its own loader refuses (a NaN out of a fit
	// reads back as "altered or damaged").
	Calibration back;
	Status v = load_from_string(text, back, c.width, c.height);
	if (!v)
		return {Error::Calibration, "calibration " + path + ": not written, it would not load back: " + v.message()};
	if (back.height_px.size() != c.height_px.size() ||
	    std::memcmp(back.height_px.data(), c.height_px.data(), c.height_px.size() * sizeof(fringe_height_px)) != 0)
		return {Error::Internal, "calibration " + path + ": not written, its maps do not read back the same"};
	return write_atomic_bytes(path, text).context("calibration " + path);
}

namespace {

bool read_doubles(const cv::FileNode &n, std::vector<double> &v)
{
	v.clear();
	if (!n.isSeq())
		return n.empty();
	for (const auto &e : n)
		v.push_back(static_cast<double>(e));
	return true;
}

bool all_finite(const cv::Mat &m)
{
	if (m.empty())
		return true;
	if (m.depth() != CV_32F && m.depth() != CV_64F)
		return true;
	cv::Mat d;
	m.convertTo(d, CV_64F);
	for (int r = 0; r < d.rows; r++) {
		const double *p = d.ptr<double>(r);
		for (int i = 0; i < d.cols * d.channels(); i++)
			if (!std::isfinite(p[i]))
				return false;
	}
	return true;
}

} // namespace

namespace {

// The file's size limit follows from its camera. The YAML file's per-pixel
// maps take about 20 bytes per pixel (a, b as float, the reference phase as
// int32 and its coverage byte: 13 bytes in base64 lines; 24.6 MB measured at
// 1280 x 960), so 32 bytes per pixel; the compact file's three maps at most
// zlib's bound on 12 bytes per pixel, so 13; and 4 MiB for the rest. The
// camera size is read from the head of the file (camera_width,
// camera_height lines); a head without them gets the limit of the largest
// frame (64 Mpx).
size_t size_limit(const std::string &path)
{
	const uint64_t max_px = uint64_t(1) << 26;
	uint64_t px = max_px;
	std::string head;
	int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd >= 0) {
		struct stat st;
		char b[2048];
		ssize_t n = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? read(fd, b, sizeof b) : -1;
		close(fd);
		if (n > 0)
			head.assign(b, size_t(n));
	}
	size_t w = head.find("\ncamera_width: "), h = head.find("\ncamera_height: ");
	if (w != std::string::npos && h != std::string::npos) {
		uint64_t cw = std::strtoull(head.c_str() + w + 15, nullptr, 10);
		uint64_t ch = std::strtoull(head.c_str() + h + 16, nullptr, 10);
		if (cw > 0 && ch > 0 && cw <= max_px && ch <= max_px && cw * ch <= max_px)
			px = cw * ch;
	}
	return size_t((is_compact(head) ? 13 : 32) * px + (uint64_t(4) << 20));
}

} // namespace

Status load(const std::string &path, Calibration &cal, uint32_t ew, uint32_t eh)
{
	std::string text;
	// Either form; the YAML text is vetted by the loader (check_yaml_text).
	Status s = read_file_bytes(path, text, size_limit(path));
	if (s.code() == Error::NotFound)
		return {Error::NotFound, "calibration: cannot open " + path};
	if (!s)
		return bad(s.message());
	return load_from_string(text, cal, ew, eh).context(path);
}

namespace {

// Checks 1 to 5 of the text (the whole YAML file, or the compact file's
// header) into c; checksum gets the stored one. The per-pixel maps are
// required when maps_inline.
Status parse_text(const std::string &text, Calibration &c, std::string &checksum, uint32_t ew, uint32_t eh,
		  bool maps_inline)
{
	// 1. Complete? A file cut anywhere loses its last line.
	{
		std::string tail = std::string(kEndKey) + ": " + kEndValue;
		size_t e = text.find_last_not_of(" \t\r\n");
		if (text.empty() || e == std::string::npos || e + 1 < tail.size() ||
		    text.compare(e + 1 - tail.size(), tail.size(), tail) != 0)
			return bad("the file is truncated (" + std::to_string(text.size()) +
				   " bytes, its end marker is missing)");
	}
	{
		Status g = check_yaml_text(text, "the file");
		if (!g)
			return bad(g.message());
	}
	try {
		cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
		if (!fs.isOpened())
			return bad("not a YAML file");
		// 2. Format and version.
		if (static_cast<std::string>(fs["format"]) != kFormat)
			return bad("not a fringe calibration file (format key missing or wrong)");
		if (fs["version"].empty() || !fs["version"].isInt())
			return bad("the file has no version");
		int ver = static_cast<int>(fs["version"]);
		if (ver != kFileVersion)
			return bad("file version " + std::to_string(ver) + ", this program reads version " +
				   std::to_string(kFileVersion) + ": calibrate again");
		c.created = static_cast<std::string>(fs["created"]);
		c.note = static_cast<std::string>(fs["note"]);
		c.width = static_cast<uint32_t>(static_cast<int>(fs["camera_width"]));
		c.height = static_cast<uint32_t>(static_cast<int>(fs["camera_height"]));
		// Matrices announce their rows and cols and OpenCV allocates them before
		// reading the data: check them against the camera size (or the
		// pose's 3 x 3, 3 x 1) first, or a few bytes can ask for gigabytes.
		auto mat_shape = [](const cv::FileNode &n, uint32_t rows, uint32_t cols) {
			if (n.empty())
				return true;
			if (!n.isMap() || !n["rows"].isInt() || !n["cols"].isInt())
				return false;
			return static_cast<int64_t>(static_cast<int>(n["rows"])) == int64_t(rows) &&
			       static_cast<int64_t>(static_cast<int>(n["cols"])) == int64_t(cols);
		};
		cv::FileNode p = fs["pattern"];
		if (!p.isMap())
			return bad("the pattern is missing");
		fringe_pattern &P = c.pattern;
		P.width = static_cast<uint32_t>(static_cast<int>(p["width"]));
		P.height = static_cast<uint32_t>(static_cast<int>(p["height"]));
		P.orientation = static_cast<uint32_t>(static_cast<int>(p["orientation"]));
		const double pper = static_cast<double>(p["period_q16"]);
		if (!(pper >= 0 && pper < 4294967296.0)) // a cast of anything else is undefined
			return bad("out of range: pattern period " + std::to_string(pper / 65536) + " px");
		P.period_q16 = static_cast<uint32_t>(pper);
		P.k = static_cast<uint8_t>(static_cast<int>(p["k"]));
		P.n = static_cast<uint8_t>(static_cast<int>(p["n"]));
		P.v_lo = static_cast<uint8_t>(static_cast<int>(p["v_lo"]));
		P.v_hi = static_cast<uint8_t>(static_cast<int>(p["v_hi"]));
		std::vector<uint8_t> colors, seq;
		p["colors"] >> colors;
		p["seq"] >> seq;
		P.count = static_cast<uint32_t>(static_cast<int>(p["count"]));
		if (colors.size() != sizeof P.colors)
			return bad("wrong size: pattern colours have " + std::to_string(colors.size()) + " bytes, expected " +
				   std::to_string(sizeof P.colors));
		std::memcpy(P.colors, colors.data(), sizeof P.colors);
		if (seq.size() != P.count || P.count > FRINGE_MAX_FRINGES)
			return bad("wrong size: the pattern sequence has " + std::to_string(seq.size()) + " codes for " +
				   std::to_string(P.count) + " fringes");
		if (!seq.empty()) // memcpy from an empty vector's null data() is undefined, even for 0 bytes
			std::memcpy(P.seq, seq.data(), seq.size());
		fs["profile"] >> c.profile;
		c.k = static_cast<uint8_t>(static_cast<int>(fs["hue_k"]));
		std::vector<int> hc;
		fs["hue_centre_turn16"] >> hc;
		if (hc.size() != FRINGE_MAX_K)
			return bad("wrong size: " + std::to_string(hc.size()) + " hue centres, expected " +
				   std::to_string(FRINGE_MAX_K));
		for (int i = 0; i < FRINGE_MAX_K; i++) {
			if (hc[i] < 0 || hc[i] > 65535)
				return bad("out of range: hue centre " + std::to_string(hc[i]));
			c.hue_centre_turn16[i] = static_cast<uint16_t>(hc[i]);
		}
		double per = static_cast<double>(fs["period_q16"]);
		c.demod = static_cast<uint32_t>(static_cast<int>(fs["demod"]));
		std::vector<int> pc;
		fs["phase_corr_turn16"] >> pc;
		for (int v : pc) {
			if (v < -32768 || v > 32767)
				return bad("out of range: phase correction entry " + std::to_string(v));
			c.phase_corr.push_back(static_cast<int16_t>(v));
		}
		if (!fs["colour_mixing"].empty()) {
			std::vector<double> cm;
			read_doubles(fs["colour_mixing"], cm);
			if (cm.size() != 9)
				return bad("wrong size: the colour mixing has " + std::to_string(cm.size()) + " entries, expected 9");
			for (int i = 0; i < 9; i++) {
				if (!std::isfinite(cm[i]) || cm[i] < -1 || cm[i] > 1.5)
					return bad("out of range: colour mixing entry " + std::to_string(cm[i]));
				c.colour_mix.m[i / 3][i % 3] = cm[i];
			}
			for (int i = 0; i < 3; i++)
				if (!(c.colour_mix.m[i][i] >= 1.0 / 16))
					return bad("out of range: colour mixing diagonal " + std::to_string(c.colour_mix.m[i][i]) +
						   " (a camera channel 16 times weaker than another)");
			c.colour_mix.measured = true;
			c.colour_stage = static_cast<int>(fs["colour_stage"]) != 0;
		}
		cv::FileNode r = fs["reference"];
		if (!r.isMap())
			return bad("the reference phase is missing");
		c.reference.compact = static_cast<int>(r["compact"]) != 0;
		std::vector<double> rm;
		read_doubles(r["model"], rm);
		if (rm.size() != 5)
			return bad("wrong size: reference model has " + std::to_string(rm.size()) + " parameters, expected 5");
		for (int i = 0; i < 5; i++)
			c.reference.model.p[i] = rm[i];
		c.reference.model.uses_camera = static_cast<int>(r["model_uses_camera"]) != 0;
		c.reference.model_rms_percent = static_cast<double>(r["model_rms_percent"]);
		if (!mat_shape(r["measured_q16"], c.height, c.width) || !mat_shape(r["coverage"], c.height, c.width))
			return bad("wrong size: the reference maps are not " + std::to_string(c.width) + "x" +
				   std::to_string(c.height));
		r["measured_q16"] >> c.reference.measured_q16;
		r["coverage"] >> c.reference.coverage;
		cv::FileNode m = fs["model"];
		if (!m.isMap())
			return bad("the height model is missing");
		std::string type = static_cast<std::string>(m["type"]);
		if (type == "geometric")
			c.model = ModelType::Geometric;
		else if (type == "per-pixel")
			c.model = ModelType::PerPixel;
		else
			return bad("unknown model type '" + type + "'");
		std::vector<double> g;
		read_doubles(m["geometric"], g);
		if (g.size() != 12)
			return bad("wrong size: geometric parameters have " + std::to_string(g.size()) + " values, expected 12");
		GeometricModel &G = c.geometric;
		G.h_p = g[0], G.h_c = g[1], G.q = g[2], G.X_p = g[3], G.C_s = g[4], G.A = g[5], G.B = g[6];
		G.u0 = g[7], G.u1 = g[8], G.axis[0] = g[9], G.axis[1] = g[10], G.ref_fit_rms_fringes = g[11];
		G.h_c_fitted = static_cast<int>(m["h_c_fitted"]) != 0;
		read_doubles(m["geometric_target_rms_mm"], G.target_rms_mm);
		if (!mat_shape(m["a"], c.height, c.width) || !mat_shape(m["b"], c.height, c.width))
			return bad("wrong size: the per-pixel model maps are not " + std::to_string(c.width) + "x" +
				   std::to_string(c.height));
		m["a"] >> c.a;
		m["b"] >> c.b;
		cv::FileNode cm = fs["camera"];
		if (!cm.isMap())
			return bad("the camera model is missing");
		CameraModel &M = c.camera;
		M.width = static_cast<uint32_t>(static_cast<int>(cm["width"]));
		M.height = static_cast<uint32_t>(static_cast<int>(cm["height"]));
		std::vector<double> in;
		read_doubles(cm["intrinsics"], in);
		if (in.size() != 6 && in.size() != 9)
			return bad("wrong size: camera intrinsics have " + std::to_string(in.size()) +
				   " values, expected 6 (fx fy cx cy k1 k2) or 9 (and p1 p2 k3)");
		M.fx = in[0], M.fy = in[1], M.cx = in[2], M.cy = in[3], M.k1 = in[4], M.k2 = in[5];
		if (in.size() == 9)
			M.p1 = in[6], M.p2 = in[7], M.k3 = in[8];
		if (!mat_shape(cm["R"], 3, 3) || !mat_shape(cm["C"], 3, 1))
			return bad("wrong size: camera pose");
		cv::Mat R, C;
		cm["R"] >> R;
		cm["C"] >> C;
		if (R.rows != 3 || R.cols != 3 || C.total() != 3 || R.type() != CV_64FC1 || C.type() != CV_64FC1)
			return bad("wrong size: camera pose");
		for (int i = 0; i < 9; i++)
			M.R(i / 3, i % 3) = R.at<double>(i / 3, i % 3);
		for (int i = 0; i < 3; i++)
			M.C(i) = C.at<double>(i);
		if (!fs["projector"].empty()) {
			std::vector<double> pv;
			read_doubles(fs["projector"], pv);
			Status ps = projector_from_values(pv, c.projector);
			if (!ps)
				return ps;
		}
		cv::FileNode rep = fs["report"];
		read_doubles(rep["target_heights_mm"], c.target_heights_mm);
		read_doubles(rep["target_rms_mm"], c.target_rms_mm);
		c.phase_error_percent = static_cast<double>(rep["phase_error_percent"]);
		std::vector<double> vol;
		read_doubles(fs["volume_mm"], vol);
		if (vol.size() != 2)
			return bad("wrong size: the measurement volume has " + std::to_string(vol.size()) +
				   " values, expected 2 (lowest, highest height in mm)");
		c.volume_mm[0] = vol[0];
		c.volume_mm[1] = vol[1];
		checksum = static_cast<std::string>(fs["checksum"]);

		// 3. Sizes.
		if (c.width == 0 || c.height == 0 || c.width > 16384 || c.height > 16384)
			return bad("out of range: camera size " + std::to_string(c.width) + "x" + std::to_string(c.height));
		if ((ew && ew != c.width) || (eh && eh != c.height))
			return bad("wrong size: made for a " + std::to_string(c.width) + "x" + std::to_string(c.height) +
				   " camera, this camera gives " + std::to_string(ew) + "x" + std::to_string(eh));
		auto plane = [&](const cv::Mat &x, int mtype, const char *name, bool required) -> Status {
			if (x.empty() && !required)
				return Status::ok();
			if (x.rows != static_cast<int>(c.height) || x.cols != static_cast<int>(c.width) || x.type() != mtype)
				return bad(std::string("wrong size: ") + name + " is " + std::to_string(x.cols) + "x" +
					   std::to_string(x.rows) + ", expected " + std::to_string(c.width) + "x" +
					   std::to_string(c.height));
			return Status::ok();
		};
		Status s;
		if (!(s = plane(c.a, CV_32FC1, "a", maps_inline)) || !(s = plane(c.b, CV_32FC1, "b", maps_inline)) ||
		    !(s = plane(c.reference.measured_q16, CV_32SC1, "reference phase",
				maps_inline && !c.reference.compact)) ||
		    !(s = plane(c.reference.coverage, CV_8UC1, "reference coverage", false)))
			return s;
		uint32_t len = c.coding_length();
		if (!c.profile.empty() && c.profile.size() != size_t(3) * len)
			return bad("wrong size: the profile has " + std::to_string(c.profile.size()) + " bytes, expected " +
				   std::to_string(3 * len));
		if (!c.phase_corr.empty() && c.phase_corr.size() != FRINGE_PHASE_CORR_SIZE)
			return bad("wrong size: the phase correction has " + std::to_string(c.phase_corr.size()) +
				   " entries, expected " + std::to_string(FRINGE_PHASE_CORR_SIZE));
		if (M.present() && !(s = M.check("calibration: camera model")))
			return s;
		if (M.valid() && (M.width != c.width || M.height != c.height))
			return bad("wrong size: the camera model is for " + std::to_string(M.width) + "x" +
				   std::to_string(M.height));

		// 4. Finiteness.
		auto fin = [&](std::initializer_list<double> v, const char *name) -> Status {
			for (double x : v)
				if (!std::isfinite(x))
					return bad(std::string("non-finite value (NaN or inf) in ") + name);
			return Status::ok();
		};
		if (!(s = fin({per}, "period")) || !(s = fin({rm[0], rm[1], rm[2], rm[3], rm[4]}, "reference model")) ||
		    !(s = fin({c.reference.model_rms_percent}, "reference model residual")) ||
		    !(s = fin({M.fx, M.fy, M.cx, M.cy, M.k1, M.k2, M.p1, M.p2, M.k3, M.C(0), M.C(1), M.C(2)}, "camera model")) ||
		    !(s = fin({c.phase_error_percent}, "the report's phase error")))
			return s;
		if (!M.R.allFinite())
			return bad("non-finite value (NaN or inf) in camera model");
		if (c.model == ModelType::Geometric)
			for (double x : g)
				if (!std::isfinite(x))
					return bad("non-finite value (NaN or inf) in geometric parameters");
		if (!all_finite(c.a))
			return bad("non-finite value (NaN or inf) in per-pixel a");
		if (!all_finite(c.b))
			return bad("non-finite value (NaN or inf) in per-pixel b");

		// 5. Ranges.
		int pr = fringe_pattern_check(&c.pattern);
		if (pr < 0)
			return bad(std::string("out of range: the pattern fails its check (") + fringe_strerror(pr) + ")");
		if (c.k != P.k)
			return bad("out of range: " + std::to_string(c.k) + " hue centres for a " + std::to_string(P.k) +
				   "-colour pattern");
		if (!(per >= 4.0 * 65536 && per <= 65536.0 * std::max(c.width, c.height) / 4))
			return bad("out of range: camera period " + std::to_string(per / 65536) + " px");
		c.period_q16 = static_cast<uint32_t>(per);
		if (c.demod > FRINGE_DEMOD_THESIS)
			return bad("out of range: demodulation " + std::to_string(c.demod));
		if (c.model == ModelType::Geometric && !(G.h_p > 0 && G.h_c > 0 && G.B != 0))
			return bad("out of range: geometric model with h_p = " + show(G.h_p) +
				   " mm, h_c = " + show(G.h_c) + " mm");
		if (c.model == ModelType::Geometric && !M.valid())
			return bad("out of range: a geometric model without a camera model");
		if (!(c.reference.model_rms_percent >= 0))
			return bad("out of range: reference model residual");
		if (!(c.volume_mm[0] < c.volume_mm[1] && c.volume_mm[0] > -1e6 && c.volume_mm[1] < 1e6))
			return bad("out of range: measurement volume " + std::to_string(c.volume_mm[0]) + " .. " +
				   std::to_string(c.volume_mm[1]) + " mm");
	} catch (const std::exception &e) {
		return bad(std::string("the file is damaged (YAML: ") + e.what() + ")");
	}
	return Status::ok();
}

// 6. The checksum.
Status check_sum(const std::string &stored, uint64_t content, const std::string &where)
{
	std::string want = hex64(content);
	if (stored == want)
		return Status::ok();
	return bad("checksum mismatch" + where + " (file says " + (stored.empty() ? std::string("nothing") : stored) +
		   ", content gives " + want + "): the file was altered or damaged");
}

Status load_compact(const std::string &bytes, Calibration &out, uint32_t ew, uint32_t eh)
{
	// 1. Complete: the end marker, then every length inside the file.
	if (bytes.size() < kPreamble + kTrailerLen ||
	    bytes.compare(bytes.size() - kTrailerLen, kTrailerLen, kTrailer) != 0)
		return bad("the file is truncated (" + std::to_string(bytes.size()) +
			   " bytes, its end marker is missing)");
	const uint64_t layout = get_le(&bytes[kMagicLen], 4), head = get_le(&bytes[kMagicLen + 4], 4);
	if (layout != kCompactLayout)
		return bad("compact file layout " + std::to_string(layout) + ", this program reads layout " +
			   std::to_string(kCompactLayout) + ": calibrate again");
	const size_t end = bytes.size() - kTrailerLen;
	if (head > end - kPreamble)
		return bad("the file is damaged: its header claims " + std::to_string(head) + " bytes, " +
			   std::to_string(end - kPreamble) + " follow");
	// 2 to 5: the header, by the YAML file's checks.
	Calibration c;
	std::string checksum;
	Status s = parse_text(bytes.substr(kPreamble, head), c, checksum, ew, eh, false);
	if (!s)
		return s;
	// The map blocks: names, sizes against the camera's, lengths against
	// the file, each block's own checksum, then the header's over them all.
	struct Block {
		const char *name;
		size_t at, size;
		uint32_t coding;
	} blk[3];
	std::vector<uint64_t> digests;
	size_t at = kPreamble + head;
	for (int k = 0; k < 3; k++) {
		const std::string name = kMapNames[k];
		if (end - at < kBlockHead)
			return bad("the file is damaged: map " + name + " is missing");
		const char *h = &bytes[at];
		if (std::string(h, kNameLen) != name + std::string(kNameLen - name.size(), '\0'))
			return bad("the file is damaged: map " + std::to_string(k + 1) + " is not " + name);
		const uint64_t cols = get_le(h + kNameLen, 4), rows = get_le(h + kNameLen + 4, 4);
		const uint64_t coding = get_le(h + kNameLen + 8, 4), size = get_le(h + kNameLen + 12, 8);
		const uint64_t digest = get_le(h + kNameLen + 20, 8);
		if (cols != c.width || rows != c.height)
			return bad("wrong size: map " + name + " is " + std::to_string(cols) + "x" + std::to_string(rows) +
				   ", expected " + std::to_string(c.width) + "x" + std::to_string(c.height));
		if (coding != 1 && coding != kCodings[k])
			return bad("the file is damaged: map " + name + " has coding " + std::to_string(coding) +
				   ", this program reads " +
				   (kCodings[k] == 1 ? std::string("1") : "1 or " + std::to_string(kCodings[k])));
		if (size > end - at - kBlockHead)
			return bad("the file is damaged: map " + name + " claims " + std::to_string(size) + " bytes, " +
				   std::to_string(end - at - kBlockHead) + " follow");
		if (!(s = check_sum(hex64(digest), block_crc(h, h + kBlockHead, size), " in map " + name)))
			return s;
		digests.push_back(digest);
		blk[k] = {kMapNames[k], at + kBlockHead, size, static_cast<uint32_t>(coding)};
		at += kBlockHead + size;
	}
	if (at != end)
		return bad("the file is damaged: " + std::to_string(end - at) + " bytes between its maps and its end");
	if (!(s = check_sum(checksum, content_hash(c, &digests), "")))
		return s;
	// The maps: decoded into exactly the camera's pixels, a coding 2 map
	// after its partner; the reference phase on a second core meanwhile.
	const size_t n = size_t(c.width) * c.height;
	std::vector<uint32_t> planes[3];
	Status st[3];
	auto decode = [&](int k) {
		planes[k].resize(n);
		const uint32_t *partner = blk[k].coding == 2 ? planes[kPartner[k]].data() : nullptr;
		st[k] = decode_plane(reinterpret_cast<const uint8_t *>(&bytes[blk[k].at]), blk[k].size, c.width,
				     c.height, planes[k].data(), partner);
		if (!st[k])
			st[k] = bad("map " + std::string(blk[k].name) + ": " + st[k].message());
	};
	std::thread ref;
	try {
		ref = std::thread(decode, 0);
	} catch (const std::system_error &) { // no thread: this one does it
		decode(0);
	}
	decode(2);
	if (st[2])
		decode(1);
	if (ref.joinable())
		ref.join();
	for (int k : {0, 2, 1})
		if (!st[k])
			return st[k];
	c.height_px.resize(n);
	for (size_t i = 0; i < n; i++)
		c.height_px[i] = {planes[0][i], static_cast<int32_t>(planes[1][i]), static_cast<int32_t>(planes[2][i])};
	c.height_valid = 0;
	for (const fringe_height_px &p : c.height_px)
		c.height_valid += p.ref_phase_q16 != FRINGE_PHASE_INVALID;
	if (c.height_valid == 0)
		return bad("the height model is usable at no pixel");
	c.build_rays();
	out = std::move(c);
	return Status::ok();
}

} // namespace

Status load_from_string(const std::string &bytes, Calibration &out, uint32_t ew, uint32_t eh)
{
	if (is_compact(bytes))
		return load_compact(bytes, out, ew, eh);
	Calibration c;
	std::string checksum;
	Status s = parse_text(bytes, c, checksum, ew, eh, true);
	if (!s || !(s = check_sum(checksum, content_hash(c), "")) || !(s = c.build()))
		return s;
	out = std::move(c);
	return Status::ok();
}

} // namespace fringe::calib
