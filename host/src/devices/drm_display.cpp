#include "devices/drm_display.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <glob.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>

#include <drm_fourcc.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

namespace fringe {

// ---- pure choices ----------------------------------------------------------

Status select_connector(const std::vector<DrmConnectorDesc> &c, const std::string &want, size_t &idx)
{
	std::string seen;
	for (const auto &d : c)
		seen += (seen.empty() ? "" : ", ") + d.name + (d.connected ? " (connected)" : " (disconnected)");
	if (seen.empty())
		seen = "none";
	if (!want.empty()) {
		for (size_t i = 0; i < c.size(); i++) {
			if (c[i].name != want)
				continue;
			if (!c[i].connected)
				return {Error::NotFound, "display: " + want + " has no display connected"};
			if (c[i].modes.empty())
				return {Error::NotFound, "display: " + want + " reports no modes (no EDID?)"};
			idx = i;
			return Status::ok();
		}
		return {Error::NotFound, "display: no connector " + want + " (connectors: " + seen + ")"};
	}
	for (int pass = 0; pass < 2; pass++)
		for (size_t i = 0; i < c.size(); i++)
			if (c[i].connected && !c[i].modes.empty() && (pass == 1 || c[i].hdmi)) {
				idx = i;
				return Status::ok();
			}
	return {Error::NotFound, "display: no connected display (connectors: " + seen + ")"};
}

Status select_mode(const std::vector<DrmMode> &m, uint32_t width, uint32_t height, uint32_t hz, size_t &idx,
		   std::string &note)
{
	note.clear();
	if (m.empty())
		return {Error::NotFound, "display: the connector reports no modes"};
	auto text = [](const DrmMode &x) {
		return std::to_string(x.width) + "x" + std::to_string(x.height) + "@" + std::to_string(x.refresh_hz);
	};
	size_t pref = 0;
	for (size_t i = 0; i < m.size(); i++)
		if (m[i].preferred) {
			pref = i;
			break;
		}
	if (width == 0 || height == 0) {
		idx = pref;
		return Status::ok();
	}
	long best = -1;
	for (size_t i = 0; i < m.size(); i++) {
		if (m[i].width != width || m[i].height != height)
			continue;
		if (hz && m[i].refresh_hz == hz) {
			idx = i;
			return Status::ok();
		}
		if (best < 0 || m[i].refresh_hz > m[size_t(best)].refresh_hz)
			best = long(i);
	}
	std::string asked = std::to_string(width) + "x" + std::to_string(height) + (hz ? "@" + std::to_string(hz) : "");
	if (best >= 0) {
		idx = size_t(best);
		if (hz)
			note = asked + " not offered; using " + text(m[idx]);
		return Status::ok();
	}
	idx = pref;
	note = asked + " not offered; using " + (m[pref].preferred ? "the preferred mode " : "") + text(m[pref]);
	return Status::ok();
}

Status blit_xrgb8888(const RgbImage &img, uint8_t *dst, uint32_t w, uint32_t h, uint32_t pitch)
{
	if (img.width > w || img.height > h)
		return {Error::BadInput, "display: pattern " + std::to_string(img.width) + "x" + std::to_string(img.height) +
						 " does not fit the mode " + std::to_string(w) + "x" + std::to_string(h)};
	if (img.rgb.size() < size_t(img.width) * img.height * 3)
		return {Error::BadInput, "display: pattern image data is short"};
	const uint32_t x0 = (w - img.width) / 2, y0 = (h - img.height) / 2;
	for (uint32_t y = 0; y < h; y++) {
		uint32_t *row = reinterpret_cast<uint32_t *>(dst + size_t(y) * pitch);
		if (y < y0 || y >= y0 + img.height) {
			std::fill(row, row + w, 0u);
			continue;
		}
		std::fill(row, row + x0, 0u);
		const uint8_t *s = img.rgb.data() + size_t(y - y0) * img.width * 3;
		for (uint32_t x = 0; x < img.width; x++, s += 3) // XRGB8888: 0xXXRRGGBB in a little-endian word
			row[x0 + x] = uint32_t(s[0]) << 16 | uint32_t(s[1]) << 8 | s[2];
		std::fill(row + x0 + img.width, row + w, 0u);
	}
	return Status::ok();
}

// ---- the device --------------------------------------------------------------

namespace {

std::string connector_name(const drmModeConnector *c)
{
	const char *t = drmModeGetConnectorTypeName(c->connector_type);
	return std::string(t ? t : "Unknown") + "-" + std::to_string(c->connector_type_id);
}

std::vector<std::string> cards()
{
	std::vector<std::string> out;
	glob_t g{};
	if (glob("/dev/dri/card*", 0, nullptr, &g) == 0)
		for (size_t i = 0; i < g.gl_pathc; i++)
			out.push_back(g.gl_pathv[i]);
	globfree(&g);
	return out;
}

Status open_card(const std::string &path, int &fd)
{
	fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
	if (fd >= 0)
		return Status::ok();
	int e = errno;
	if (e == EACCES || e == EPERM)
		return {Error::Permission, "display: no permission on " + path +
						   ": join group video (sudo usermod -aG video $USER) and log in again"};
	if (e == ENOENT)
		return {Error::NotFound, "display: no DRM device " + path};
	return {Error::Device, "display: cannot open " + path + ": " + std::strerror(e)};
}

// Reads the connectors of an open card. False if it is not a KMS device.
bool read_connectors(int fd, std::vector<DrmConnectorDesc> &out, std::vector<std::vector<drmModeModeInfo>> *raw)
{
	drmModeRes *res = drmModeGetResources(fd);
	if (!res)
		return false;
	for (int i = 0; i < res->count_connectors; i++) {
		drmModeConnector *c = drmModeGetConnector(fd, res->connectors[i]);
		if (!c)
			continue;
		DrmConnectorDesc d;
		d.id = c->connector_id;
		d.name = connector_name(c);
		d.connected = c->connection == DRM_MODE_CONNECTED;
		d.hdmi = c->connector_type == DRM_MODE_CONNECTOR_HDMIA || c->connector_type == DRM_MODE_CONNECTOR_HDMIB;
		std::vector<drmModeModeInfo> modes;
		for (int k = 0; k < c->count_modes; k++) {
			const drmModeModeInfo &mi = c->modes[k];
			d.modes.push_back({mi.hdisplay, mi.vdisplay, mi.vrefresh, (mi.type & DRM_MODE_TYPE_PREFERRED) != 0});
			modes.push_back(mi);
		}
		out.push_back(std::move(d));
		if (raw)
			raw->push_back(std::move(modes));
		drmModeFreeConnector(c);
	}
	drmModeFreeResources(res);
	return true;
}

int64_t now_ns()
{
	timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

} // namespace

struct DrmDisplay::Impl {
	int fd = -1;
	std::string card, conn_name, note;
	uint32_t conn_id = 0, crtc_id = 0;
	drmModeModeInfo mode{};
	drmModeCrtc *saved = nullptr;
	struct Buf {
		uint32_t handle = 0, fb = 0, pitch = 0;
		uint64_t size = 0;
		uint8_t *map = nullptr;
	} buf[2];
	int front = 0;
	bool flip_pending = false, monotonic = true;
	uint32_t seq = 0, skipped = 0;
	int64_t flip_ns = 0;
	bool have_seq = false;

