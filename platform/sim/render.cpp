#include "platform/sim/render.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

namespace fringe::sim {

uint64_t mix64(uint64_t x)
{
	x += 0x9E3779B97F4A7C15ull;
	x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
	x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
	return x ^ (x >> 31);
}

double normal01(uint64_t key, uint64_t n)
{
	uint64_t r = mix64(key ^ mix64(n));
	double u1 = (static_cast<double>(r >> 32) + 0.5) * (1.0 / 4294967296.0);
	double u2 = (static_cast<double>(r & 0xFFFFFFFFull) + 0.5) * (1.0 / 4294967296.0);
	return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Runs fn(row) for rows [0, n) on `threads` threads (rows handed out one by one).
void parallel_rows(int n, unsigned threads, const std::function<void(int)> &fn)
{
	if (threads <= 1 || n < 2) {
		for (int y = 0; y < n; y++)
			fn(y);
		return;
	}
	std::atomic<int> next{0};
	auto work = [&] {
		for (int y; (y = next.fetch_add(1)) < n;)
			fn(y);
	};
	std::vector<std::thread> pool;
	for (unsigned i = 1; i < threads; i++)
		pool.emplace_back(work);
	work();
	for (auto &t : pool)
		t.join();
}

unsigned thread_count(const RenderSettings &r)
{
	if (r.threads > 0)
		return std::min(r.threads, 64u);
	unsigned h = std::thread::hardware_concurrency();
	return h == 0 ? 1 : std::min(h, 64u);
}

// One camera sample (32 bytes: a frame's centre samples are kept for the edge pass).
struct Sample {
	int16_t obj = -1;      // object index, -1 = nothing
	bool lit = false;
	float t = 0;           // ray distance, mm
	float z = 0;           // height of the hit, mm
	float pu = 0, pv = 0;  // projector pixel (lit only)
	Eigen::Vector3f rad = Eigen::Vector3f::Zero(); // R, G, B in DN
};

class Tracer {
public:
	Tracer(const Scene &sc, const RgbImage &pat) : sc_(sc), pw_(pat.width), ph_(pat.height)
	{
		// Linear projector light per channel: (value / 255)^gamma.
		float lut[3][256];
		for (int c = 0; c < 3; c++)
			for (int v = 0; v < 256; v++)
				lut[c][v] = static_cast<float>(std::pow(v / 255.0, sc.radiometry.gamma[c]));
		lin_.resize(pat.rgb.size());
		for (size_t i = 0; i < pat.rgb.size(); i++)
			lin_[i] = lut[i % 3][pat.rgb[i]];
		for (const auto &o : sc.objects)
			shapes_.push_back(o.shape.get());
		scale_ = 255.0 * sc.radiometry.gain;
	}

	void shade(double u, double v, Sample &s) const
	{
		const CameraModel &cam = sc_.camera;
		Ray r{cam.C, cam.ray(u, v)};
		s = Sample();
		Hit best;
		best.t = 1e300;
		for (size_t i = 0; i < shapes_.size(); i++) {
			Hit h;
			if (shapes_[i]->intersect(r, 1e-6, best.t, h)) {
				best = h;
				s.obj = static_cast<int16_t>(i);
			}
		}
		if (s.obj < 0)
			return;
		Vec3 X = r.o + best.t * r.d;
		Vec3 n = best.n;
		if (n.dot(r.d) > 0)
			n = -n;
		s.t = static_cast<float>(best.t);
		s.z = static_cast<float>(X.z());
		const Object &ob = sc_.objects[s.obj];
		const Eigen::Vector3d alb = ob.texture ? Eigen::Vector3d(ob.albedo.cwiseProduct(ob.texture->at(X))) : ob.albedo;
		Eigen::Vector3d rad = sc_.radiometry.ambient.cwiseProduct(alb);
		double cosi = 0, pu = 0, pv = 0;
		if (lit(X, n, cosi, pu, pv)) {
			s.lit = true;
			s.pu = static_cast<float>(pu);
			s.pv = static_cast<float>(pv);
			Eigen::Vector3d p = pattern(pu, pv);
			Eigen::Vector3d cam_rgb = sc_.radiometry.crosstalk * p;
			if (sc_.radiometry.lambert)
				cam_rgb *= cosi;
			rad += cam_rgb.cwiseProduct(alb);
		}
		s.rad = (rad * scale_).cast<float>();
	}

private:
	bool lit(const Vec3 &X, const Vec3 &n, double &cosi, double &pu, double &pv) const
	{
		const Projector &pj = sc_.projector;
		Vec3 L = pj.C - X;
		double dist = L.norm();
		Vec3 l = L / dist;
		cosi = n.dot(l);
		if (cosi <= 0)
			return false;
		if (!pj.project(X, pu, pv))
			return false;
		if (pu < -0.5 || pu >= pw_ - 0.5 || pv < -0.5 || pv >= ph_ - 0.5)
			return false;
		Ray sh{X + n * 1e-4, l};
		for (const Shape *s : shapes_)
			if (s->occludes(sh, 1e-6, dist))
				return false;
		return true;
	}

	// Bilinear between projector pixel centres (integer coordinates).
	Eigen::Vector3d pattern(double u, double v) const
	{
		double fu = std::floor(u), fv = std::floor(v);
		int x0 = static_cast<int>(fu), y0 = static_cast<int>(fv);
		double ax = u - fu, ay = v - fv;
		int xa = std::clamp(x0, 0, static_cast<int>(pw_) - 1), xb = std::clamp(x0 + 1, 0, static_cast<int>(pw_) - 1);
		int ya = std::clamp(y0, 0, static_cast<int>(ph_) - 1), yb = std::clamp(y0 + 1, 0, static_cast<int>(ph_) - 1);
		const float *r0 = &lin_[static_cast<size_t>(ya) * pw_ * 3];
		const float *r1 = &lin_[static_cast<size_t>(yb) * pw_ * 3];
		Eigen::Vector3d out;
		for (int c = 0; c < 3; c++) {
			double top = r0[xa * 3 + c] * (1 - ax) + r0[xb * 3 + c] * ax;
			double bot = r1[xa * 3 + c] * (1 - ax) + r1[xb * 3 + c] * ax;
			out[c] = top * (1 - ay) + bot * ay;
		}
		return out;
	}

	const Scene &sc_;
	uint32_t pw_, ph_;
	std::vector<float> lin_;
	std::vector<const Shape *> shapes_;
	double scale_;
};

// Separable Gaussian blur of a CV_32FC3 image, borders replicated.
void blur(cv::Mat &img, double sigma, unsigned threads)
{
	if (sigma <= 0)
		return;
	int rad = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
	std::vector<float> k(2 * rad + 1);
	double sum = 0;
	for (int i = -rad; i <= rad; i++)
		sum += k[i + rad] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
	for (auto &x : k)
		x = static_cast<float>(x / sum);
	int w = img.cols, h = img.rows;
	cv::Mat tmp(h, w, CV_32FC3);
	parallel_rows(h, threads, [&](int y) {
		const float *src = img.ptr<float>(y);
		float *dst = tmp.ptr<float>(y);
		for (int x = 0; x < w; x++) {
			float a[3] = {0, 0, 0};
			for (int i = -rad; i <= rad; i++) {
				int xx = std::clamp(x + i, 0, w - 1);
				for (int c = 0; c < 3; c++)
					a[c] += k[i + rad] * src[xx * 3 + c];
			}
			for (int c = 0; c < 3; c++)
				dst[x * 3 + c] = a[c];
		}
	});
	parallel_rows(h, threads, [&](int y) {
		float *dst = img.ptr<float>(y);
		for (int x = 0; x < w * 3; x++)
			dst[x] = 0;
		for (int i = -rad; i <= rad; i++) {
			const float *src = tmp.ptr<float>(std::clamp(y + i, 0, h - 1));
			float kk = k[i + rad];
			for (int x = 0; x < w * 3; x++)
				dst[x] += kk * src[x];
		}
	});
}

} // namespace

Status render_radiance(const Scene &sc, const RgbImage &pattern, cv::Mat &radiance, GroundTruth *gt,
		       RenderStats *stats)
{
	auto t0 = std::chrono::steady_clock::now();
	const Projector &pj = sc.projector;
	if (pattern.width != pj.width || pattern.height != pj.height ||
	    pattern.rgb.size() != static_cast<size_t>(pattern.width) * pattern.height * 3)
		return {Error::BadInput, "pattern is " + std::to_string(pattern.width) + "x" +
						 std::to_string(pattern.height) + ", the projector shows " +
						 std::to_string(pj.width) + "x" + std::to_string(pj.height)};
	const int W = static_cast<int>(sc.camera.width), H = static_cast<int>(sc.camera.height);
	const unsigned threads = thread_count(sc.render);
	Tracer tr(sc, pattern);

	// Pass 1: the pixel centres.
	std::vector<Sample> centre(static_cast<size_t>(W) * H);
	parallel_rows(H, threads, [&](int y) {
		for (int x = 0; x < W; x++)
			tr.shade(x, y, centre[static_cast<size_t>(y) * W + x]);
	});

	// Pass 2: supersample edge pixels (and everything with supersample_all).
	radiance.create(H, W, CV_32FC3);
	const int s = sc.render.supersample;
	const double jump = sc.render.depth_jump_mm;
	std::atomic<long> n_super{0};
	parallel_rows(H, threads, [&](int y) {
		float *out = radiance.ptr<float>(y);
		long local = 0;
		for (int x = 0; x < W; x++) {
			const Sample &c = centre[static_cast<size_t>(y) * W + x];
			// Textured surfaces have edges anywhere: always supersampled.
			bool edge = sc.render.supersample_all || (c.obj >= 0 && sc.objects[c.obj].texture);
			for (int dy = -1; dy <= 1 && !edge && s > 1; dy++)
				for (int dx = -1; dx <= 1 && !edge; dx++) {
					int xx = x + dx, yy = y + dy;
					if (xx < 0 || yy < 0 || xx >= W || yy >= H)
						continue;
					const Sample &o = centre[static_cast<size_t>(yy) * W + xx];
					if (o.obj != c.obj || o.lit != c.lit || std::abs(o.t - c.t) > jump)
						edge = true;
				}
			Eigen::Vector3f acc = c.rad;
			if (edge && s > 1) {
				acc.setZero();
				Sample t;
				for (int j = 0; j < s; j++)
					for (int i = 0; i < s; i++) {
						double du = (i + 0.5) / s - 0.5, dv = (j + 0.5) / s - 0.5;
						if (du == 0 && dv == 0) {
							acc += c.rad;
							continue;
						}
						tr.shade(x + du, y + dv, t);
						acc += t.rad;
					}
				acc /= static_cast<float>(s * s);
				local++;
			}
			out[3 * x] = acc[0];
			out[3 * x + 1] = acc[1];
			out[3 * x + 2] = acc[2];
		}
		n_super += local;
	});
	blur(radiance, sc.radiometry.blur_sigma_px, threads);

	if (gt) {
		gt->height_mm.create(H, W, CV_32FC1);
		gt->lit_seen.create(H, W, CV_8UC1);
		gt->proj_col.create(H, W, CV_32FC1);
		gt->proj_row.create(H, W, CV_32FC1);
		gt->object.create(H, W, CV_8UC1);
		for (int y = 0; y < H; y++)
			for (int x = 0; x < W; x++) {
				const Sample &c = centre[static_cast<size_t>(y) * W + x];
				gt->height_mm.at<float>(y, x) = c.obj >= 0 ? c.z : kNaN;
				gt->lit_seen.at<uint8_t>(y, x) = c.lit ? 255 : 0;
				gt->proj_col.at<float>(y, x) = c.lit ? c.pu : kNaN;
				gt->proj_row.at<float>(y, x) = c.lit ? c.pv : kNaN;
				gt->object.at<uint8_t>(y, x) = static_cast<uint8_t>(c.obj + 1);
			}
	}
	if (stats) {
		stats->supersampled = n_super;
		stats->threads = threads;
		stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	}
	return Status::ok();
}

Status expose(const Scene &sc, const cv::Mat &radiance, double gain_scale, uint64_t seed, uint64_t frame,
	      cv::Mat &frame_bgr)
{
	if (radiance.type() != CV_32FC3 || radiance.empty())
		return {Error::Internal, "expose: radiance must be CV_32FC3"};
	if (!(gain_scale >= 0))
		return {Error::Usage, "expose: gain scale must be >= 0"};
	const Radiometry &rm = sc.radiometry;
	const int W = radiance.cols, H = radiance.rows;
	frame_bgr.create(H, W, CV_8UC3);
	// Key per frame; streams per pixel and channel: 0 shot, 1 read, 2 Poisson inversion.
	const uint64_t key = mix64(seed ^ mix64(frame + 0x5EEDull));
	const double k = rm.electrons_per_dn;
	parallel_rows(H, thread_count(sc.render), [&](int y) {
		const float *src = radiance.ptr<float>(y);
		uint8_t *dst = frame_bgr.ptr<uint8_t>(y);
		for (int x = 0; x < W; x++) {
			for (int c = 0; c < 3; c++) {
				uint64_t n = ((static_cast<uint64_t>(y) * W + x) * 3 + c) * 4;
				double sgl = std::max(0.0, static_cast<double>(src[3 * x + c]) * gain_scale);
				if (k > 0) {
					double lam = sgl * k; // electrons
					double e;
					if (lam < 30) {
						// Exact Poisson by inversion.
						double u = uniform01(key, n + 2), p = std::exp(-lam), cdf = p;
						int m = 0;
						while (u > cdf && m < 200) {
							m++;
							p *= lam / m;
							cdf += p;
						}
						e = m;
					} else {
						e = lam + std::sqrt(lam) * normal01(key, n);
					}
					sgl = e / k;
				}
				sgl += rm.read_noise_dn * normal01(key, n + 1) + rm.black_level_dn;
				double q = std::floor(sgl + 0.5);
				dst[3 * x + (2 - c)] = static_cast<uint8_t>(std::clamp(q, 0.0, 255.0));
			}
		}
	});
	return Status::ok();
}

Status render(const Scene &sc, const RgbImage &pattern, uint64_t seed, cv::Mat &frame_bgr, GroundTruth *gt,
	      RenderStats *stats)
{
	cv::Mat rad;
	auto t0 = std::chrono::steady_clock::now();
	Status s = render_radiance(sc, pattern, rad, gt, stats);
	if (!s)
		return s;
	s = expose(sc, rad, 1.0, seed, 0, frame_bgr);
	if (stats)
		stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	return s;
}

} // namespace fringe::sim
