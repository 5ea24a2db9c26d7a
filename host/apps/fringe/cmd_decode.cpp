// fringe decode: recorded frames (files or folders) + a calibration -> every output.
#include <algorithm>
#include <cstdio>
#include <dirent.h>
#include <map>
#include <sys/stat.h>

#include "core/interrupt.hpp"
#include "io/image_file.hpp"
#include "result_common.hpp"

namespace fringe::cli {
namespace {

std::string usage()
{
	return std::string("usage: fringe decode --calib FILE --out DIR FRAME|FOLDER...\n\n"
			   "Decodes recorded camera frames (PNG, TIFF, PPM, JPEG; 8-bit colour, the\n"
			   "calibration's camera size) into heights, a point cloud and pictures. One frame\n"
			   "writes into DIR; several write into DIR/<frame name>/ (a name that several\n"
			   "frames share gets _2, _3, ..., reported), each replaced as a whole. A frame\n"
			   "that cannot be read or decoded is reported and skipped with --keep-going, else\n"
			   "it stops the run.\n\n"
			   "options:\n"
			   "  --calib FILE             calibration file (fringe calibrate)\n"
			   "  --out DIR                output folder (created if missing)\n"
			   "  --stages                 keep the stage planes (for --outputs report)\n"
			   "  --keep-going             go on after a bad frame (exit code of the last failure)\n"
			   "  --threads N              decode threads (default: every core)\n") +
	       output_options_help() +
	       "\nexample:\n"
	       "  fringe decode --calib out/demo/calib.yaml --out out/decoded --outputs all tests/data/frames/\n";
}

bool is_image_name(const std::string &n)
{
	std::string e = n.substr(n.find_last_of('.') + 1);
	std::transform(e.begin(), e.end(), e.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
	return n.find('.') != std::string::npos &&
	       (e == "png" || e == "tif" || e == "tiff" || e == "ppm" || e == "jpg" || e == "jpeg" || e == "bmp");
}

Status collect(const std::vector<std::string> &args, std::vector<std::string> &frames)
{
	for (const auto &p : args) {
		struct stat st;
		if (stat(p.c_str(), &st) != 0)
			return {Error::NotFound, p + ": no such file or folder"};
		if (!S_ISDIR(st.st_mode)) {
			frames.push_back(p);
			continue;
		}
		DIR *d = opendir(p.c_str());
		if (!d)
			return {Error::Permission, p + ": cannot list the folder"};
		std::vector<std::string> in;
		while (dirent *e = readdir(d))
			if (e->d_name[0] != '.' && is_image_name(e->d_name))
				in.push_back(p + "/" + e->d_name);
		closedir(d);
		std::sort(in.begin(), in.end());
		if (in.empty())
			return {Error::NotFound, p + ": no image files in the folder"};
		frames.insert(frames.end(), in.begin(), in.end());
	}
	return Status::ok();
}

// The result folder name of a frame: its file name without the extension,
// leading dots made '_' (a frame "...png" must not name "..", the parent).
std::string stem(const std::string &path)
{
	std::string b = path.substr(path.rfind('/') + 1);
	b = b.substr(0, b.rfind('.'));
	for (size_t i = 0; i < b.size() && b[i] == '.'; i++)
		b[i] = '_';
	return b.empty() ? std::string("frame") : b;
}

// One distinct result folder name per frame: a name shared by several frames
// (a/frame.png and b/frame.png, scan1.png and scan1.tiff) gets _2, _3, ...
// in the order given, each reported.
std::vector<std::string> result_names(const Args &a, const std::vector<std::string> &frames)
{
	std::vector<std::string> names;
	std::map<std::string, int> used;
	for (const std::string &f : frames)
		used[stem(f)]++;
	std::map<std::string, int> seen;
	for (const std::string &f : frames) {
		std::string n = stem(f);
		if (++seen[n] > 1) {
			std::string m;
			for (int k = seen[n]; used.count(m = n + "_" + std::to_string(k)); k++) {
			}
			used[m] = 1;
			if (!a.quiet)
				std::fprintf(stderr, "decode: %s shares the name '%s' with an earlier frame: its results go to %s/%s\n",
					     f.c_str(), n.c_str(), a.str("out").c_str(), m.c_str());
			n = m;
		}
		names.push_back(n);
	}
	return names;
}

Status run(const Args &a)
{
	Status s = a.only({"calib", "out", "stages", "keep-going", "threads"}, {&output_option_keys()});
	if (!s)
		return s;
	if (!a.has("out"))
		return {Error::Usage, "--out DIR is required (see fringe decode --help)"};
	if (a.positional.empty())
		return {Error::Usage, "no frames given (see fringe decode --help)"};
	OutputOptions oo;
	if (!(s = parse_output_options(a.opts_, oo)))
		return s;
	bool stages = a.has("stages") || oo.report;
	std::vector<std::string> frames;
	if (!(s = collect(a.positional, frames)))
		return s;
	Calibrated c;
	if (!(s = load_calibrated(a, 0, 0, c)))
		return s;

	const std::vector<std::string> names = result_names(a, frames);
	Json j;
	j.begin_object().str("calib", a.str("calib"));
	warnings_json(j, c);
	j.begin_array("frames");
	Status last = Status::ok();
	long ok = 0;
	for (size_t i = 0; i < frames.size(); i++) {
		const std::string &f = frames[i];
		std::string dir = frames.size() == 1 ? a.str("out") : a.str("out") + "/" + names[i];
		if (!(s = check_stop("before the next frame")))
			break;
		ScanResult r;
		r.source = f;
		std::vector<std::string> written;
		OutputSummary sum;
		s = read_frame(f, r.frame);
		if (s)
			s = process_frame(*c.cal, c.decoder, bgr_view(r.frame), r, pipeline_options(oo, stages)).context(f);
		if (s)
			s = finish_result(c, r, oo, dir, &written, &sum);
		j.begin_object().str("frame", f).boolean("ok", s.is_ok());
		if (s) {
			ok++;
			j.str("out", dir);
			result_json(j, r, sum);
			progress(a, "decode: [" + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + "] " + f +
					    ": " + std::to_string(sum.vertices) + " points -> " + dir);
		} else {
			j.str("error", s.message()).integer("exit_code", s.exit_code());
			if (!a.quiet && frames.size() > 1) // a single frame's error is main's to print
				std::fprintf(stderr, "\ndecode: %s\n", s.message().c_str());
			last = s;
		}
		j.end_object();
		if (!s && (!a.has("keep-going") || s.code() == Error::Interrupted))
			break;
	}
	if (frames.size() > 1 && !a.quiet)
		std::fprintf(stderr, "\n");
	if (!last && frames.size() > 1)
		last = Status(last.code(), std::to_string(frames.size() - size_t(ok)) + " of " +
						   std::to_string(frames.size()) + " frames failed; last: " + last.message());
	j.end_array().integer("decoded", ok).integer("failed", long(frames.size()) - ok).boolean("ok", last.is_ok());
	if (!last)
		j.str("error", last.message()).integer("exit", last.exit_code());
	j.end_object();
	if (a.json)
		std::printf("%s\n", j.text().c_str());
	a.json_written = a.json;
	return last;
}

} // namespace

FRINGE_COMMAND("decode", "decode recorded frames with a calibration into every output", usage(), run);

} // namespace fringe::cli