	static void on_flip(int, unsigned int sequence, unsigned int sec, unsigned int usec, unsigned int, void *ud)
	{
		auto *m = static_cast<Impl *>(ud);
		m->flip_pending = false;
		if (m->have_seq && sequence > m->seq + 1)
			m->skipped = sequence - m->seq - 1;
		else
			m->skipped = 0;
		m->seq = sequence;
		m->have_seq = true;
		m->flip_ns = m->monotonic ? int64_t(sec) * 1000000000 + int64_t(usec) * 1000 : now_ns();
	}

	Status wait_flip(int timeout_ms)
	{
		auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
		drmEventContext ev{};
		ev.version = 3; // page_flip_handler2
		ev.page_flip_handler2 = on_flip;
		while (flip_pending) {
			auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
											  std::chrono::steady_clock::now())
					    .count();
			if (left <= 0)
				return {Error::Timeout, "display: page flip not completed within " +
								std::to_string(timeout_ms) + " ms"};
			pollfd p{fd, POLLIN, 0};
			int r = poll(&p, 1, int(left));
			if (r < 0 && errno != EINTR)
				return {Error::Device, std::string("display: poll: ") + std::strerror(errno)};
			if (r > 0 && drmHandleEvent(fd, &ev) != 0)
				return {Error::Device, "display: cannot read the DRM event"};
		}
		return Status::ok();
	}

	void destroy_buf(Buf &b)
	{
		if (b.map)
			munmap(b.map, b.size);
		if (b.fb)
			drmModeRmFB(fd, b.fb);
		if (b.handle) {
			drm_mode_destroy_dumb d{};
			d.handle = b.handle;
			drmIoctl(fd, DRM_IOCTL_MODE_DESTROY_DUMB, &d);
		}
		b = Buf{};
	}

