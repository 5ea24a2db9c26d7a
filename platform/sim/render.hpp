// The simulated head's renderer: what the camera records when the projector
// shows a pattern on a scene, and the ground truth of every camera pixel.
//
// Chain per camera sample: ray from the camera (with its radial distortion)
// -> nearest surface -> lit if the projector sees that point (in its image,
// facing it, no occluder between) -> pattern value at the projector pixel
// (bilinear between projector pixel centres, a projector lens slightly soft
// at one pixel) -> per-channel projector gamma -> 3x3 crosstalk -> cos of the
// incidence (optional) -> albedo -> plus ambient times albedo -> times the
// exposure gain (DN). Samples: one at each pixel centre, s x s stratified
// (cell centres, no jitter) where a neighbour differs in surface, lit state
// or depth. Then a Gaussian defocus blur, Poisson (shot, in electrons) plus
// Gaussian (read) noise from a counter-based generator keyed by seed, frame
// and pixel, and rounding to 8 bits with clipping. A render is bit-for-bit
// reproducible and independent of the thread count.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "core/status.hpp"
#include "devices/display.hpp"
#include "platform/sim/scene.hpp"

namespace fringe::sim {

// Ground truth per camera pixel, for the ray through the pixel centre.
//
// Projector coordinates follow OpenCV, as fringe::CameraModel: projector
// pixel x (an integer index) has its centre at column x, so the pixel covers
// [x - 0.5, x + 0.5). In the pattern's own coordinate (fringe/pattern.h,
// where pixel x spans [x, x + 1) and its centre is at x + 0.5) the same point
// is at proj_col + 0.5. The decoded absolute phase Phi (in fringes, decode.h)
// therefore matches proj_col = Phi * P - 0.5 for vertical fringes of period
// P, and proj_row the same way for horizontal ones.
struct GroundTruth {
	cv::Mat height_mm; // CV_32FC1: z of the surface seen (mm above the reference plane); NaN where no surface
	cv::Mat lit_seen;  // CV_8UC1: 255 where the surface seen is lit by the projector, else 0
	cv::Mat proj_col;  // CV_32FC1: projector column of that point (see above); NaN where not lit
	cv::Mat proj_row;  // CV_32FC1: projector row; NaN where not lit
	cv::Mat object;    // CV_8UC1: 1 + index of the object seen (Scene::objects), 0 where none
};

struct RenderStats {
	double seconds = 0;           // wall time of the whole render
	long supersampled = 0;        // pixels that got s x s samples
	unsigned threads = 1;
};

// Noise-free radiance: CV_32FC3 in DN at unit gain scale, channels R, G, B,
// after the blur. The pattern must have the projector's size.
Status render_radiance(const Scene &sc, const RgbImage &pattern, cv::Mat &radiance, GroundTruth *gt,
		       RenderStats *stats = nullptr);
// Applies gain_scale (exposure changes), noise for (seed, frame) and 8-bit
// quantisation: frame_bgr is CV_8UC3 in BGR order.
Status expose(const Scene &sc, const cv::Mat &radiance, double gain_scale, uint64_t seed, uint64_t frame,
	      cv::Mat &frame_bgr);
// Both: the camera frame (CV_8UC3, BGR) for pattern under seed, frame 0.
Status render(const Scene &sc, const RgbImage &pattern, uint64_t seed, cv::Mat &frame_bgr, GroundTruth *gt,
	      RenderStats *stats = nullptr);

// Counter-based random numbers (splitmix64 finaliser): the same (key, n)
// always gives the same value.
uint64_t mix64(uint64_t x);
inline double uniform01(uint64_t key, uint64_t n)
{
	return (static_cast<double>(mix64(key ^ mix64(n)) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
double normal01(uint64_t key, uint64_t n);

} // namespace fringe::sim
