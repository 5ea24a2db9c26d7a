#include "devices/libcamera_camera.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <glob.h>
#include <map>
#include <mutex>
#include <unistd.h>

#include <libcamera/camera_manager.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/property_ids.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>

#include "devices/libcamera_compat.hpp"
#include "devices/mapped_buffer.hpp"
#include "devices/request_loop.hpp"

namespace fringe {

namespace lcam = libcamera;

namespace {

// libcamera allows one CameraManager per process; the camera and the device
// listing share it through this cache (a factory-style process global).
std::mutex g_cm_mutex;
std::weak_ptr<lcam::CameraManager> g_cm;

Status camera_manager(std::shared_ptr<lcam::CameraManager> &out)
{
	std::lock_guard<std::mutex> l(g_cm_mutex);
	out = g_cm.lock();
	if (out)
		return Status::ok();
	// libcamera logs INFO lines to stderr by default; keep errors only unless
	// the user asked for more (its logger reads this when first used).
	setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0);
	std::shared_ptr<lcam::CameraManager> cm(new lcam::CameraManager(), [](lcam::CameraManager *c) {
		c->stop();
		delete c;
	});
	int r = cm->start();
	if (r < 0)
		return {Error::Device, std::string("libcamera: cannot start the camera manager: ") + std::strerror(-r)};
	g_cm = cm;
	out = cm;
	return Status::ok();
}

// Our PixelFormat names memory order (as OpenCV does); libcamera's formats
// are DRM fourccs named the other way round (docs/hardware.md §2.2).
lcam::PixelFormat to_lc(PixelFormat f)
{
	return f == PixelFormat::BGR888 ? lcam::formats::RGB888 : lcam::formats::BGR888;
}

bool from_lc(const lcam::PixelFormat &f, PixelFormat &out)
{
	if (f == lcam::formats::RGB888) {
		out = PixelFormat::BGR888;
		return true;
	}
	if (f == lcam::formats::BGR888) {
		out = PixelFormat::RGB888;
		return true;
	}
	return false;
}

std::string size_text(const lcam::Size &s)
{
	return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// A permission problem on the media/video nodes, if there is one.
std::string node_permission_problem()
{
	for (const char *pat : {"/dev/media*", "/dev/video*"}) {
		glob_t g{};
		if (glob(pat, 0, nullptr, &g) == 0) {
			for (size_t i = 0; i < g.gl_pathc; i++) {
				if (access(g.gl_pathv[i], R_OK | W_OK) != 0) {
					std::string p = g.gl_pathv[i];
					globfree(&g);
					return "no permission on " + p +
					       ": join group video (sudo usermod -aG video $USER) and log in again";
				}
			}
		}
		globfree(&g);
	}
	return "";
}

} // namespace

struct LibcameraCamera::Impl {
	std::shared_ptr<lcam::CameraManager> cm;
	std::shared_ptr<lcam::Camera> cam;
	bool acquired = false, started = false, connected = false;
	std::unique_ptr<lcam::CameraConfiguration> config;
	lcam::Stream *stream = nullptr;
	std::unique_ptr<lcam::FrameBufferAllocator> alloc;
	std::vector<std::unique_ptr<lcam::Request>> requests;
	using Maps = std::map<const lcam::FrameBuffer *, std::unique_ptr<MappedBuffer>>;
	std::shared_ptr<Maps> maps;
	RequestLoop loop;
	std::atomic<bool> disconnected{false};
	uint32_t w = 0, h = 0, stride = 0;
	PixelFormat fmt = PixelFormat::BGR888;
	std::string adjusted, id;
	unsigned cancelled_in_row = 0;

	Impl()
		: loop([this](void *p) {
			  auto *r = static_cast<lcam::Request *>(p);
			  r->reuse(lcam::Request::ReuseBuffers);
			  return cam->queueRequest(r);
		  })
	{
	}

	// libcamera's thread: hand over and return.
	void on_complete(lcam::Request *r) { loop.complete(r, r->status() == lcam::Request::RequestCancelled); }
	void on_disconnect() { disconnected = true; }

