#include "session/decode_fn.hpp"

#include <atomic>

namespace fringe {

DecodeFn decode_with(const Decoder &dec, bool stages)
{
	return [&dec, stages](const fringe_image &frame, ScanResult &out) {
		out.frame.create(int(frame.height), int(frame.width), CV_8UC3);
		std::atomic<uint32_t> rows{0};
		Status s = dec.decode(frame, out.decode, stages, [&](unsigned, uint32_t y0, uint32_t y1) {
			frame_rows_to_bgr(frame, y0, y1, out.frame);
			rows += y1 - y0;
			return Status::ok();
		});
		if (rows != frame.height) // stopped before the bands: the session copies the frame
			out.frame.release();
		return s.context("decode");
	};
}

DecodeFn process_with(const calib::Calibration &cal, const Decoder &dec, const PipelineOptions &opt)
{
	return [&cal, &dec, opt](const fringe_image &frame, ScanResult &out) {
		return process_frame(cal, dec, frame, out, opt).context("decode");
	};
}

} // namespace fringe
