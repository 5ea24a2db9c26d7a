// The scan session: show the pattern -> wait until it is really on (the
// projector's trigger edge when there is a trigger line, else the page flip
// plus the projector's latency) -> capture a frame whose exposure started
// after that moment -> decode -> ScanResult. Every step has a timeout and a
// specific Status; a frame from before the pattern was on is never used.
//
// Timing model. A page flip at t latches the new image; the DLPC350 receives
// it during the next frame and shows it one frame later (docs/hardware.md §1.5), so
// the pattern is on at about t + latency x period. With a trigger line the
// edge is authoritative: the first edge at or after t + latency x period -
// period / 2 marks it (earlier edges belong to the previous image).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "core/scan_result.hpp"
#include "devices/head.hpp"
#include "fringe/common.h"

namespace fringe {

// Decodes the captured frame into out: frame views the camera's buffer
// (RGB888 or BGR888, its stride), held only during the call. The function
// may fill out.frame (CV_8UC3 BGR) on the way (the band pipeline copies
// each band after decoding it); if it leaves it empty, the session copies
// the frame there after the call.
using DecodeFn = std::function<Status(const fringe_image &frame, ScanResult &out)>;

struct ScanOptions {
	RgbImage pattern;                 // the image to project (RGB888)
	int show_timeout_ms = 500;        // page flip completion
	int trigger_timeout_ms = 500;     // the trigger edge after the flip
	int capture_timeout_ms = 1500;    // a fresh frame after the pattern is on
	unsigned max_dropped = 3;         // dropped frames retried per scan, then Error::Device
	unsigned max_stale = 32;          // frames from before the pattern skipped per scan, then Error::Device
	int settle_frames = -1;           // fresh frames discarded after the pattern is on; -1: the head's
	int latency_frames = -1;          // projector latency in frames; -1: 1 with a projector, else 0
	bool configure_projector = true;  // run ProjectorControl::configure at open()
	// Continuous mode (run_stream): number of results, 0 = until stop() says so.
	unsigned count = 0;
	std::function<bool()> stop;
	bool reshow_each_scan = false;    // show the pattern again before every frame
};

struct ScanStats {
	int64_t shown_ns = 0;    // page flip completion
	int64_t on_ns = 0;       // when the pattern is taken to be on
	int64_t frame_ns = 0;    // exposure start of the frame used
	bool by_trigger = false; // on_ns came from a trigger edge
	unsigned early_edges = 0, stale = 0, dropped = 0, settled = 0;
	unsigned scans = 0;
	std::string last_event;  // short text of the last thing that went wrong and was retried
};

class ScanSession {
public:
	ScanSession(Head &head, const ScanOptions &opt);
	~ScanSession();
	// Opens and configures the projector (one retry after a USB error, since
	// the DLPC350 may re-enumerate), opens the trigger, starts the camera.
	Status open();
	// Shows the pattern and waits until it is on.
	Status show();
	// Captures one frame exposed after the pattern came on (and after the last
	// frame used), decodes it into out.
	Status capture(const DecodeFn &decode, ScanResult &out);
	// show() (first time, or every time with reshow_each_scan) + capture().
	Status scan(const DecodeFn &decode, ScanResult &out);
	void close();
	const ScanStats &stats() const { return st_; }

private:
	Status wait_on(int64_t shown_ns);
	int64_t period_ns() const;
	Head &h_;
	ScanOptions opt_;
	ScanStats st_;
	bool open_ = false, shown_ = false;
	int64_t after_ns_ = 0;  // frames must start at or after this
	int settle_left_ = 0;
};

// One scan on the head: open, show, capture, decode, close.
Status run_scan(Head &head, const ScanOptions &opt, const DecodeFn &decode, ScanResult &out,
		ScanStats *stats = nullptr);
// Continuous scans: on_result is called for each; a non-ok Status from it
// ends the stream with that Status. Ends after opt.count results or when
// opt.stop() returns true.
Status run_stream(Head &head, const ScanOptions &opt, const DecodeFn &decode,
		  const std::function<Status(const ScanResult &, const ScanStats &)> &on_result);

// A frame as an owned CV_8UC3 BGR image.
Status frame_to_bgr(const Frame &f, cv::Mat &bgr);

} // namespace fringe