	Status create_buf(Buf &b, uint32_t w, uint32_t h)
	{
		drm_mode_create_dumb c{};
		c.width = w;
		c.height = h;
		c.bpp = 32;
		if (drmIoctl(fd, DRM_IOCTL_MODE_CREATE_DUMB, &c) < 0)
			return {Error::Device, std::string("display: cannot create a dumb buffer: ") + std::strerror(errno)};
		b.handle = c.handle;
		b.pitch = c.pitch;
		b.size = c.size;
		uint32_t handles[4] = {b.handle}, pitches[4] = {b.pitch}, offsets[4] = {0};
		if (drmModeAddFB2(fd, w, h, DRM_FORMAT_XRGB8888, handles, pitches, offsets, &b.fb, 0) < 0)
			return {Error::Device, std::string("display: cannot add a framebuffer: ") + std::strerror(errno)};
		drm_mode_map_dumb mreq{};
		mreq.handle = b.handle;
		if (drmIoctl(fd, DRM_IOCTL_MODE_MAP_DUMB, &mreq) < 0)
			return {Error::Device, std::string("display: cannot map a dumb buffer: ") + std::strerror(errno)};
		void *a = mmap(nullptr, b.size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, static_cast<off_t>(mreq.offset));
		if (a == MAP_FAILED)
			return {Error::Device, std::string("display: mmap: ") + std::strerror(errno)};
		b.map = static_cast<uint8_t *>(a);
		std::memset(b.map, 0, b.size);
		return Status::ok();
	}

