#include "io/pattern_file.hpp"

#include <cmath>
#include <exception>
#include <vector>

#include <opencv2/core.hpp>

#include "io/atomic_file.hpp"
#include "io/yaml_guard.hpp"

namespace fringe {

namespace {
constexpr int kPatternFileVersion = 1;
const char *kPatternFormat = "libfringe-pattern";
} // namespace

Status save_pattern(const std::string &path, const fringe_pattern &pat)
{
	int r = fringe_pattern_check(&pat);
	if (r < 0)
		return {Error::Internal, "save_pattern: " + std::string(fringe_strerror(r))};
	std::string text;
	{
		try {
			cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
			if (!fs.isOpened())
				return {Error::Output, "cannot write " + path};
			fs << "format" << kPatternFormat << "version" << kPatternFileVersion;
			fs << "width" << int(pat.width) << "height" << int(pat.height);
			fs << "orientation" << (pat.orientation == FRINGE_HORIZONTAL ? "horizontal" : "vertical");
			fs << "period_px" << pat.period_q16 / 65536.0;
			fs << "k" << int(pat.k) << "n" << int(pat.n);
			fs << "v_lo" << int(pat.v_lo) << "v_hi" << int(pat.v_hi);
			fs << "colors" << "[";
			for (int i = 0; i < pat.k; i++)
				fs << "[:" << pat.colors[i][0] << pat.colors[i][1] << pat.colors[i][2] << "]";
			fs << "]";
			fs << "count" << int(pat.count);
			std::string seq;
			for (uint32_t i = 0; i < pat.count; i++)
				seq += char('0' + pat.seq[i]);
			fs << "sequence" << seq;
			text = fs.releaseAndGetString();
		} catch (const cv::Exception &e) {
			return {Error::Output, "cannot write " + path + ": " + e.what()};
		}
	}
	return write_atomic_bytes(path, text);
}

namespace {

Status load_pattern_nodes(const std::string &path, fringe_pattern &pat)
{
	auto bad = [&](const std::string &what) { return Status(Error::BadInput, path + ": " + what); };
	cv::FileStorage fs;
	Status s = open_yaml(path, "pattern file", size_t(1) << 20, "not a pattern description (unreadable YAML)", fs);
	if (!s)
		return s;
	if (std::string(fs["format"]) != kPatternFormat)
		return bad("not a pattern description (format is not " + std::string(kPatternFormat) + ")");
	if (int(fs["version"]) != kPatternFileVersion)
		return bad("pattern file version " + std::to_string(int(fs["version"])) + ", expected " +
			   std::to_string(kPatternFileVersion));
	pat = fringe_pattern{};
	auto geti = [&](const char *key, int lo, int hi, int &out) -> bool {
		cv::FileNode n = fs[key];
		if (n.empty() || !n.isInt())
			return false;
		out = int(n);
		return out >= lo && out <= hi;
	};
	int w, h, k, n, lo, hi, count;
	if (!geti("width", 1, 1 << 16, w) || !geti("height", 1, 1 << 16, h))
		return bad("width/height missing or out of range");
	if (!geti("k", FRINGE_MIN_K, FRINGE_MAX_K, k) || !geti("n", FRINGE_MIN_N, FRINGE_MAX_N, n))
		return bad("k or n missing or out of range");
	if (!geti("v_lo", 0, 255, lo) || !geti("v_hi", 0, 255, hi))
		return bad("v_lo/v_hi missing or out of range");
	if (!geti("count", 1, FRINGE_MAX_FRINGES, count))
		return bad("count missing or out of range");
	double period = fs["period_px"].isReal() || fs["period_px"].isInt() ? double(fs["period_px"]) : -1;
	if (!(period >= 1.0 && period < 65536.0))
		return bad("period_px missing or out of range");
	std::string orient = fs["orientation"];
	if (orient != "vertical" && orient != "horizontal")
		return bad("orientation must be vertical or horizontal");
	pat.width = uint32_t(w);
	pat.height = uint32_t(h);
	pat.orientation = orient == "horizontal" ? FRINGE_HORIZONTAL : FRINGE_VERTICAL;
	pat.period_q16 = uint32_t(std::lround(period * 65536.0));
	pat.k = uint8_t(k);
	pat.n = uint8_t(n);
	pat.v_lo = uint8_t(lo);
	pat.v_hi = uint8_t(hi);
	cv::FileNode colors = fs["colors"];
	if (!colors.isSeq() || int(colors.size()) != k)
		return bad("colors must list k RGB triples");
	for (int i = 0; i < k; i++) {
		cv::FileNode c = colors[i];
		if (!c.isSeq() || c.size() != 3)
			return bad("colors entry " + std::to_string(i) + " is not an RGB triple");
		for (int j = 0; j < 3; j++) {
			int v = int(c[j]);
			if (v < 0 || v > 255)
				return bad("colors entry " + std::to_string(i) + " out of range");
			pat.colors[i][j] = uint8_t(v);
		}
	}
	std::string seq = fs["sequence"];
	if (int(seq.size()) != count)
		return bad("sequence has " + std::to_string(seq.size()) + " codes, count says " + std::to_string(count));
	pat.count = uint32_t(count);
	for (int i = 0; i < count; i++) {
		int c = seq[size_t(i)] - '0';
		if (c < 0 || c >= k)
			return bad("sequence code " + std::to_string(i) + " is not in 0..k-1");
		pat.seq[i] = uint8_t(c);
	}
	int r = fringe_pattern_check(&pat);
	if (r < 0)
		return bad(std::string("inconsistent pattern: ") + fringe_strerror(r));
	return Status::ok();
}

} // namespace

Status load_pattern(const std::string &path, fringe_pattern &pat)
{
	try {
		return load_pattern_nodes(path, pat);
	} catch (const std::exception &e) { // a node of another type than its key needs (e.g. a list as the root)
		return {Error::BadInput, path + ": not a pattern description (" + std::string(e.what()) + ")"};
	}
}

Status render_pattern(const fringe_pattern &pat, const uint8_t *profile, RgbImage &out)
{
	out.width = pat.width;
	out.height = pat.height;
	out.rgb.assign(size_t(pat.width) * pat.height * 3, 0);
	for (uint32_t y = 0; y < pat.height; y++) {
		int r = fringe_pattern_render_row(&pat, profile, y, out.rgb.data() + size_t(y) * pat.width * 3);
		if (r < 0)
			return {Error::Internal, std::string("render_pattern: ") + fringe_strerror(r)};
	}
	return Status::ok();
}

} // namespace fringe
