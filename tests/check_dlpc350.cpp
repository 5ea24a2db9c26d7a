// DLPC350 protocol: packets byte for byte against docs/hardware.md §1.2, reply
// parsing, and the ProjectorControl logic against an emulated controller.
#include <check.h>

#include <chrono>
#include <cstring>
#include <deque>
#include <map>
#include <thread>

#include "devices/dlpc350_protocol.hpp"
#include "devices/dlpc350_usb.hpp"

using namespace fringe;
using namespace fringe::dlpc350;

namespace {

// The packet must be exactly `bytes` followed by zeros up to 64.
void expect_packet(const Packet &p, std::initializer_list<uint8_t> bytes)
{
	size_t i = 0;
	for (uint8_t b : bytes) {
		ck_assert_msg(p[i] == b, "byte %zu is %02X, expected %02X", i, p[i], b);
		i++;
	}
	for (; i < kPacketSize; i++)
		ck_assert_msg(p[i] == 0, "padding byte %zu is %02X", i, p[i]);
}

} // namespace

START_TEST(worked_examples)
{
	std::vector<Packet> pk;
	ck_assert(encode(true, true, 1, cmd::HwStatus, nullptr, 0, pk));
	ck_assert_uint_eq(pk.size(), 1);
	expect_packet(pk[0], {0xC0, 0x01, 0x02, 0x00, 0x0A, 0x1A});

	ck_assert(encode(false, true, 2, cmd::DisplayMode, {1}, pk));
	expect_packet(pk[0], {0x40, 0x02, 0x03, 0x00, 0x1B, 0x1A, 0x01});

	std::vector<uint8_t> d;
	ck_assert(exposure_period(16667, 16667, d));
	ck_assert(encode(false, true, 3, cmd::ExposurePeriod, d, pk));
	expect_packet(pk[0], {0x40, 0x03, 0x0A, 0x00, 0x29, 0x1A, 0x1B, 0x41, 0x00, 0x00, 0x1B, 0x41, 0x00, 0x00});

	ck_assert(encode(false, true, 4, cmd::TrigOut1, trig_out1(false, kDelayZero, kDelayZero), pk));
	expect_packet(pk[0], {0x40, 0x04, 0x05, 0x00, 0x1D, 0x1A, 0x00, 0xBB, 0xBB});

	ck_assert(encode(false, true, 5, cmd::StartStop, {static_cast<uint8_t>(Sequence::Start)}, pk));
	expect_packet(pk[0], {0x40, 0x05, 0x03, 0x00, 0x24, 0x1A, 0x02});

	// A write without reply has flags 0x00.
	ck_assert(encode(false, false, 9, cmd::Power, {1}, pk));
	expect_packet(pk[0], {0x00, 0x09, 0x03, 0x00, 0x00, 0x02, 0x01});
}
END_TEST

START_TEST(multi_packet_split)
{
	std::vector<uint8_t> d(100);
	for (size_t i = 0; i < d.size(); i++)
		d[i] = static_cast<uint8_t>(i + 1);
	std::vector<Packet> pk;
	ck_assert(encode(false, true, 7, cmd::MboxData, d, pk));
	ck_assert_uint_eq(pk.size(), 2);
	// length = 2 command bytes + 100 = 102 = 0x66
	ck_assert_uint_eq(pk[0][2], 0x66);
	ck_assert_uint_eq(pk[0][3], 0x00);
	ck_assert_uint_eq(pk[0][4], 0x34);
	ck_assert_uint_eq(pk[0][5], 0x1A);
	for (int i = 0; i < 58; i++)
		ck_assert_uint_eq(pk[0][6 + i], i + 1);
	// Continuation: raw payload only, no header.
	for (int i = 0; i < 42; i++)
		ck_assert_uint_eq(pk[1][i], 59 + i);
	for (int i = 42; i < 64; i++)
		ck_assert_uint_eq(pk[1][i], 0);

	// Exactly 58 data bytes fit one packet; 59 need two.
	d.resize(58);
	ck_assert(encode(false, true, 1, cmd::MboxData, d, pk));
	ck_assert_uint_eq(pk.size(), 1);
	d.resize(59);
	ck_assert(encode(false, true, 1, cmd::MboxData, d, pk));
	ck_assert_uint_eq(pk.size(), 2);
	// Too long for the 512-byte message buffer.
	d.resize(507);
	Status s = encode(false, true, 1, cmd::MboxData, d, pk);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Usage));
	d.resize(506);
	ck_assert(encode(false, true, 1, cmd::MboxData, d, pk));
	ck_assert_uint_eq(pk.size(), 8);
}
END_TEST

