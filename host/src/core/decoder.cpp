#include "core/decoder.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <thread>

#include <opencv2/imgproc.hpp>

namespace fringe {

// FRINGE_SIMD=c|avx2|sse4.1|neon forces that per-pixel path (unset or "auto": the best the CPU has);
// the library reads no environment, so the host fills cfg.simd.
static Status simd_from_env(uint32_t &simd)
{
	const char *e = std::getenv("FRINGE_SIMD");
	static const struct {
		const char *name;
		uint32_t simd;
	} paths[] = {{"auto", FRINGE_SIMD_AUTO}, {"c", FRINGE_SIMD_C}, {"avx2", FRINGE_SIMD_AVX2},
		     {"sse4.1", FRINGE_SIMD_SSE41}, {"neon", FRINGE_SIMD_NEON}};

	if (!e || !*e)
		return Status::ok();
	for (const auto &p : paths)
		if (std::strcmp(e, p.name) == 0) {
			if (!fringe_simd_name(p.simd))
				return {Error::Usage, std::string("FRINGE_SIMD=") + e + ": this build or CPU lacks that path"};
			simd = p.simd;
			return Status::ok();
		}
	return {Error::Usage, std::string("FRINGE_SIMD=") + e + ": expected auto, c, avx2, sse4.1 or neon"};
}

Status Decoder::init(const fringe_decode_config &cfg_in, unsigned threads)
{
	fringe_decode_config cfg = cfg_in;
	Status st = simd_from_env(cfg.simd);

	if (!st)
		return st;
	dec_ = std::make_unique<fringe_decoder>();
	int r = fringe_decoder_init(dec_.get(), &cfg);
	if (r < 0) {
		dec_.reset();
		return {r == FRINGE_ERR_INVAL ? Error::Usage : Error::Calibration,
			std::string("decoder: ") + fringe_strerror(r)};
	}
	threads_ = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
	threads_ = std::min(threads_, std::max(1u, dec_->lines));
	work_size_ = fringe_decode_workspace_size(dec_.get());
	work_.assign(threads_, std::vector<uint64_t>((work_size_ + 7) / 8));
	pool_ = std::make_unique<ThreadPool>(threads_);
	return Status::ok();
}

Status Decoder::decode(const cv::Mat &img, DecodeResult &out, bool stages) const
{
	if (img.empty() || img.depth() != CV_8U || (img.channels() != 3 && img.channels() != 1))
		return {Error::BadInput, "decode: frame must be 8-bit, 3-channel BGR (or grey)"};
	fringe_image v{};
	v.data = img.data;
	v.width = static_cast<uint32_t>(img.cols);
	v.height = static_cast<uint32_t>(img.rows);
	v.stride = static_cast<uint32_t>(img.step[0]);
	v.format = img.channels() == 3 ? FRINGE_FMT_BGR888 : FRINGE_FMT_GREY8;
	return decode(v, out, stages);
}

Status Decoder::decode(const fringe_image &img, DecodeResult &out, bool stages, const BandFn &after) const
{
	if (!dec_)
		return {Error::Internal, "decode: decoder not initialised"};
	const fringe_decode_config &c = dec_->cfg;
	if (img.width != c.width || img.height != c.height)
		return {Error::BadInput, "decode: frame is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
						 ", calibration expects " + std::to_string(c.width) + "x" +
						 std::to_string(c.height)};
	const int h = static_cast<int>(c.height), w = static_cast<int>(c.width);
	out.phase.create(h, w, CV_32SC1);
	out.flags.create(h, w, CV_8UC1);
	out.quality.create(h, w, CV_8UC1);
	fringe_decode_out o{};
	o.phase_q16 = reinterpret_cast<uint32_t *>(out.phase.data);
	o.flags = out.flags.data;
	o.quality = out.quality.data;
	if (check_orders && c.mode == FRINGE_MODE_COLOUR) {
		out.confidence.create(h, w, CV_8UC1);
		o.confidence = out.confidence.data;
	} else {
		out.confidence.release();
	}
	if (stages) {
		out.code.create(h, w, CV_8UC1);
		out.norm.create(h, w, CV_16UC1);
		out.wrapped.create(h, w, CV_16UC1);
		out.order.create(h, w, CV_16UC1);
		o.code = out.code.data;
		o.norm_q15 = reinterpret_cast<uint16_t *>(out.norm.data);
		o.wrapped_turn16 = reinterpret_cast<uint16_t *>(out.wrapped.data);
		o.order = reinterpret_cast<uint16_t *>(out.order.data);
	}
	if (gives_surface()) {
		out.surface.create(h, w, CV_8UC3);
		o.surface_rgb = out.surface.data;
	} else {
		out.surface.release();
	}
	const uint32_t lines = dec_->lines, T = threads_;
	std::vector<int32_t> res(T, 0), dropped(T, 0);
	std::vector<fringe_decode_stats> stats(T, fringe_decode_stats{});
	std::vector<Status> band_st(T);
	// Band t of n items.
	auto part = [T](uint32_t n, unsigned t, uint32_t &a, uint32_t &b) {
		a = static_cast<uint32_t>(uint64_t(n) * t / T);
		b = static_cast<uint32_t>(uint64_t(n) * (t + 1) / T);
	};
	const bool check = check_orders && c.mode == FRINGE_MODE_COLOUR;
	// Rows [y0, y1) once final: the phase plane invalid where the 2-D check
	// dropped the pixel (it keeps its phase in the library, since the check
	// reads the phase of every band), the surface colour in BGR, then after.
	auto finish_rows = [&](unsigned t, uint32_t y0, uint32_t y1) {
		const size_t i0 = size_t(y0) * w, i1 = size_t(y1) * w;
		if (check)
			for (size_t i = i0; i < i1; i++)
				if (o.flags[i] & FRINGE_PX_ORDER_2D)
					o.phase_q16[i] = FRINGE_PHASE_INVALID;
		if (!out.surface.empty() && y1 > y0) {
			cv::Mat rows = out.surface.rowRange(int(y0), int(y1));
			cv::cvtColor(rows, rows, cv::COLOR_RGB2BGR);
		}
		if (after && y1 > y0)
			band_st[t] = after(t, y0, y1);
	};
	// Rows are lines for vertical fringes, so one pass does the band from
	// the camera's rows to the caller's work when nothing reads across bands.
	const bool row_lines = c.orientation != FRINGE_HORIZONTAL;
	const bool fused = row_lines && !check;
	pool_->run([&](unsigned t) {
		uint32_t l0, l1;
		part(lines, t, l0, l1);
		fringe_decode_out ot = o;
		ot.stats = &stats[t];
		res[t] = fringe_decode_lines(dec_.get(), &img, l0, l1, work_[t].data(), work_size_, &ot);
		if (fused && res[t] >= 0)
			finish_rows(t, l0, l1);
	});
	const bool decoded = std::all_of(res.begin(), res.end(), [](int32_t r) { return r >= 0; });
	// The 2-D order check reads the lines around its band, so it starts once
	// all are decoded, and the rows are final once all are checked.
	if (decoded && !fused)
		pool_->run([&](unsigned t) {
			uint32_t l0, l1;
			part(lines, t, l0, l1);
			if (check)
				dropped[t] = fringe_decode_check_orders(dec_.get(), l0, l1, &o);
		});
	if (decoded && !fused && std::all_of(dropped.begin(), dropped.end(), [](int32_t d) { return d >= 0; }))
		pool_->run([&](unsigned t) {
			uint32_t y0, y1;
			part(c.height, t, y0, y1);
			finish_rows(t, y0, y1);
		});
	out.valid = 0;
	out.order_2d_dropped = 0;
	out.stats = fringe_decode_stats{};
	for (unsigned t = 0; t < threads_; t++) {
		if (res[t] < 0)
			return {res[t] == FRINGE_ERR_FORMAT ? Error::BadInput : Error::Internal,
				std::string("decode: ") + fringe_strerror(res[t])};
		if (dropped[t] < 0)
			return {Error::Internal, std::string("decode: order check: ") + fringe_strerror(dropped[t])};
		out.valid += res[t] - dropped[t];
		out.order_2d_dropped += dropped[t];
		out.stats.fringes += stats[t].fringes;
		out.stats.proven += stats[t].proven;
		out.stats.anchored += stats[t].anchored;
		for (unsigned b = 0; b < FRINGE_WIDTH_BINS; b++)
			out.stats.width_hist[b] += stats[t].width_hist[b];
	}
	out.period_q16 = 0;
	if (c.mode == FRINGE_MODE_COLOUR && fringe_decode_period(dec_.get(), &out.stats, &out.period_q16) != 0)
		out.period_q16 = 0;
	if (fringe_decode_check(&out.stats) == FRINGE_ERR_MISMATCH) {
		const fringe_pattern &p = *c.pattern;
		return {Error::NoFringes,
			"decode: the fringes do not follow this calibration's colour sequence (k " + std::to_string(p.k) +
				", n " + std::to_string(p.n) + "): " +
				std::to_string(int(100.0 * double(out.stats.anchored) / double(out.stats.proven) + 0.5)) +
				" % of those decoded lie in runs of " + std::to_string(2 * p.n) +
				" or more that do, a frame of it has over half: another pattern, red and blue swapped, "
				"or a mirrored image?"};
	}
	for (const Status &b : band_st)
		if (!b)
			return b;
	return Status::ok();
}

cv::Mat phase_to_fringes(const cv::Mat &phase_q16)
{
	cv::Mat f(phase_q16.size(), CV_64FC1);
	for (int y = 0; y < phase_q16.rows; y++) {
		const uint32_t *p = phase_q16.ptr<uint32_t>(y);
		double *q = f.ptr<double>(y);
		for (int x = 0; x < phase_q16.cols; x++)
			q[x] = p[x] == FRINGE_PHASE_INVALID ? std::numeric_limits<double>::quiet_NaN() : p[x] / 65536.0;
	}
	return f;
}

} // namespace fringe
