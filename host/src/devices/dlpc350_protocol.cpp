#include "devices/dlpc350_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fringe::dlpc350 {

namespace {

void put_u32(std::vector<uint8_t> &v, uint32_t x)
{
	for (int i = 0; i < 4; i++)
		v.push_back(static_cast<uint8_t>(x >> (8 * i)));
}

uint32_t get_u32(const uint8_t *p)
{
	return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

std::string hex(uint8_t v)
{
	static const char d[] = "0123456789ABCDEF";
	return std::string("0x") + d[v >> 4] + d[v & 15];
}

} // namespace

Status encode(bool read, bool reply, uint8_t seq, const Command &c, const uint8_t *data, size_t n,
	      std::vector<Packet> &out)
{
	out.clear();
	const size_t len = 2 + n; // the length field counts the command bytes and the data
	if (kHeaderSize + len > kMaxMessage)
		return {Error::Usage, std::string("dlpc350: ") + c.name + ": message of " + std::to_string(len) +
					      " bytes exceeds " + std::to_string(kMaxMessage - kHeaderSize)};
	std::vector<uint8_t> msg;
	msg.reserve(kHeaderSize + len);
	msg.push_back(static_cast<uint8_t>((read ? kFlagRead : 0) | (reply ? kFlagReply : 0)));
	msg.push_back(seq);
	msg.push_back(static_cast<uint8_t>(len & 0xFF));
	msg.push_back(static_cast<uint8_t>(len >> 8));
	msg.push_back(c.cmd3);
	msg.push_back(c.cmd2);
	if (n)
		msg.insert(msg.end(), data, data + n);
	// First packet: header + up to 60 bytes; continuation packets: 64 raw bytes.
	for (size_t off = 0; off < msg.size(); off += kPacketSize) {
		Packet p{};
		size_t k = std::min(kPacketSize, msg.size() - off);
		std::memcpy(p.data(), msg.data() + off, k);
		out.push_back(p);
	}
	return Status::ok();
}

void ReplyParser::reset(uint8_t expect_seq, bool read)
{
	seq_ = expect_seq;
	read_ = read;
	started_ = done_ = false;
	stale_ = 0;
	flags_ = 0;
	want_ = 0;
	data_.clear();
}

Status ReplyParser::feed(const uint8_t *p, size_t n)
{
	if (done_)
		return {Error::Internal, "dlpc350: reply fed after it was complete"};
	if (n == 0)
		return Status::ok(); // zero-length packet (f_hid sends one after every report)
	if (!started_) {
		if (n < kHeaderSize)
			return {Error::Device, "dlpc350: short reply (" + std::to_string(n) + " bytes)"};
		if (p[1] != seq_) {
			stale_++;
			return Status::ok();
		}
		flags_ = p[0];
		if (flags_ & kFlagNack)
			return {Error::Device, "dlpc350: the projector refused the command (NACK)"};
		if (read_ && !(flags_ & kFlagRead))
			return {Error::Device, "dlpc350: reply to a read is not flagged as a read (" + hex(flags_) + ")"};
		want_ = size_t(p[2]) | size_t(p[3]) << 8;
		if (read_ && want_ == 0)
			return {Error::Device, "dlpc350: empty reply to a read"};
		if (kHeaderSize + want_ > kMaxMessage)
			return {Error::Device, "dlpc350: reply length " + std::to_string(want_) + " is out of range"};
		started_ = true;
		size_t k = std::min(want_, n - kHeaderSize);
		data_.assign(p + kHeaderSize, p + kHeaderSize + k);
		// A single report must carry what fits in it.
		if (k < want_ && n < kPacketSize)
			return {Error::Device, "dlpc350: short reply (" + std::to_string(n) + " bytes for " +
						       std::to_string(want_) + " data bytes)"};
	} else {
		size_t k = std::min(want_ - data_.size(), n);
		data_.insert(data_.end(), p, p + k);
		if (data_.size() < want_ && n < kPacketSize)
			return {Error::Device, "dlpc350: short continuation packet"};
	}
	done_ = data_.size() >= want_;
	return Status::ok();
}

uint8_t delay_code(int delay_ns)
{
	// code = 0xBB + delay / 107.2 ns, valid 0x00 (-20.05 us) .. 0xD5 (+2.787 us).
	long c = std::lround(0xBB + delay_ns / 107.2);
	return static_cast<uint8_t>(std::clamp<long>(c, 0x00, 0xD5));
}

std::vector<uint8_t> input_source(InputSource s, uint8_t width_code)
{
	return {static_cast<uint8_t>((static_cast<uint8_t>(s) & 7) | (width_code & 7) << 3)};
}

Status exposure_period(uint32_t exposure_us, uint32_t period_us, std::vector<uint8_t> &out)
{
	out.clear();
	if (period_us == 0 || exposure_us == 0)
		return {Error::Usage, "dlpc350: exposure and frame period must be positive"};
	if (exposure_us != period_us && (exposure_us > period_us || period_us - exposure_us < 230))
		return {Error::Usage, "dlpc350: exposure " + std::to_string(exposure_us) + " us must equal the frame period " +
					      std::to_string(period_us) + " us or be at least 230 us shorter"};
	put_u32(out, exposure_us);
	put_u32(out, period_us);
	return Status::ok();
}

std::vector<uint8_t> lut_config(unsigned entries, bool repeat, unsigned per_trig_out2, unsigned image_entries)
{
	auto m1 = [](unsigned v) { return static_cast<uint8_t>(v ? v - 1 : 0); };
	return {m1(entries), static_cast<uint8_t>(repeat ? 1 : 0), m1(per_trig_out2), m1(image_entries)};
}

Status lut_entry(const LutEntry &e, uint8_t out[3])
{
	if (e.pattern > 25 || e.bit_depth < 1 || e.bit_depth > 8 || e.leds > 7)
		return {Error::Usage, "dlpc350: pattern LUT entry out of range (pattern " + std::to_string(e.pattern) +
					      ", depth " + std::to_string(e.bit_depth) + ", LEDs " +
					      std::to_string(e.leds) + ")"};
	uint32_t v = uint32_t(static_cast<uint8_t>(e.trigger) & 3) | uint32_t(e.pattern & 0x3F) << 2 |
		     uint32_t(e.bit_depth & 0xF) << 8 | uint32_t(e.leds & 7) << 12 | uint32_t(e.invert) << 16 |
		     uint32_t(e.insert_black) << 17 | uint32_t(e.buffer_swap) << 18 | uint32_t(e.trig_out_prev) << 19;
	out[0] = static_cast<uint8_t>(v);
	out[1] = static_cast<uint8_t>(v >> 8);
	out[2] = static_cast<uint8_t>(v >> 16);
	return Status::ok();
}

std::vector<uint8_t> trig_out1(bool active_low, uint8_t rise, uint8_t fall)
{
	return {static_cast<uint8_t>(active_low ? 1 : 0), rise, fall};
}

std::vector<uint8_t> trig_out2(bool active_low, uint8_t rise)
{
	return {static_cast<uint8_t>(active_low ? 1 : 0), rise};
}

std::vector<uint8_t> led_enable(bool r, bool g, bool b, bool sequencer)
{
	return {static_cast<uint8_t>((r ? 1 : 0) | (g ? 2 : 0) | (b ? 4 : 0) | (sequencer ? 8 : 0))};
}

std::vector<uint8_t> led_current(uint8_t r, uint8_t g, uint8_t b)
{
	return {r, g, b};
}

std::string VersionInfo::app_text() const
{
	return std::to_string(app >> 24) + "." + std::to_string((app >> 16) & 0xFF) + "." +
	       std::to_string(app & 0xFFFF);
}

Status parse_version(const std::vector<uint8_t> &d, VersionInfo &out)
{
	if (d.size() < 16)
		return {Error::Device, "dlpc350: version reply has " + std::to_string(d.size()) + " bytes, expected 16"};
	out.app = get_u32(&d[0]);
	out.api = get_u32(&d[4]);
	out.sw_config = get_u32(&d[8]);
	out.seq_config = get_u32(&d[12]);
	return Status::ok();
}

std::string validate_text(uint8_t v)
{
	std::string s;
	auto add = [&](const char *t) { s += (s.empty() ? "" : ", ") + std::string(t); };
	if (v & 0x80)
		add("busy");
	if (v & 0x01)
		add("exposure or frame period invalid");
	if (v & 0x02)
		add("pattern numbers invalid");
	if (v & 0x04)
		add("TRIG_OUT_1 warning");
	if (v & 0x08)
		add("post-vector warning");
	if (v & 0x10)
		add("frame period - exposure < 230 us");
	return s.empty() ? "ok" : s;
}

std::string hw_status_text(uint8_t v)
{
	std::string s;
	auto add = [&](const char *t) { s += (s.empty() ? "" : ", ") + std::string(t); };
	if (!(v & kHwInitOk))
		add("not initialised");
	if (v & 0x02)
		add("incompatible controller or DMD");
	if (v & 0x04)
		add("DMD reset controller error");
	if (v & 0x08)
		add("forced swap error");
	if (v & 0x40)
		add("sequencer abort");
	if (v & 0x80)
		add("sequencer error");
	return s.empty() ? "ok" : s;
}

} // namespace fringe::dlpc350
