// fringe profile: cross sections of a height image written earlier (the
// float TIFF, or the 16-bit PNG with its scale and offset).
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "core/json.hpp"
#include "io/atomic_file.hpp"
#include "io/height_image.hpp"
#include "io/outputs.hpp"
#include "io/profile.hpp"

namespace fringe::cli {

static Status run_profile(const Args &a)
{
	Status s = a.only({"profile", "out"});
	if (!s)
		return s;
	if (a.positional.size() != 1)
		return {Error::Usage, "profile: give one height image (height.tiff or height.png); see fringe profile --help"};
	if (!a.has("profile") || a.str("profile").empty())
		return {Error::Usage, "profile: --profile is required (row:Y, col:X or line:X0,Y0,X1,Y1)"};
	OutputOptions o;
	if (!(s = parse_output_options({{"profile", a.str("profile")}}, o)))
		return s;
	const std::string &in = a.positional[0];
	cv::Mat height;
	if (!(s = read_height_image(in, height)))
		return s.context("profile: " + in + " (a height.tiff or height.png written by fringe decode)");
	const std::string out = a.str("out", ".");
	if (!(s = ensure_dir(out)))
		return s.context("profile");
	std::vector<std::string> written;
	for (const ProfileSpec &p : o.profiles) {
		verbose(a, "profile " + p.name());
		if (!(s = write_profile(out, height, cv::Mat(), p, &written)))
			return s.context("profile");
	}
	if (a.json) {
		Json j;
		j.begin_object().str("input", in).integer("width", height.cols).integer("height", height.rows);
		j.begin_array("written");
		for (const std::string &w : written)
			j.str(nullptr, w);
		j.end_array().end_object();
		std::printf("%s\n", j.text().c_str());
	}
	for (const std::string &w : written)
		info(a, "wrote " + w);
	return Status::ok();
}

FRINGE_COMMAND("profile", "cross-section profiles (CSV and plot) of a height image",
	       "usage: fringe profile HEIGHT_IMAGE --profile SPECS [--out DIR] [--json] [--quiet] [--verbose]\n"
	       "\n"
	       "Samples a height image (height.tiff, float mm with NaN invalid, or height.png with its\n"
	       "fringe:scale_mm / fringe:offset_mm text) along rows, columns or lines and writes\n"
	       "DIR/profile_<name>.csv (distance_px,x_mm,y_mm,height_mm; x and y are nan: a height image\n"
	       "has no world coordinates, use --profile with fringe decode for them) and a plot\n"
	       "DIR/profile_<name>.png (distance in px, height in mm).\n"
	       "\n"
	       "  --profile SPECS   row:Y, col:X or line:X0,Y0,X1,Y1 in px; several separated by ';' or spaces\n"
	       "  --out DIR         output folder, created if missing (default .)\n"
	       "  --json            print the files written as JSON on stdout\n"
	       "\n"
	       "example: fringe profile out/height.tiff --profile \"row:480;line:0,0,1279,959\" --out out\n",
	       run_profile);

} // namespace fringe::cli