	void teardown()
	{
		loop.stop();
		if (cam && started)
			cam->stop(); // cancels what is queued; the loop ignores the cancellations
		started = false;
		if (cam && connected) {
			cam->requestCompleted.disconnect(this);
			cam->disconnected.disconnect(this);
			connected = false;
		}
		requests.clear();
		maps.reset(); // frames still held keep their own reference to the mappings
		if (alloc && stream)
			alloc->free(stream);
		alloc.reset();
		stream = nullptr;
		config.reset();
		if (cam && acquired)
			cam->release();
		acquired = false;
		cam.reset();
		w = h = stride = 0;
	}
};

LibcameraCamera::LibcameraCamera() : impl_(std::make_unique<Impl>()) {}

LibcameraCamera::~LibcameraCamera()
{
	impl_->teardown();
}

uint32_t LibcameraCamera::width() const
{
	return impl_->w;
}

uint32_t LibcameraCamera::height() const
{
	return impl_->h;
}

std::string LibcameraCamera::name() const
{
	return impl_->id.empty() ? "libcamera" : "libcamera " + impl_->id;
}

std::string LibcameraCamera::adjusted() const
{
	return impl_->adjusted;
}

Status LibcameraCamera::start(const CameraConfig &cfg)
{
	Impl &m = *impl_;
	m.teardown();
	m.adjusted.clear();
	m.cancelled_in_row = 0;
	m.disconnected = false;
	Status s = camera_manager(m.cm);
	if (!s)
		return s;
	auto cams = m.cm->cameras();
	if (cams.empty()) {
		std::string p = node_permission_problem();
		return p.empty() ? Status(Error::NotFound, "camera: libcamera finds no camera (check the cable, the "
							   "camera overlay in config.txt, and that udev is running)")
				 : Status(Error::Permission, "camera: " + p);
	}
	bool index = !cfg.id.empty() && std::all_of(cfg.id.begin(), cfg.id.end(), [](char c) {
		return std::isdigit(static_cast<unsigned char>(c));
	});
	if (cfg.id.empty()) {
		m.cam = cams[0];
	} else if (index) {
		unsigned long i = std::strtoul(cfg.id.c_str(), nullptr, 10);
		if (i >= cams.size())
			return {Error::NotFound, "camera: no camera " + cfg.id + " (" + std::to_string(cams.size()) + " found)"};
		m.cam = cams[i];
	} else {
		m.cam = m.cm->get(cfg.id);
		if (!m.cam)
			return {Error::NotFound, "camera: no camera with id '" + cfg.id + "' (fringe devices lists them)"};
	}
	m.id = m.cam->id();
	if (m.cam->acquire() < 0) {
		m.cam.reset();
		return {Error::Device, "camera: " + m.id + " is in use by another program"};
	}
	m.acquired = true;

	m.config = m.cam->generateConfiguration({lcam::StreamRole::Viewfinder});
	if (!m.config || m.config->empty()) {
		m.teardown();
		return {Error::Device, "camera: " + m.id + " offers no viewfinder stream"};
	}
	lcam::StreamConfiguration &sc = m.config->at(0);
	const lcam::PixelFormat want = to_lc(cfg.format);
	sc.pixelFormat = want;
	if (cfg.width && cfg.height)
		sc.size = lcam::Size(cfg.width, cfg.height);
	sc.bufferCount = std::max(2u, cfg.buffers);
	lc::set_identity_orientation(*m.config);
	const lcam::Size asked = sc.size;
	switch (m.config->validate()) {
	case lcam::CameraConfiguration::Invalid:
		m.teardown();
		return {Error::Device, "camera: " + m.id + " rejects the stream configuration"};
	case lcam::CameraConfiguration::Adjusted:
		if (sc.size != asked)
			m.adjusted = size_text(asked) + " -> " + size_text(sc.size);
		break;
	case lcam::CameraConfiguration::Valid:
		break;
	}
	if (!from_lc(sc.pixelFormat, m.fmt) || sc.pixelFormat != want) {
		std::string got = sc.pixelFormat.toString();
		m.teardown();
		return {Error::Device, "camera: " + m.id + " cannot deliver " +
					       std::string(cfg.format == PixelFormat::BGR888 ? "BGR888" : "RGB888") +
					       " (offers " + got + ")"};
	}
	if (m.cam->configure(m.config.get()) < 0) {
		m.teardown();
		return {Error::Device, "camera: " + m.id + ": configure failed"};
	}
	m.stream = sc.stream();
	m.w = sc.size.width;
	m.h = sc.size.height;
	m.stride = sc.stride;

	// Buffers: allocate, map once, one request per buffer.
	m.alloc = std::make_unique<lcam::FrameBufferAllocator>(m.cam);
	if (m.alloc->allocate(m.stream) < 0) {
		m.teardown();
		return {Error::Device, "camera: cannot allocate buffers"};
	}
	m.maps = std::make_shared<Impl::Maps>();
	for (const std::unique_ptr<lcam::FrameBuffer> &fb : m.alloc->buffers(m.stream)) {
		std::vector<PlaneDesc> pd;
		const auto &planes = fb->planes(); // a vector up to 0.5, a Span from 0.6: both iterate
		for (const lcam::FrameBuffer::Plane &p : planes)
			pd.push_back({p.fd.get(), p.offset, p.length});
		auto mb = std::make_unique<MappedBuffer>();
		s = mb->map(pd);
		if (!s) {
			m.teardown();
			return s.context("camera");
		}
		if (mb->planes() < 1 || mb->plane_length(0) < size_t(m.stride) * m.h) {
			m.teardown();
			return {Error::Device, "camera: buffer smaller than stride x height"};
		}
		std::unique_ptr<lcam::Request> r = m.cam->createRequest();
		if (!r || r->addBuffer(m.stream, fb.get()) < 0) {
			m.teardown();
			return {Error::Device, "camera: cannot create a request"};
		}
		(*m.maps)[fb.get()] = std::move(mb);
		m.requests.push_back(std::move(r));
	}

	// Controls: manual exposure and gain with AE off; fixed frame duration.
	const lcam::ControlInfoMap &ci = m.cam->controls();
	lcam::ControlList ctrls(ci);
	if (cfg.exposure_us > 0) {
		if (!lc::has_manual_exposure(ci)) {
			m.teardown();
			return {Error::Device, "camera: " + m.id + " has no manual exposure control"};
		}
		lc::set_manual_exposure(ctrls, static_cast<int32_t>(cfg.exposure_us));
	}
	if (cfg.analogue_gain > 0) {
		if (ci.find(&lcam::controls::AnalogueGain) == ci.end()) {
			m.teardown();
			return {Error::Device, "camera: " + m.id + " has no analogue gain control"};
		}
		lc::set_manual_gain(ctrls, static_cast<float>(cfg.analogue_gain));
	}
	if (cfg.frame_duration_us > 0) {
		if (ci.find(&lcam::controls::FrameDurationLimits) == ci.end()) {
			m.teardown();
			return {Error::Device, "camera: " + m.id + " has no frame duration control"};
		}
		const int64_t d = cfg.frame_duration_us;
		ctrls.set(lcam::controls::FrameDurationLimits, lcam::Span<const int64_t, 2>({d, d}));
	}

	m.cam->requestCompleted.connect(&m, &Impl::on_complete);
	m.cam->disconnected.connect(&m, &Impl::on_disconnect);
	m.connected = true;
	if (m.cam->start(&ctrls) < 0) {
		m.teardown();
		return {Error::Device, "camera: " + m.id + ": start failed"};
	}
	m.started = true;
	m.loop.start();
	for (auto &r : m.requests) {
		if (m.cam->queueRequest(r.get()) < 0) {
			m.teardown();
			return {Error::Device, "camera: cannot queue a request"};
		}
	}
	return Status::ok();
}

Status LibcameraCamera::capture(Frame &out, int timeout_ms)
{
	Impl &m = *impl_;
	if (!m.started)
		return {Error::Device, "camera: not started"};
	if (m.disconnected)
		return {Error::Device, "camera: " + m.id + " was disconnected"};
	if (m.loop.lost() >= m.requests.size())
		return {Error::Device, "camera: " + m.id + " no longer accepts requests"};
	void *p = nullptr;
	bool cancelled = false;
	Status s = m.loop.wait(timeout_ms, p, cancelled);
	if (!s)
		return m.disconnected ? Status(Error::Device, "camera: " + m.id + " was disconnected") : s;
	auto *r = static_cast<lcam::Request *>(p);
	if (cancelled) {
		m.loop.requeue(r);
		if (++m.cancelled_in_row > 3)
			return {Error::Device, "camera: " + m.id + " keeps cancelling requests"};
		return {Error::BadInput, "camera: frame dropped (request cancelled)"};
	}
	auto it = r->buffers().find(m.stream);
	if (it == r->buffers().end()) {
		m.loop.requeue(r);
		return {Error::Internal, "camera: completed request without our stream"};
	}
	const lcam::FrameBuffer *fb = it->second;
	const lcam::FrameMetadata &md = fb->metadata();
	if (md.status != lcam::FrameMetadata::FrameSuccess) {
		unsigned seq = md.sequence;
		m.loop.requeue(r);
		return {Error::BadInput, "camera: frame " + std::to_string(seq) + " dropped (" +
						 (md.status == lcam::FrameMetadata::FrameCancelled ? "cancelled" : "error") + ")"};
	}
	m.cancelled_in_row = 0;
	MappedBuffer *mb = m.maps->at(fb).get();
	s = mb->sync(true);
	if (!s) {
		m.loop.requeue(r);
		return s.context("camera");
	}
	out = Frame{};
	out.data = mb->plane(0);
	out.width = m.w;
	out.height = m.h;
	out.stride = m.stride;
	out.format = m.fmt;
	out.sequence = md.sequence;
	auto ts = r->metadata().get(lcam::controls::SensorTimestamp);
	out.timestamp_ns = ts ? *ts : static_cast<int64_t>(md.timestamp);
	auto ex = r->metadata().get(lcam::controls::ExposureTime);
	out.exposure_us = ex ? *ex : 0;
	// Dropping the last copy ends the CPU access and requeues the request.
	out.hold = m.loop.hold(r, [mb] { (void)mb->sync(false); }, m.maps);
	return Status::ok();
}

void LibcameraCamera::stop()
{
	impl_->teardown();
}

Status LibcameraCamera::list(std::vector<CameraInfo> &out)
{
	out.clear();
	std::shared_ptr<lcam::CameraManager> cm;
	Status s = camera_manager(cm);
	if (!s)
		return s;
	for (const std::shared_ptr<lcam::Camera> &cam : cm->cameras()) {
		CameraInfo ci;
		ci.id = cam->id();
		auto model = cam->properties().get(lcam::properties::Model);
		ci.model = model ? *model : "";
		std::unique_ptr<lcam::CameraConfiguration> c = cam->generateConfiguration({lcam::StreamRole::Viewfinder});
		if (!c || c->empty()) {
			ci.problem = "offers no viewfinder stream";
			out.push_back(ci);
			continue;
		}
		const lcam::StreamFormats &f = c->at(0).formats();
		std::string others;
		for (const lcam::PixelFormat &pf : f.pixelformats()) {
			PixelFormat ours;
			if (!from_lc(pf, ours)) {
				others += (others.empty() ? "" : ", ") + pf.toString();
				continue;
			}
			const char *name = ours == PixelFormat::BGR888 ? "BGR888" : "RGB888";
			std::vector<lcam::Size> sizes = f.sizes(pf);
			if (sizes.empty()) {
				lcam::SizeRange sr = f.range(pf);
				ci.modes.push_back(size_text(sr.min) + ".." + size_text(sr.max) + "-" + name);
			}
			for (const lcam::Size &sz : sizes)
				ci.modes.push_back(size_text(sz) + "-" + name);
		}
		if (ci.modes.empty())
			ci.problem = "no RGB888/BGR888 stream (offers " + others + ")";
		out.push_back(ci);
	}
	if (out.empty()) {
		std::string p = node_permission_problem();
		if (!p.empty()) {
			CameraInfo ci;
			ci.id = "(camera nodes)";
			ci.problem = p;
			out.push_back(ci);
		}
	}
	return Status::ok();
}

} // namespace fringe
