// The band pipeline: one camera frame to heights, points and surface colour
// in a single pass over bands of rows on the decoder's thread pool. Each
// band is decoded straight from the frame as the camera delivered it
// (RGB888 or BGR888, its stride; no full-frame copy first), and right after
// it, while its rows are in cache, the same thread copies them into the
// result's BGR frame, computes their heights and points (calib::apply_rows)
// and, without the decoder's surface colour plane, the host's estimate of
// it (io/colour.hpp). What is judged on the whole frame
// (calib::check_frame, then calib::apply_end on the counts the bands kept)
// is left to the caller, as after a plain decode (finish_result). The
// planes are the same as decoding, calib::apply and estimate_colour (with
// the calibration's period) one after another.
#pragma once

#include "calib/calibration.hpp"
#include "core/decoder.hpp"
#include "core/scan_result.hpp"
#include "io/colour.hpp"

namespace fringe {

struct PipelineOptions {
	bool stages = false; // the decoder's stage planes too
	bool colour = false; // ScanResult::colour (the points' colour) when the decoder gives no surface plane
	ColourOptions colour_opt;
};

// frame: a view of the camera's buffer (valid during the call), or of
// r.frame itself (then nothing is copied). Fills r.frame, r.decode, and
// when the decode succeeds r.height_mm, r.points, r.applied* and
// (opt.colour) r.colour. Returns the decode's Status.
Status process_frame(const calib::Calibration &cal, const Decoder &dec, const fringe_image &frame, ScanResult &r,
		     const PipelineOptions &opt);

// The whole-frame judgement after process_frame: calib::check_frame, then
// calib::apply_end on the bands' counts (after a plain decode, with
// r.applied false: calib::apply).
Status check_and_apply(const calib::Calibration &cal, ScanResult &r);

// Rows [y0, y1) of frame (RGB888 or BGR888) into bgr (CV_8UC3, frame's size).
void frame_rows_to_bgr(const fringe_image &frame, uint32_t y0, uint32_t y1, cv::Mat &bgr);

// A view of a CV_8UC3 BGR image.
fringe_image bgr_view(const cv::Mat &bgr);

} // namespace fringe
