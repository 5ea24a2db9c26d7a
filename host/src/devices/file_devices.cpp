#include "devices/file_devices.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <dirent.h>
#include <sys/stat.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/image_file.hpp"

namespace fringe {

int64_t monotonic_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

Status list_images(const std::string &dir, std::vector<std::string> &out)
{
	out.clear();
	DIR *d = opendir(dir.c_str());
	if (!d)
		return {errno == EACCES ? Error::Permission : Error::NotFound,
			"cannot read folder " + dir + ": " + std::strerror(errno)};
	static const char *exts[] = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"};
	while (dirent *e = readdir(d)) {
		std::string n = e->d_name;
		if (n.empty() || n[0] == '.')
			continue;
		std::string low = n;
		std::transform(low.begin(), low.end(), low.begin(), [](unsigned char c) { return std::tolower(c); });
		for (const char *x : exts) {
			size_t k = std::strlen(x);
			if (low.size() > k && low.compare(low.size() - k, k, x) == 0) {
				out.push_back(dir + "/" + n);
				break;
			}
		}
	}
	closedir(d);
	std::sort(out.begin(), out.end());
	return Status::ok();
}

FileCamera::FileCamera(std::vector<std::string> paths, bool loop) : paths_(std::move(paths)), loop_(loop) {}

std::string FileCamera::name() const
{
	return paths_.size() == 1 ? "files " + paths_[0] : "files (" + std::to_string(paths_.size()) + ")";
}

Status FileCamera::start(const CameraConfig &cfg)
{
	stop();
	files_.clear();
	for (const std::string &p : paths_) {
		struct stat st;
		if (stat(p.c_str(), &st) != 0)
			return {Error::NotFound, "camera: no such file or folder: " + p};
		if (S_ISDIR(st.st_mode)) {
			std::vector<std::string> f;
			Status s = list_images(p, f);
			if (!s)
				return s.context("camera");
			files_.insert(files_.end(), f.begin(), f.end());
		} else {
			files_.push_back(p);
		}
	}
	if (files_.empty())
		return {Error::NotFound, "camera: no image files to play"};
	fmt_ = cfg.format;
	for (const std::string &f : files_) {
		cv::Mat m;
		Status rs = read_image_file(f, cv::IMREAD_COLOR, m); // BGR
		if (!rs)
			return rs.context("camera");
		if (frames_.empty()) {
			w_ = uint32_t(m.cols);
			h_ = uint32_t(m.rows);
			if (cfg.width && cfg.height && (cfg.width != w_ || cfg.height != h_))
				return {Error::BadInput, "camera: " + f + " is " + std::to_string(w_) + "x" + std::to_string(h_) +
								 ", the configuration asks for " + std::to_string(cfg.width) +
								 "x" + std::to_string(cfg.height)};
		} else if (uint32_t(m.cols) != w_ || uint32_t(m.rows) != h_) {
			frames_.clear();
			return {Error::BadInput, "camera: " + f + " is not " + std::to_string(w_) + "x" + std::to_string(h_) +
							 " like the first frame"};
		}
		if (fmt_ == PixelFormat::RGB888)
			cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
		std::vector<uint8_t> px(size_t(w_) * h_ * 3);
		for (int y = 0; y < m.rows; y++)
			std::memcpy(px.data() + size_t(y) * w_ * 3, m.ptr(y), size_t(w_) * 3);
		frames_.push_back(std::move(px));
	}
	next_ = 0;
	started_ = true;
	return Status::ok();
}

Status FileCamera::capture(Frame &out, int)
{
	if (!started_)
		return {Error::Device, "camera: not started"};
	if (next_ >= frames_.size()) {
		if (!loop_)
			return {Error::NotFound, "camera: no more recorded frames (" + std::to_string(frames_.size()) + " played)"};
		next_ = 0;
	}
	out = Frame{};
	out.data = frames_[next_].data();
	out.width = w_;
	out.height = h_;
	out.stride = w_ * 3;
	out.format = fmt_;
	out.sequence = seq_++;
	out.timestamp_ns = monotonic_ns();
	next_++;
	return Status::ok();
}

void FileCamera::stop()
{
	started_ = false;
	frames_.clear();
}

ImageDisplay::ImageDisplay(std::string path, uint32_t width, uint32_t height)
	: path_(std::move(path)), w_(width), h_(height)
{
}

Status ImageDisplay::show(const RgbImage &img, int, int64_t &shown_ns)
{
	if ((w_ && img.width > w_) || (h_ && img.height > h_))
		return {Error::BadInput, "display: pattern " + std::to_string(img.width) + "x" + std::to_string(img.height) +
						 " is larger than " + std::to_string(w_) + "x" + std::to_string(h_)};
	if (img.rgb.size() < size_t(img.width) * img.height * 3 || img.width == 0 || img.height == 0)
		return {Error::BadInput, "display: empty or short pattern image"};
	cv::Mat rgb(int(img.height), int(img.width), CV_8UC3, const_cast<uint8_t *>(img.rgb.data())), bgr;
	cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
	Status s = write_image(path_, bgr);
	if (!s)
		return s.context("display");
	shown_++;
	shown_ns = monotonic_ns();
	return Status::ok();
}

} // namespace fringe