	void close()
	{
		if (fd < 0)
			return;
		if (flip_pending)
			(void)wait_flip(100);
		if (saved) {
			// Put back what was on screen before (mode and framebuffer).
			drmModeSetCrtc(fd, saved->crtc_id, saved->buffer_id, saved->x, saved->y, &conn_id, 1,
				       saved->mode_valid ? &saved->mode : nullptr);
			drmModeFreeCrtc(saved);
			saved = nullptr;
		}
		for (Buf &b : buf)
			destroy_buf(b);
		::close(fd);
		fd = -1;
		have_seq = false;
	}
};

DrmDisplay::DrmDisplay() : impl_(std::make_unique<Impl>()) {}

DrmDisplay::~DrmDisplay()
{
	impl_->close();
}

void DrmDisplay::close()
{
	impl_->close();
}

uint32_t DrmDisplay::width() const
{
	return impl_->fd >= 0 ? impl_->mode.hdisplay : 0;
}

uint32_t DrmDisplay::height() const
{
	return impl_->fd >= 0 ? impl_->mode.vdisplay : 0;
}

std::string DrmDisplay::name() const
{
	return impl_->fd >= 0 ? impl_->card + " " + impl_->conn_name : "drm (closed)";
}

uint32_t DrmDisplay::last_sequence() const
{
	return impl_->seq;
}

uint32_t DrmDisplay::skipped() const
{
	return impl_->skipped;
}

std::string DrmDisplay::mode_note() const
{
	return impl_->note;
}

Status DrmDisplay::open(const DrmConfig &cfg)
{
	Impl &m = *impl_;
	m.close();
	std::vector<std::string> candidates;
	if (!cfg.card.empty())
		candidates.push_back(cfg.card.find('/') == std::string::npos ? "/dev/dri/" + cfg.card : cfg.card);
	else
		candidates = cards();
	if (candidates.empty())
		return {Error::NotFound, "display: no DRM device (/dev/dri/card*); on a Pi enable "
					 "dtoverlay=vc4-kms-v3d in config.txt"};
	Status last;
	for (const std::string &path : candidates) {
		int fd;
		Status s = open_card(path, fd);
		if (!s) {
			last = s;
			continue;
		}
		std::vector<DrmConnectorDesc> conns;
		std::vector<std::vector<drmModeModeInfo>> raw;
		size_t ci = 0, mi = 0;
		if (!read_connectors(fd, conns, &raw)) {
			::close(fd); // a render-only node (the Pi's v3d): not a display
			last = {Error::NotFound, "display: " + path + " has no display pipeline"};
			continue;
		}
		s = select_connector(conns, cfg.connector, ci);
		if (s)
			s = select_mode(conns[ci].modes, cfg.width, cfg.height, cfg.refresh_hz, mi, m.note);
		if (!s) {
			::close(fd);
			last = s.context(path);
			continue;
		}
		m.fd = fd;
		m.card = path;
		m.conn_id = conns[ci].id;
		m.conn_name = conns[ci].name;
		m.mode = raw[ci][mi];
		break;
	}
	if (m.fd < 0)
		return last;

	uint64_t cap = 0;
	m.monotonic = drmGetCap(m.fd, DRM_CAP_TIMESTAMP_MONOTONIC, &cap) == 0 && cap == 1;
	if (!drmIsMaster(m.fd) && drmSetMaster(m.fd) != 0) {
		m.close();
		return {Error::Permission, "display: not DRM master on " + m.card +
						   ": another program (a desktop or compositor) owns the display; stop "
						   "it or run from a text console"};
	}
	// A CRTC the connector's encoders can drive; prefer the one in use.
	drmModeRes *res = drmModeGetResources(m.fd);
	drmModeConnector *c = res ? drmModeGetConnector(m.fd, m.conn_id) : nullptr;
	if (c) {
		drmModeEncoder *cur = c->encoder_id ? drmModeGetEncoder(m.fd, c->encoder_id) : nullptr;
		if (cur && cur->crtc_id)
			m.crtc_id = cur->crtc_id;
		if (cur)
			drmModeFreeEncoder(cur);
		for (int e = 0; e < c->count_encoders && !m.crtc_id; e++) {
			drmModeEncoder *enc = drmModeGetEncoder(m.fd, c->encoders[e]);
			if (!enc)
				continue;
			for (int k = 0; k < res->count_crtcs; k++)
				if (enc->possible_crtcs & (1u << k)) {
					m.crtc_id = res->crtcs[k];
					break;
				}
			drmModeFreeEncoder(enc);
		}
		drmModeFreeConnector(c);
	}
	if (res)
		drmModeFreeResources(res);
	if (!m.crtc_id) {
		m.close();
		return {Error::Device, "display: no CRTC can drive " + m.conn_name};
	}
	m.saved = drmModeGetCrtc(m.fd, m.crtc_id);
	for (auto &b : m.buf) {
		Status s = m.create_buf(b, m.mode.hdisplay, m.mode.vdisplay);
		if (!s) {
			m.close();
			return s;
		}
	}
	m.front = 0;
	if (drmModeSetCrtc(m.fd, m.crtc_id, m.buf[0].fb, 0, 0, &m.conn_id, 1, &m.mode) != 0) {
		int e = errno;
		m.close();
		if (e == EACCES || e == EPERM)
			return {Error::Permission, "display: not DRM master: another program (a desktop or compositor) "
						   "owns the display; stop it or run from a text console"};
		return {Error::Device, std::string("display: modeset failed: ") + std::strerror(e)};
	}
	return Status::ok();
}

Status DrmDisplay::show(const RgbImage &img, int timeout_ms, int64_t &shown_ns)
{
	Impl &m = *impl_;
	if (m.fd < 0)
		return {Error::Device, "display: not open"};
	auto t0 = std::chrono::steady_clock::now();
	if (m.flip_pending) {
		Status s = m.wait_flip(timeout_ms); // a flip left over from a timed-out show
		if (!s)
			return s;
	}
	const int back = 1 - m.front;
	Impl::Buf &b = m.buf[back];
	Status s = blit_xrgb8888(img, b.map, m.mode.hdisplay, m.mode.vdisplay, b.pitch);
	if (!s)
		return s;
	if (drmModePageFlip(m.fd, m.crtc_id, b.fb, DRM_MODE_PAGE_FLIP_EVENT, &m) != 0) {
		int e = errno;
		return {e == EACCES || e == EPERM ? Error::Permission : Error::Device,
			std::string("display: page flip failed: ") + std::strerror(e)};
	}
	m.flip_pending = true;
	int left = timeout_ms - int(std::chrono::duration_cast<std::chrono::milliseconds>(
					    std::chrono::steady_clock::now() - t0)
					    .count());
	s = m.wait_flip(std::max(left, 1));
	if (!s)
		return s;
	m.front = back;
	shown_ns = m.flip_ns;
	return Status::ok();
}

Status DrmDisplay::list(std::vector<DisplayInfo> &out)
{
	out.clear();
	for (const std::string &path : cards()) {
		int fd;
		Status s = open_card(path, fd);
		if (!s) {
			DisplayInfo d;
			d.name = path;
			d.problem = s.message();
			out.push_back(d);
			continue;
		}
		std::vector<DrmConnectorDesc> conns;
		if (read_connectors(fd, conns, nullptr)) {
			for (const auto &c : conns) {
				DisplayInfo d;
				d.name = path.substr(path.rfind('/') + 1) + ":" + c.name;
				d.connected = c.connected;
				std::vector<DrmMode> ms = c.modes;
				std::stable_partition(ms.begin(), ms.end(), [](const DrmMode &x) { return x.preferred; });
				for (const auto &x : ms)
					d.modes.push_back(std::to_string(x.width) + "x" + std::to_string(x.height) + "@" +
							  std::to_string(x.refresh_hz));
				if (!c.connected)
					d.problem = "no display connected";
				out.push_back(d);
			}
		}
		::close(fd);
	}
	return Status::ok();
}

} // namespace fringe