START_TEST(reply_parsing)
{
	ReplyParser rp;
	const uint8_t ok[64] = {0xC0, 0x01, 0x01, 0x00, 0x55};
	rp.reset(1, true);
	ck_assert(rp.feed(ok, 0)); // zero-length packet is skipped
	ck_assert(!rp.done());
	ck_assert(rp.feed(ok, 64));
	ck_assert(rp.done());
	ck_assert_uint_eq(rp.data().size(), 1);
	ck_assert_uint_eq(rp.data()[0], 0x55);

	// NACK
	const uint8_t nack[64] = {0xE0, 0x02, 0x01, 0x00, 0x00};
	rp.reset(2, true);
	Status s = rp.feed(nack, 64);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(s.message().find("NACK") != std::string::npos);

	// Short report
	rp.reset(1, true);
	s = rp.feed(ok, 3);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	// A 5-byte report announcing 8 data bytes is short.
	const uint8_t trunc[64] = {0xC0, 0x01, 0x08, 0x00, 0x01};
	rp.reset(1, true);
	s = rp.feed(trunc, 5);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));

	// Wrong sequence: stale, ignored, then the right one completes.
	rp.reset(2, true);
	ck_assert(rp.feed(ok, 64));
	ck_assert(!rp.done());
	ck_assert_uint_eq(rp.stale(), 1);
	const uint8_t ok2[64] = {0xC0, 0x02, 0x01, 0x00, 0x77};
	ck_assert(rp.feed(ok2, 64));
	ck_assert(rp.done());
	ck_assert_uint_eq(rp.data()[0], 0x77);

	// A read reply with no data is an error; a write ACK with none is fine.
	const uint8_t empty[64] = {0xC0, 0x03, 0x00, 0x00};
	rp.reset(3, true);
	ck_assert(!rp.feed(empty, 64));
	const uint8_t ack[64] = {0x40, 0x03, 0x00, 0x00};
	rp.reset(3, false);
	ck_assert(rp.feed(ack, 64));
	ck_assert(rp.done());
	// A reply to a read without the read flag.
	rp.reset(3, true);
	const uint8_t noread[64] = {0x40, 0x03, 0x01, 0x00, 0x01};
	ck_assert(!rp.feed(noread, 64));

	// Multi-packet reply: 70 data bytes = 60 in the first report, 10 after.
	uint8_t a[64] = {0xC0, 0x04, 70, 0x00};
	for (int i = 0; i < 60; i++)
		a[4 + i] = static_cast<uint8_t>(i);
	uint8_t b[64] = {};
	for (int i = 0; i < 10; i++)
		b[i] = static_cast<uint8_t>(60 + i);
	rp.reset(4, true);
	ck_assert(rp.feed(a, 64));
	ck_assert(!rp.done());
	ck_assert(rp.feed(b, 0));
	ck_assert(rp.feed(b, 64));
	ck_assert(rp.done());
	ck_assert_uint_eq(rp.data().size(), 70);
	for (int i = 0; i < 70; i++)
		ck_assert_uint_eq(rp.data()[i], i);
}
END_TEST

