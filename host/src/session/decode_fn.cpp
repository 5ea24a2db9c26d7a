#include "session/decode_fn.hpp"

namespace fringe {

DecodeFn decode_with(const Decoder &dec, bool stages)
{
	return [&dec, stages](const cv::Mat &bgr, ScanResult &out) {
		return dec.decode(bgr, out.decode, stages).context("decode");
	};
}

} // namespace fringe
