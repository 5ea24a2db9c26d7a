#include "io/outputs.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "io/atomic_file.hpp"
#include "io/image_file.hpp"

namespace fringe {

const std::vector<std::string> &output_option_keys()
{
	static const std::vector<std::string> keys = {"outputs", "profile", "png-scale", "png-offset", "range", "ascii",
						      "organised", "png-strict"};
	return keys;
}

const char *output_options_help()
{
	return "Output options:\n"
	       "  --outputs LIST    comma-separated: ply, ply-ascii, organised, organised-nan, normals,\n"
	       "                    quality, mesh, png16, tiff, mask, preview, report, phase, albedo,\n"
	       "                    all, none (default ply,png16,tiff,mask,preview)\n"
	       "  --profile SPECS   cross sections: row:Y, col:X, line:X0,Y0,X1,Y1 (px); several\n"
	       "                    separated by ';' or spaces\n"
	       "  --png-scale MM    height.png step in mm (default automatic: 1, 2 or 5 x 10^k)\n"
	       "  --png-offset MM   height.png offset in mm (default automatic)\n"
	       "  --png-strict      refuse (exit 2, nothing written) when heights fall outside\n"
	       "                    height.png's range, instead of writing them as 0 (counted)\n"
	       "  --range LO:HI     preview colour range in mm (default 0.5 to 99.5 percentile)\n"
	       "  --ascii           cloud.ply in ASCII (same as ply-ascii in --outputs)\n"
	       "  --organised       cloud.ply organised: the pixel grid as a range_grid element (Stanford,\n"
	       "                    PCL); organised-nan in --outputs: every pixel a vertex, NaN where invalid\n"
	       "Files: height.png (height_mm = offset_mm + value * scale_mm, 0 invalid, both in tEXt),\n"
	       "  height.tiff (float mm, NaN invalid), mask.png, cloud.ply, mesh.ply and mesh.stl (triangles\n"
	       "  of the pixel grid, none across depth edges, vertex normals), preview.png,\n"
	       "  profile_<name>.csv/.png, report.png, phase.tiff (float projector coding position, px,\n"
	       "  NaN invalid), albedo.png (the surface colour, fringes removed), quality.tiff (with quality:\n"
	       "  0..1, what each pixel's fringe order rests on; also the cloud's quality, NaN invalid)\n";
}

static bool parse_num(const std::string &t, double &v)
{
	char *end = nullptr;
	v = std::strtod(t.c_str(), &end);
	return !t.empty() && end && *end == '\0' && std::isfinite(v);
}

static std::vector<std::string> split(const std::string &s, const std::string &seps)
{
	std::vector<std::string> out;
	std::string cur;
	for (char c : s) {
		if (seps.find(c) != std::string::npos) {
			if (!cur.empty())
				out.push_back(cur);
			cur.clear();
		} else {
			cur += c;
		}
	}
	if (!cur.empty())
		out.push_back(cur);
	return out;
}

Status parse_output_options(const std::map<std::string, std::string> &opts, OutputOptions &out)
{
	OutputOptions o = out;
	auto it = opts.find("outputs");
	if (it != opts.end()) {
		std::vector<std::string> items = split(it->second, ",");
		if (items.empty())
			return {Error::Usage, "--outputs needs a list (for example ply,png16,preview)"};
		o.ply = o.height_png = o.height_tiff = o.mask = o.preview = o.report = o.phase = o.albedo = o.mesh =
			o.ply_normals = false;
		o.ply_opt = PlyOptions();
		for (const std::string &i : items) {
			if (i == "ply") {
				o.ply = true;
			} else if (i == "ply-ascii") {
				o.ply = o.ply_opt.ascii = true;
			} else if (i == "organised" || i == "organized") {
				o.ply = o.ply_opt.organised = true;
			} else if (i == "organised-nan" || i == "organized-nan") {
				o.ply = o.ply_opt.organised = o.ply_opt.organised_nan = true;
			} else if (i == "normals") {
				o.ply = o.ply_normals = true;
			} else if (i == "mesh") {
				o.mesh = true;
			} else if (i == "quality") {
				o.ply = o.ply_opt.quality = true;
			} else if (i == "png16" || i == "png") {
				o.height_png = true;
			} else if (i == "tiff") {
				o.height_tiff = true;
			} else if (i == "mask") {
				o.mask = true;
			} else if (i == "preview") {
				o.preview = true;
			} else if (i == "report") {
				o.report = true;
			} else if (i == "phase") {
				o.phase = true;
			} else if (i == "albedo") {
				o.albedo = true;
			} else if (i == "all") {
				o.ply = o.height_png = o.height_tiff = o.mask = o.preview = o.report = o.albedo = true;
			} else if (i == "none") {
				// nothing (profiles only, for example)
			} else {
				return {Error::Usage, "--outputs: unknown output '" + i +
							      "' (known: ply, ply-ascii, organised, organised-nan, normals, quality, "
							      "mesh, png16, tiff, mask, preview, report, phase, albedo, all, none)"};
			}
		}
	}
	// The bare flags (cli::Args stores them with the value "1").
	if (opts.count("ascii"))
		o.ply = o.ply_opt.ascii = true;
	if (opts.count("organised"))
		o.ply = o.ply_opt.organised = true;
	it = opts.find("profile");
	if (it != opts.end()) {
		std::vector<std::string> specs = split(it->second, "; \t");
		if (specs.empty())
			return {Error::Usage, "--profile needs row:Y, col:X or line:X0,Y0,X1,Y1"};
		for (const std::string &t : specs) {
			ProfileSpec p;
			Status s = ProfileSpec::parse(t, p);
			if (!s)
				return s.context("--profile");
			o.profiles.push_back(p);
		}
	}
	it = opts.find("png-scale");
	if (it != opts.end() && (!parse_num(it->second, o.png.scale_mm) || !(o.png.scale_mm > 0)))
		return {Error::Usage, "--png-scale: '" + it->second + "' is not a positive number of mm"};
	if (opts.count("png-strict"))
		o.png.strict = true;
	it = opts.find("png-offset");
	if (it != opts.end() && !parse_num(it->second, o.png.offset_mm))
		return {Error::Usage, "--png-offset: '" + it->second + "' is not a number of mm"};
	it = opts.find("range");
	if (it != opts.end()) {
		size_t c = it->second.find(':');
		double lo, hi;
		if (c == std::string::npos || !parse_num(it->second.substr(0, c), lo) ||
		    !parse_num(it->second.substr(c + 1), hi) || !(lo < hi))
			return {Error::Usage, "--range: '" + it->second + "' is not LO:HI in mm with LO < HI"};
		o.preview_opt.lo_mm = lo;
		o.preview_opt.hi_mm = hi;
	}
	out = o;
	return Status::ok();
}

Status projector_position(const ScanResult &r, cv::Mat &out)
{
	const cv::Mat &ph = r.decode.phase;
	if (ph.empty() || ph.type() != CV_32SC1 || !(r.projector_period_px > 0))
		return {Error::BadInput, "outputs: phase asked for but the result has no phase plane or projector period"};
	const bool masked = !r.height_mm.empty() && r.height_mm.size() == ph.size() && r.height_mm.type() == CV_32FC1;
	const float nanf = std::numeric_limits<float>::quiet_NaN();
	out.create(ph.size(), CV_32FC1);
	for (int v = 0; v < ph.rows; v++) {
		const uint32_t *p = ph.ptr<uint32_t>(v);
		const float *h = masked ? r.height_mm.ptr<float>(v) : nullptr;
		float *o = out.ptr<float>(v);
		for (int u = 0; u < ph.cols; u++)
			o[u] = p[u] == FRINGE_PHASE_INVALID || (h && !std::isfinite(h[u]))
				       ? nanf
				       : static_cast<float>(p[u] / 65536.0 * r.projector_period_px - 0.5);
	}
	return Status::ok();
}

Status quality_image(const ScanResult &r, cv::Mat &out)
{
	const cv::Mat &c = r.decode.confidence;
	if (c.empty() || c.type() != CV_8UC1 || c.size() != r.height_mm.size())
		return {Error::BadInput, "outputs: quality asked for but the result has no confidence plane (colour mode, "
					 "with the 2-D order check)"};
	out.create(c.size(), CV_32FC1);
	for (int v = 0; v < c.rows; v++) {
		const uint8_t *q = c.ptr<uint8_t>(v);
		const float *h = r.height_mm.ptr<float>(v);
		float *o = out.ptr<float>(v);
		for (int u = 0; u < c.cols; u++)
			o[u] = q[u] && std::isfinite(h[u]) ? static_cast<float>(q[u] / 255.0)
							    : std::numeric_limits<float>::quiet_NaN();
	}
	return Status::ok();
}

uint32_t frame_crc32(const cv::Mat &frame)
{
	uint32_t crc = 0;
	for (int y = 0; y < frame.rows; y++)
		crc = crc32_bytes(frame.ptr(y), frame.cols * frame.elemSize(), crc);
	return crc;
}

// Colour of the points: the result's plane, else the decoder's colour stage,
// else estimated from the frame, else the frame itself (no fringes to
// estimate from), else none.
static cv::Mat result_colour(const ScanResult &r, const OutputOptions &opt)
{
	cv::Mat colour = r.colour.empty() ? r.decode.surface : r.colour; // both BGR, as the frame
	if (colour.empty() && !r.frame.empty() && r.frame.type() == CV_8UC3 && r.frame.size() == r.points.size()) {
		if (!estimate_colour(r.frame, r.decode, opt.colour, colour))
			colour = r.frame;
	}
	if (!colour.empty() && colour.size() != r.points.size())
		colour.release();
	return colour;}

Status write_outputs(const ScanResult &r, const OutputOptions &opt, const std::string &dir,
		     std::vector<std::string> *written, OutputSummary *summary)
{
	Mesh mesh;     // made once for normals in cloud.ply and for the mesh files
	cv::Mat colour; // made once for cloud.ply and the mesh
	OutputSummary sum;
	const bool need_height = opt.height_png || opt.height_tiff || opt.mask || opt.preview || !opt.profiles.empty();
	if (need_height && (r.height_mm.empty() || r.height_mm.type() != CV_32FC1))
		return {Error::BadInput, "outputs: the result has no height map (CV_32FC1) to write"};
	// Every file goes into a private folder; publish() puts the set in place
	// as a whole, and a failure on the way leaves the old set (or nothing).
	ResultDir rd;
	Status s = rd.open(dir.empty() ? std::string(".") : dir);
	if (!s)
		return s;

	if (opt.height_png && !(s = write_height_png(rd.path("height.png"), r.height_mm, opt.png, &sum.png)))
		return s;
	if (opt.height_tiff && !(s = write_height_tiff(rd.path("height.tiff"), r.height_mm)))
		return s;
	if (opt.mask && !(s = write_mask_png(rd.path("mask.png"), r.height_mm)))
		return s;
	if (opt.ply || opt.mesh)
		colour = result_colour(r, opt);
	if (opt.ply) {
		sum.ply_colour = !colour.empty();
		cv::Mat normals;
		if (opt.ply_normals || opt.mesh) {
			if (!(s = make_mesh(r.points, colour, opt.mesh_opt, mesh)))
				return s;
			if (opt.ply_normals)
				normals = pixel_normals(mesh, r.points.cols, r.points.rows);
		}
		if (!(s = write_ply(rd.path("cloud.ply"), r.points, colour, r.decode.confidence, opt.ply_opt, &sum.vertices,
				    normals)))
			return s;
	}
	if (opt.albedo && !r.decode.surface.empty()) { // the decoder's surface colour (colour mode)
		if (!(s = write_image(rd.path("albedo.png"), r.decode.surface)))
			return s;
	}
	if (opt.mesh) {
		if (mesh.faces.empty() && !(s = make_mesh(r.points, colour, opt.mesh_opt, mesh)))
			return s;
		if (!(s = write_mesh(rd.path("mesh.ply"), rd.path("mesh.stl"), mesh)))
			return s;
		sum.faces = mesh.faces.size();
	}
	if (opt.preview) {
		height_range(r.height_mm, opt.preview_opt, sum.preview_lo, sum.preview_hi);
		if (!(s = write_preview(rd.path("preview.png"), r.height_mm, opt.preview_opt)))
			return s;
	}
	for (const ProfileSpec &p : opt.profiles)
		if (!(s = write_profile(rd.dir(), r.height_mm, r.points, p, nullptr)))
			return s;
	if (opt.phase) {
		cv::Mat pos;
		if (!(s = projector_position(r, pos)) || !(s = write_image(rd.path("phase.tiff"), pos)))
			return s;
	}
	if (opt.ply_opt.quality) {
		cv::Mat q;
		if (!(s = quality_image(r, q)) || !(s = write_image(rd.path("quality.tiff"), q)))
			return s;
	}
	if (opt.report && !(s = write_report(rd.path("report.png"), r, opt.report_opt)))
		return s;
	if (!(s = rd.publish(r.source, frame_crc32(r.frame), written)))
		return s;
	if (summary)
		*summary = sum;
	return Status::ok();
}

} // namespace fringe