START_TEST(payloads)
{
	// docs/hardware.md §1.3: `01 71 06` = external trigger, pattern 0, 1-bit, white, insert black, buffer swap.
	LutEntry e;
	e.trigger = LutTrigger::ExternalPos;
	e.pattern = 0;
	e.bit_depth = 1;
	e.leds = 7;
	e.insert_black = true;
	e.buffer_swap = true;
	uint8_t b[3];
	ck_assert(lut_entry(e, b));
	ck_assert_uint_eq(b[0], 0x01);
	ck_assert_uint_eq(b[1], 0x71);
	ck_assert_uint_eq(b[2], 0x06);
	e.pattern = 26;
	ck_assert(!lut_entry(e, b));
	e.pattern = 2;
	e.bit_depth = 9;
	ck_assert(!lut_entry(e, b));
	// pattern 2, 8-bit, blue, no trigger, invert, trig-out-prev
	e = LutEntry{};
	e.trigger = LutTrigger::None;
	e.pattern = 2;
	e.bit_depth = 8;
	e.leds = 4;
	e.invert = true;
	e.trig_out_prev = true;
	ck_assert(lut_entry(e, b));
	ck_assert_uint_eq(b[0], 0x0B);
	ck_assert_uint_eq(b[1], 0x48);
	ck_assert_uint_eq(b[2], 0x09);

	ck_assert_uint_eq(delay_code(0), 0xBB);
	ck_assert_uint_eq(delay_code(-20050), 0x00);
	ck_assert_uint_eq(delay_code(2787), 0xD5);
	ck_assert_uint_eq(delay_code(-100000), 0x00);
	ck_assert_uint_eq(delay_code(100000), 0xD5);
	ck_assert_uint_eq(delay_code(1072), 0xBB + 10);

	std::vector<uint8_t> d;
	// TI E2E 466576: `E6 10 27 00 00 10 27 00 00` (10000 us both).
	ck_assert(exposure_period(10000, 10000, d));
	const uint8_t ti[] = {0x10, 0x27, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00};
	ck_assert(d.size() == 8 && std::memcmp(d.data(), ti, 8) == 0);
	ck_assert(!exposure_period(16600, 16667, d)); // 67 us short of the period: invalid
	ck_assert(exposure_period(16437, 16667, d));  // exactly 230 us shorter: valid
	ck_assert(!exposure_period(17000, 16667, d));
	ck_assert(!exposure_period(0, 16667, d));

	auto lc = lut_config(3, true, 3, 1);
	ck_assert(lc == std::vector<uint8_t>({2, 1, 2, 0}));
	ck_assert(input_source(InputSource::Parallel, 1) == std::vector<uint8_t>({0x08}));
	ck_assert(input_source(InputSource::Flash, 0) == std::vector<uint8_t>({0x02}));
	ck_assert(led_enable(true, false, true, true) == std::vector<uint8_t>({0x0D}));
	ck_assert(trig_out2(true, 0xC0) == std::vector<uint8_t>({0x01, 0xC0}));

	VersionInfo v;
	std::vector<uint8_t> r = {0x02, 0x00, 0x04, 0x03, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0};
	ck_assert(parse_version(r, v));
	const std::string app = v.app_text(); // Check evaluates its arguments twice: keep the string alive
	ck_assert_str_eq(app.c_str(), "3.4.2");
	ck_assert_uint_eq(v.seq_config, 3);
	r.resize(15);
	ck_assert(!parse_version(r, v));
	ck_assert(validate_text(0) == "ok");
	ck_assert(validate_text(0x11).find("230") != std::string::npos);
	ck_assert(hw_status_text(1) == "ok");
}
END_TEST

// ---- an emulated DLPC350 behind the HidTransport seam -----------------------

namespace {

struct Emu {
	std::map<uint16_t, std::vector<uint8_t>> reg;
	std::vector<std::pair<uint16_t, std::vector<uint8_t>>> writes; // command log
	std::deque<Packet> in;        // reports waiting to be read
	std::vector<uint8_t> partial; // multi-packet message being received
	size_t partial_want = 0;
	int validate_busy_reads = 2;
	uint8_t validate_result = 0;
	bool ignore_first_start = false;
	bool send_zlp = true;        // f_hid's zero-length packet after every report
	int stale_before = 0;        // send this many replies with the previous seq first
	int vanish_after = -1;       // writes before the device disappears (-1 = never)
	bool mute = false;           // stops answering
	int writes_seen = 0;
	uint8_t last_seq = 0;

	static uint16_t key(uint8_t cmd2, uint8_t cmd3) { return uint16_t(cmd2 << 8 | cmd3); }

