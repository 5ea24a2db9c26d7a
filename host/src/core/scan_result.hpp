// ScanResult: everything one decoded frame produces, as the output writers
// (host/src/io) consume it. The session (or `fringe decode`) fills the frame
// and the decode; the calibration fills heights and points.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "core/decoder.hpp"

namespace fringe {

struct ScanResult {
	cv::Mat frame;        // CV_8UC3, BGR: the camera frame that was decoded
	DecodeResult decode;  // libfringe's planes (stage planes if requested)
	cv::Mat height_mm;    // CV_32FC1 height above the reference plane, NaN where invalid
	cv::Mat points;       // CV_32FC3 x, y, z (mm, world frame) per pixel, NaN where invalid
	cv::Mat colour;       // CV_8UC3, BGR: surface colour estimated from the frame (optional)
	// Set by the band pipeline (session/pipeline.hpp) when it has filled
	// height_mm and points band by band: what calib::apply_end still judges.
	bool applied = false;
	long applied_valid = 0, applied_out_of_volume = 0;
	double projector_period_px = 0; // the pattern's period (projector px; set by the calibration):
					// projector coding position = phase (fringes) * period - 0.5
	uint64_t sequence = 0;    // camera frame counter
	int64_t timestamp_ns = 0; // camera frame timestamp, CLOCK_MONOTONIC
	std::string source;       // where the frame came from (file path, camera id, scene)
};

} // namespace fringe
