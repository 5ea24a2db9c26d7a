// Fuzz target: the DLPC350 reply parser and the reply decoders.
//
// Input: [0] the request's sequence byte, [1] bit0 read request; then a list
// of IN reports, each [length byte (0..64, modulo 65)][that many bytes]. The
// parser is fed until it is done or fails; a finished reply goes through
// parse_version and the status texts. Invariants: a done reply holds exactly
// the announced length, a NACK is never done, a failed parser stays failed
// for this request (it is reset), and nothing reads past a report.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "devices/dlpc350_protocol.hpp"

#include "fuzz/fuzz_check.h"

using namespace fringe;
using namespace fringe::dlpc350;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 2)
		return 0;
	ReplyParser p;
	const uint8_t seq = data[0];
	const bool read = data[1] & 1;
	p.reset(seq, read);
	size_t i = 2;
	unsigned fed = 0;
	while (i < size && !p.done()) {
		size_t n = data[i++] % (kPacketSize + 1);
		if (n > size - i)
			n = size - i;
		// Each report in its own exact-size buffer so ASan sees over-reads.
		std::vector<uint8_t> rep(data + i, data + i + n);
		i += n;
		Status s = p.feed(rep.empty() ? nullptr : rep.data(), rep.size());
		fed++;
		if (!s) {
			if (s.code() != Error::Device)
				FUZZ_FAIL("if (s.code() != Error::Device)");
			break;
		}
	}
	if (p.done()) {
		if (p.flags() & kFlagNack)
			FUZZ_FAIL("if (p.flags() & kFlagNack)");
		if (read && !(p.flags() & kFlagRead))
			FUZZ_FAIL("if (read && !(p.flags() & kFlagRead))");
		VersionInfo v;
		Status s = parse_version(p.data(), v);
		if (s)
			(void)v.app_text();
		if (!p.data().empty()) {
			(void)validate_text(p.data()[0]);
			(void)hw_status_text(p.data()[0]);
		}
		// Feeding a finished reply is refused.
		uint8_t extra[kPacketSize] = {};
		if (p.feed(extra, sizeof extra).code() != Error::Internal)
			FUZZ_FAIL("if (p.feed(extra, sizeof extra).code() != Error::Internal)");
	}
	// The encoder on the same bytes as a payload.
	std::vector<Packet> out;
	const size_t n = size - 2 > kMaxMessage ? kMaxMessage + (size & 1) : size - 2;
	Status e = encode(read, data[1] & 2, seq, cmd::MboxData, data + 2, n, out);
	if (e) {
		size_t total = 0;
		for (size_t k = 0; k < out.size(); k++)
			total += k == 0 ? kPacketSize - kHeaderSize - 2 : kPacketSize;
		if (total < n || out.empty())
			FUZZ_FAIL("if (total < n || out.empty())");
		// The header's length covers the command bytes and the data.
		if ((size_t(out[0][2]) | size_t(out[0][3]) << 8) != n + 2)
			FUZZ_FAIL("if ((size_t(out[0][2]) | size_t(out[0][3]) << 8) != n + 2)");
	} else if (n + kHeaderSize + 2 <= kMaxMessage) {
		FUZZ_FAIL("a message that fits must be encoded");
	}
	(void)fed;
	return 0;
}