	Emu()
	{
		reg[key(0x1A, 0x0A)] = {0x01};
		reg[key(0x1A, 0x0B)] = {0x01};
		reg[key(0x1A, 0x0C)] = {0x00};
		reg[key(0x1A, 0x1B)] = {0x00};
		reg[key(0x02, 0x00)] = {0x00};
		reg[key(0x02, 0x05)] = {0x02, 0x00, 0x04, 0x03, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0};
		for (uint8_t c3 : {0x00, 0x07, 0x1D, 0x1E, 0x22, 0x23, 0x24, 0x29, 0x31, 0x32, 0x33, 0x34, 0x1A})
			reg.emplace(key(0x1A, c3), std::vector<uint8_t>{0});
		reg[key(0x0B, 0x01)] = {0, 0, 0};
	}

	void reply(uint8_t flags, uint8_t seq, const std::vector<uint8_t> &d)
	{
		std::vector<uint8_t> m = {flags, seq, uint8_t(d.size()), uint8_t(d.size() >> 8)};
		m.insert(m.end(), d.begin(), d.end());
		for (size_t off = 0; off < m.size(); off += 64) {
			Packet p{};
			std::memcpy(p.data(), m.data() + off, std::min<size_t>(64, m.size() - off));
			in.push_back(p);
		}
	}

	void message(const std::vector<uint8_t> &m)
	{
		uint8_t flags = m[0], seq = m[1];
		uint16_t k = key(m[5], m[4]);
		std::vector<uint8_t> data(m.begin() + 6, m.end());
		bool rd = flags & kFlagRead;
		for (int i = 0; i < stale_before; i++)
			reply(flags & 0xC0, last_seq, {0});
		stale_before = 0;
		last_seq = seq;
		auto it = reg.find(k);
		if (it == reg.end()) {
			reply(static_cast<uint8_t>((flags & 0xC0) | kFlagNack), seq, {});
			return;
		}
		if (rd) {
			std::vector<uint8_t> v = it->second;
			if (k == key(0x1A, 0x1A))
				v = {static_cast<uint8_t>(validate_busy_reads-- > 0 ? 0x80 : validate_result)};
			reply(flags & 0xC0, seq, v);
		} else {
			writes.emplace_back(k, data);
			it->second = data;
			if (k == key(0x1A, 0x24)) {
				bool run = data[0] == 2 && !ignore_first_start;
				if (data[0] == 2)
					ignore_first_start = false;
				reg[key(0x1A, 0x0C)] = {static_cast<uint8_t>(run ? 0x02 : 0x00)};
			}
			if (k == key(0x1A, 0x1A) && validate_busy_reads < 2)
				validate_busy_reads = 2;
			if (flags & kFlagReply)
				reply(flags & 0xC0, seq, {});
		}
	}

	Status write(const Packet &p)
	{
		if (vanish_after >= 0 && writes_seen >= vanish_after)
			return {Error::Device, "the projector vanished from USB"};
		writes_seen++;
		if (partial_want == 0) {
			size_t len = size_t(p[2]) | size_t(p[3]) << 8;
			partial.assign(p.begin(), p.begin() + std::min<size_t>(64, 4 + len));
			partial_want = 4 + len;
		} else {
			size_t k = std::min<size_t>(64, partial_want - partial.size());
			partial.insert(partial.end(), p.begin(), p.begin() + k);
		}
		if (partial.size() >= partial_want) {
			partial_want = 0;
			if (!mute)
				message(partial);
		}
		return Status::ok();
	}
};

class FakeTransport : public HidTransport {
public:
	explicit FakeTransport(Emu &e) : e_(e) {}
	Status write(const Packet &p, int) override { return e_.write(p); }
	Status read(Packet &p, size_t &n, int timeout_ms) override
	{
		if (e_.vanish_after >= 0 && e_.writes_seen >= e_.vanish_after)
			return {Error::Device, "the projector vanished from USB"};
		if (e_.in.empty()) {
			n = 0;
			if (zlp_) { // deliver the zero-length packet that followed the last report
				zlp_ = false;
				return Status::ok();
			}
			std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 300)));
			return {Error::Timeout, "read timed out"};
		}
		p = e_.in.front();
		e_.in.pop_front();
		n = 64;
		zlp_ = e_.send_zlp;
		return Status::ok();
	}
	std::string name() const override { return "emulated DLPC350"; }

