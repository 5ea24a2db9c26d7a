// DLPC350 (DLP LightCrafter 4500) USB HID command protocol: packet encoder
// and reply decoder, no I/O. See docs/hardware.md §1.
//
// Packet (64 bytes on the interrupt endpoints, zero padded):
//   [0] flags  bit7 = read, bit6 = reply wanted, bit5 = NACK (set by the device),
//              bits 2:0 = destination (0 = projector control)
//   [1] sequence (echoed in the reply)
//   [2..3] length, LSB first: bytes after byte 3 (2 command bytes + data)
//   [4] CMD3 (low byte of the 16-bit command), [5] CMD2, [6..] data, LSB-first per field
// A message longer than one packet continues in header-less 64-byte packets.
// A reply is [flags][seq][len LSB][len MSB][data...] with no command bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace fringe::dlpc350 {

constexpr size_t kPacketSize = 64;
constexpr size_t kHeaderSize = 4;
constexpr size_t kMaxMessage = 512;  // HID_MESSAGE_MAX_SIZE in TI's SDK (header + command + data)
constexpr uint8_t kFlagRead = 0x80;
constexpr uint8_t kFlagReply = 0x40;
constexpr uint8_t kFlagNack = 0x20;
constexpr uint8_t kDestMask = 0x07;

using Packet = std::array<uint8_t, kPacketSize>;

struct Command {
	uint8_t cmd2, cmd3;
	const char *name;
};

// The command set a single-frame scanner needs (USB CMD2:CMD3).
namespace cmd {
constexpr Command InputSource{0x1A, 0x00, "input source"};
constexpr Command PixelFormat{0x1A, 0x02, "pixel format"};
constexpr Command LedEnable{0x1A, 0x07, "LED enable"};
constexpr Command HwStatus{0x1A, 0x0A, "hardware status"};
constexpr Command SysStatus{0x1A, 0x0B, "system status"};
constexpr Command MainStatus{0x1A, 0x0C, "main status"};
constexpr Command Validate{0x1A, 0x1A, "validate"};
constexpr Command DisplayMode{0x1A, 0x1B, "display mode"};
constexpr Command TrigOut1{0x1A, 0x1D, "trigger out 1"};
constexpr Command TrigOut2{0x1A, 0x1E, "trigger out 2"};
constexpr Command PatternSource{0x1A, 0x22, "pattern source"};
constexpr Command TriggerMode{0x1A, 0x23, "pattern trigger mode"};
constexpr Command StartStop{0x1A, 0x24, "pattern start/stop"};
constexpr Command ExposurePeriod{0x1A, 0x29, "exposure/frame period"};
constexpr Command LutConfig{0x1A, 0x31, "LUT config"};
constexpr Command MboxOffset{0x1A, 0x32, "mailbox offset"};
constexpr Command MboxOpen{0x1A, 0x33, "mailbox open"};
constexpr Command MboxData{0x1A, 0x34, "mailbox data"};
constexpr Command TrigIn1Delay{0x1A, 0x35, "trigger in 1 delay"};
constexpr Command Power{0x02, 0x00, "power/standby"};
constexpr Command Version{0x02, 0x05, "version"};
constexpr Command LedCurrent{0x0B, 0x01, "LED current"};
} // namespace cmd

// Encodes one message into 1..N packets (more than one when the command and
// data exceed 60 bytes). Error::Usage if the message exceeds kMaxMessage.
Status encode(bool read, bool reply, uint8_t seq, const Command &c, const uint8_t *data, size_t n,
	      std::vector<Packet> &out);
inline Status encode(bool read, bool reply, uint8_t seq, const Command &c, const std::vector<uint8_t> &data,
		     std::vector<Packet> &out)
{
	return encode(read, reply, seq, c, data.data(), data.size(), out);
}

// Assembles a reply from one or more IN packets and checks it.
class ReplyParser {
public:
	// expect_seq: the sequence byte of the request; read: whether it was a read.
	void reset(uint8_t expect_seq, bool read);
	// Feeds one IN report of n bytes (n = 0 is ignored: zero-length packets).
	// Returns Error::None with done() false while more packets are expected;
	// Error::Device for a NACK, a bad length or a short packet. A packet whose
	// sequence byte differs is a stale reply: it returns ok, done() stays
	// false and stale() counts it, so the caller reads again.
	Status feed(const uint8_t *p, size_t n);
	bool done() const { return done_; }
	unsigned stale() const { return stale_; }
	const std::vector<uint8_t> &data() const { return data_; }
	uint8_t flags() const { return flags_; }

private:
	uint8_t seq_ = 0;
	bool read_ = false, started_ = false, done_ = false;
	unsigned stale_ = 0;
	uint8_t flags_ = 0;
	size_t want_ = 0;
	std::vector<uint8_t> data_;
};

