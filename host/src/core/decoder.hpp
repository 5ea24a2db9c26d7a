// Decoder: libfringe's frame decode for the host, on all cores in bands of
// lines, on a pool of threads made once at init(). Safe to share between
// threads: concurrent decode() calls take turns on the pool.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "core/status.hpp"
#include "core/thread_pool.hpp"
#include "fringe/fringe.h"

namespace fringe {

// Full-frame planes of one decode (see fringe/decode.h for each format).
struct DecodeResult {
	cv::Mat phase;    // CV_32SC1 holding uint32 absolute phase q16 (FRINGE_PHASE_INVALID where invalid)
	cv::Mat flags;    // CV_8UC1, enum fringe_px_flag
	cv::Mat quality;  // CV_8UC1, modulation U - L, DN
	cv::Mat confidence; // CV_8UC1, 0 where invalid, 1..255: what the order rests on (with the 2-D check)
	// Stage planes, filled only when asked for:
	cv::Mat code;     // CV_8UC1 hue code
	cv::Mat norm;     // CV_16UC1 normalised intensity, q15
	cv::Mat wrapped;  // CV_16UC1 wrapped phase, turn16
	cv::Mat order;    // CV_16UC1 fringe order
	// Colour mode, unless Decoder::surface_colour is off:
	cv::Mat surface;  // CV_8UC3, BGR: surface colour (fringe/colour.h), DN under white light of the pattern's peak
	long valid = 0;   // number of valid pixels
	long order_2d_dropped = 0; // pixels the 2-D order check took the validity of
	fringe_decode_stats stats{}; // evidence behind the orders (colour mode), whole frame
	uint32_t period_q16 = 0;     // the period the frame shows (fringe_decode_period), 0: too few fringes
};

// Work on camera rows [y0, y1) of a decoded frame, called once per band on
// the pool's thread t (0 .. threads() - 1) when those rows are final
// (decoded, order-checked); bands are disjoint and cover the frame.
using BandFn = std::function<Status(unsigned t, uint32_t y0, uint32_t y1)>;

class Decoder {
public:
	// cfg as for fringe_decoder_init (its pattern pointer must outlive the
	// Decoder). threads = 0 uses every core.
	Status init(const fringe_decode_config &cfg, unsigned threads = 0);
	// img: CV_8UC3 in BGR order (OpenCV's convention) or CV_8UC1 in grey mode.
	Status decode(const cv::Mat &img, DecodeResult &out, bool stages = false) const;
	// A borrowed view (for example the camera's buffer, RGB888 or BGR888 with
	// its stride). after, if given, runs on each band right after it (the
	// band pipeline: heights, points, colour while the band is in cache);
	// its first error is returned.
	Status decode(const fringe_image &img, DecodeResult &out, bool stages = false, const BandFn &after = {}) const;
	const fringe_decoder &state() const { return *dec_; }
	// The 2-D order check after the decode (fringe_decode_check_orders);
	// off only to measure what it does.
	bool check_orders = true;
	// The surface colour plane (colour mode, stage on or off): off for a
	// caller that needs no colour.
	bool surface_colour = true;
	// Whether decode() fills DecodeResult::surface (colour mode and surface_colour).
	bool gives_surface() const { return dec_->colour.ready && surface_colour; }
	unsigned threads() const { return threads_; }

private:
	std::unique_ptr<fringe_decoder> dec_;
	unsigned threads_ = 1;
	size_t work_size_ = 0;
	std::unique_ptr<ThreadPool> pool_;
	mutable std::vector<std::vector<uint64_t>> work_; // one workspace per pool thread (used in turn)
};

// Absolute phase in fringes as double (NaN where invalid).
cv::Mat phase_to_fringes(const cv::Mat &phase_q16);

} // namespace fringe