private:
	Emu &e_;
	bool zlp_ = false;
};

Dlpc350Options fast()
{
	Dlpc350Options o;
	o.read_timeout_ms = 100;
	o.poll_timeout_ms = 200;
	o.poll_interval_ms = 1;
	return o;
}

Dlpc350::Opener opener(Emu &e)
{
	return [&e](std::unique_ptr<HidTransport> &out) {
		out = std::make_unique<FakeTransport>(e);
		return Status::ok();
	};
}

} // namespace

START_TEST(projector_info_and_configure)
{
	Emu e;
	Dlpc350 p(fast(), opener(e));
	ck_assert(p.open());
	ProjectorInfo info;
	Status s = p.info(info);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	ck_assert_str_eq(info.firmware.c_str(), "3.4.2");
	ck_assert_uint_eq(info.hw_status, 1);

	ProjectorSetup setup;
	setup.trigger_active_high = false;
	setup.trigger_delay_code = 0xC0;
	setup.led_current[0] = 10;
	setup.led_current[1] = 20;
	setup.led_current[2] = 30;
	e.writes.clear();
	s = p.configure(setup);
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	// The order of docs/hardware.md §1.4.
	std::vector<uint16_t> order;
	for (auto &w : e.writes)
		order.push_back(w.first);
	const std::vector<uint16_t> want = {0x1A24, 0x1A1B, 0x1A22, 0x1A31, 0x1A23, 0x1A29, 0x1A33, 0x1A32, 0x1A34,
					    0x1A33, 0x1A1D, 0x1A1E, 0x0B01, 0x1A07, 0x1A1A, 0x1A24};
	ck_assert_uint_eq(order.size(), want.size());
	for (size_t i = 0; i < want.size(); i++)
		ck_assert_msg(order[i] == want[i], "command %zu is %04X, expected %04X", i, order[i], want[i]);
	auto data = [&](size_t i) { return e.writes[i].second; };
	ck_assert(data(0) == std::vector<uint8_t>({0}));
	ck_assert(data(1) == std::vector<uint8_t>({1}));
	ck_assert(data(3) == std::vector<uint8_t>({2, 1, 2, 0}));
	// 16667 / 3 = 5555 us = 0x15B3 per pattern, exposure = period.
	ck_assert(data(5) == std::vector<uint8_t>({0xB3, 0x15, 0, 0, 0xB3, 0x15, 0, 0}));
	ck_assert(data(6) == std::vector<uint8_t>({2}));
	// G (pattern 0, ext trigger, buffer swap), R (1), B (2), 8-bit.
	ck_assert(data(8) == std::vector<uint8_t>({0x01, 0x28, 0x04, 0x07, 0x18, 0x00, 0x0B, 0x48, 0x00}));
	ck_assert(data(9) == std::vector<uint8_t>({0}));
	ck_assert(data(10) == std::vector<uint8_t>({1, 0xC0, 0xBB}));
	ck_assert(data(11) == std::vector<uint8_t>({1, 0xC0}));
	ck_assert(data(12) == std::vector<uint8_t>({10, 20, 30}));
	ck_assert(data(13) == std::vector<uint8_t>({0x0F}));
	ck_assert(data(15) == std::vector<uint8_t>({2}));
}
END_TEST