// ---- payloads ----------------------------------------------------------

enum class DisplayMode : uint8_t { Video = 0, Pattern = 1 };
enum class InputSource : uint8_t { Parallel = 0, TestPattern = 1, Flash = 2, FpdLink = 3 };
enum class PatternSource : uint8_t { Video = 0, Flash = 3 };
enum class TriggerMode : uint8_t { Vsync = 0, InternalExternal = 1, Alternate = 2, VarExposure = 3, VarExposureVsync = 4 };
enum class Sequence : uint8_t { Stop = 0, Pause = 1, Start = 2 };
enum class Mailbox : uint8_t { Close = 0, ImageLut = 1, PatternLut = 2, VarExposureLut = 3 };

// Trigger delay codes: 107.2 ns steps, 0x00 = -20.05 us, 0xBB = 0, 0xD5 = +2.787 us.
constexpr uint8_t kDelayZero = 0xBB;
// Nearest delay code for a delay in ns, clamped to 0x00..0xD5.
uint8_t delay_code(int delay_ns);

// Input source: bits 2:0 source, bits 5:3 port width code (0 = 30, 1 = 24, 2 = 20, 3 = 16, 4 = 10, 5 = 8 bit).
std::vector<uint8_t> input_source(InputSource s, uint8_t width_code = 1);
// Exposure and frame period in us, u32 LE each. Error::Usage unless
// exposure == period or exposure <= period - 230 us.
Status exposure_period(uint32_t exposure_us, uint32_t period_us, std::vector<uint8_t> &out);
// LUT config: [entries - 1][repeat][patterns per TRIG_OUT_2 - 1][image LUT entries - 1].
std::vector<uint8_t> lut_config(unsigned entries, bool repeat, unsigned per_trig_out2, unsigned image_entries);

enum class LutTrigger : uint8_t { Internal = 0, ExternalPos = 1, ExternalNeg = 2, None = 3 };
struct LutEntry {
	LutTrigger trigger = LutTrigger::ExternalPos;
	uint8_t pattern = 0;    // bit-plane group, 0..24 (25 = white fill for 1-bit)
	uint8_t bit_depth = 8;  // 1..8
	uint8_t leds = 7;       // bit0 R, bit1 G, bit2 B
	bool invert = false;
	bool insert_black = false;
	bool buffer_swap = false;
	bool trig_out_prev = false;
};
// 24-bit entry as 3 bytes LSB-first. Error::Usage for out-of-range fields.
Status lut_entry(const LutEntry &e, uint8_t out[3]);
// TRIG_OUT_1: [invert][rising delay][falling delay]; TRIG_OUT_2: [invert][rising delay].
std::vector<uint8_t> trig_out1(bool active_low, uint8_t rise, uint8_t fall);
std::vector<uint8_t> trig_out2(bool active_low, uint8_t rise);
// LED enable: bit0 R, bit1 G, bit2 B, bit3 sequencer-controlled.
std::vector<uint8_t> led_enable(bool r, bool g, bool b, bool sequencer);
// LED current 0..255 per channel (sent as written; see LightCrafter docs on PWM invert).
std::vector<uint8_t> led_current(uint8_t r, uint8_t g, uint8_t b);

// ---- reply decoders ----------------------------------------------------

struct VersionInfo {
	uint32_t app = 0, api = 0, sw_config = 0, seq_config = 0;
	std::string app_text() const;  // "major.minor.patch" from bits 31:24 / 23:16 / 15:0
};
Status parse_version(const std::vector<uint8_t> &d, VersionInfo &out);

// Validate read-back: bit7 busy; bit0 exposure/period invalid; bit1 pattern
// numbers invalid; bit2 TRIG_OUT_1 warning; bit3 post-vector warning; bit4
// period - exposure < 230 us.
constexpr uint8_t kValidateBusy = 0x80;
constexpr uint8_t kValidateErrors = 0x03 | 0x10; // bits that make the sequence unusable
std::string validate_text(uint8_t v);

// Hardware status: bit0 init OK; errors in bits 1, 2, 3, 6, 7.
constexpr uint8_t kHwInitOk = 0x01;
constexpr uint8_t kHwErrors = 0x02 | 0x04 | 0x08 | 0x40 | 0x80;
std::string hw_status_text(uint8_t v);

} // namespace fringe::dlpc350
