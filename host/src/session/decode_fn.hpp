// DecodeFns for the scan session: the decoder alone, or the band pipeline
// (session/pipeline.hpp) from the camera's buffer to heights and points.
#pragma once

#include "calib/calibration.hpp"
#include "core/decoder.hpp"
#include "session/pipeline.hpp"
#include "session/scan_session.hpp"

namespace fringe {

// dec must outlive the returned function. stages: also fill the stage
// planes. Copies each band of the frame into out.frame after decoding it.
DecodeFn decode_with(const Decoder &dec, bool stages = false);

// process_frame with cal and dec (which must outlive the function) and opt.
DecodeFn process_with(const calib::Calibration &cal, const Decoder &dec, const PipelineOptions &opt);

} // namespace fringe