START_TEST(second_start_and_validate_errors)
{
	Emu e;
	e.ignore_first_start = true;
	Dlpc350 p(fast(), opener(e));
	ck_assert(p.open());
	Status s = p.configure(ProjectorSetup{});
	ck_assert_msg(s.is_ok(), "%s", s.message().c_str());
	int starts = 0;
	for (auto &w : e.writes)
		starts += w.first == 0x1A24 && w.second[0] == 2;
	ck_assert_int_eq(starts, 2);

	// Validation reports an invalid exposure: a Device error naming it.
	Emu e2;
	e2.validate_result = 0x01;
	Dlpc350 p2(fast(), opener(e2));
	ck_assert(p2.open());
	s = p2.configure(ProjectorSetup{});
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(s.message().find("exposure or frame period invalid") != std::string::npos);

	// Validation that stays busy times out within the poll timeout.
	Emu e3;
	e3.validate_busy_reads = 1000000;
	Dlpc350 p3(fast(), opener(e3));
	ck_assert(p3.open());
	auto t0 = std::chrono::steady_clock::now();
	uint8_t vv = 0;
	s = p3.validate(vv);
	auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Timeout));
	ck_assert_int_lt(ms, 1000);
	(void)e3;

	// A hardware status with an error bit refuses to configure.
	Emu e4;
	e4.reg[0x1A0A] = {0x05};
	Dlpc350 p4(fast(), opener(e4));
	ck_assert(p4.open());
	s = p4.configure(ProjectorSetup{});
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(s.message().find("DMD reset") != std::string::npos);
}
END_TEST

START_TEST(link_faults)
{
	// Stale replies and zero-length packets are skipped.
	Emu e;
	Dlpc350 p(fast(), opener(e));
	ck_assert(p.open());
	e.stale_before = 3;
	uint8_t v = 0;
	ck_assert(p.read_u8(cmd::HwStatus, v));
	ck_assert_uint_eq(v, 1);
	// Too many stale replies: a Device error.
	e.stale_before = 20;
	Status s = p.read_u8(cmd::HwStatus, v);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(!p.is_open());

	// Unknown command: NACK, and the link stays usable.
	Emu e2;
	Dlpc350 p2(fast(), opener(e2));
	ck_assert(p2.open());
	s = p2.write(Command{0x7F, 0x7F, "bogus"}, {1});
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(s.message().find("NACK") != std::string::npos);
	ck_assert(p2.is_open());
	ck_assert(p2.read_u8(cmd::MainStatus, v));

	// A device that stops answering: Timeout within the read timeout.
	Emu e3;
	Dlpc350 p3(fast(), opener(e3));
	ck_assert(p3.open());
	e3.mute = true;
	auto t0 = std::chrono::steady_clock::now();
	s = p3.read_u8(cmd::HwStatus, v);
	auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Timeout));
	ck_assert_int_ge(ms, 90);
	ck_assert_int_lt(ms, 500);

	// A device that vanishes mid-configure: Device error, then not open.
	Emu e4;
	Dlpc350 p4(fast(), opener(e4));
	ck_assert(p4.open());
	e4.vanish_after = e4.writes_seen + 5;
	s = p4.configure(ProjectorSetup{});
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));
	ck_assert(s.message().find("vanished") != std::string::npos);
	ck_assert(!p4.is_open());
	s = p4.standby(true);
	ck_assert_int_eq(static_cast<int>(s.code()), static_cast<int>(Error::Device));

	// Standby and wake poll the power register.
	Emu e5;
	Dlpc350 p5(fast(), opener(e5));
	ck_assert(p5.open());
	ck_assert(p5.standby(true));
	ck_assert(e5.reg[0x0200] == std::vector<uint8_t>({1}));
	ck_assert(p5.standby(false));

	// Without hardware the real transport reports not found (or no permission).
	Dlpc350 real;
	s = real.open();
	ck_assert(!s.is_ok());
	ck_assert(s.code() == Error::NotFound || s.code() == Error::Permission || s.code() == Error::Device);
}
END_TEST

int main(void)
{
	Suite *su = suite_create("dlpc350");
	TCase *tc = tcase_create("protocol");
	tcase_add_test(tc, worked_examples);
	tcase_add_test(tc, multi_packet_split);
	tcase_add_test(tc, reply_parsing);
	tcase_add_test(tc, payloads);
	suite_add_tcase(su, tc);
	tc = tcase_create("controller");
	tcase_add_test(tc, projector_info_and_configure);
	tcase_add_test(tc, second_start_and_validate_errors);
	tcase_add_test(tc, link_faults);
	suite_add_tcase(su, tc);
	SRunner *sr = srunner_create(su);
	srunner_run_all(sr, CK_NORMAL);
	int nf = srunner_ntests_failed(sr);
	srunner_free(sr);
	return nf ? 1 : 0;
}
