#include "io/plane_codec.hpp"

#include <climits>

#include <zlib.h>

namespace fringe {

namespace {

// zlib level 6 (its default): on calibration maps within 2 % of level 9's
// size at a third of its time.
constexpr int kLevel = 6;

// The prediction of pixel i (column x, row y) from the already known
// values before it: coding 1 (partner null) or 2 (io/plane_codec.hpp).
// Wrapping arithmetic throughout: encoder and decoder get the same number
// for any input, and a poor prediction only costs size.
uint32_t predict(const uint32_t *v, const uint32_t *partner, uint32_t w, uint32_t x, uint32_t y)
{
	const size_t i = size_t(y) * w + x;
	if (!partner) {
		uint32_t pred = x ? v[i - 1] : 0;
		if (y)
			pred = x ? pred + v[i - w] - v[i - w - 1] : v[i - w];
		return pred;
	}
	auto product = [&](size_t j) {
		return static_cast<uint64_t>(int64_t(static_cast<int32_t>(v[j])) * static_cast<int32_t>(partner[j]));
	};
	uint64_t pred = x ? product(i - 1) : 0;
	if (y)
		pred = x ? pred + product(i - w) - product(i - w - 1) : product(i - w);
	const int64_t p = static_cast<int64_t>(pred), m = static_cast<int32_t>(partner[i]);
	if (m == 0 || (m == -1 && p == INT64_MIN))
		return 0;
	int64_t q = p / m;
	const int64_t r = p % m;
	if (2 * (r < 0 ? -r : r) >= (m < 0 ? -m : m)) // to the nearest
		q += (r < 0) != (m < 0) ? -1 : 1;
	return static_cast<uint32_t>(static_cast<uint64_t>(q));
}

} // namespace

Status encode_plane(const uint32_t *v, uint32_t w, uint32_t h, std::string &out, const uint32_t *partner)
{
	const size_t n = size_t(w) * h;
	if (n == 0 || 4 * n > UINT_MAX)
		return {Error::Internal, "encode_plane: " + std::to_string(w) + "x" + std::to_string(h) + " values"};
	std::vector<uint8_t> planes(4 * n);
	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			const size_t i = size_t(y) * w + x;
			const int32_t r = static_cast<int32_t>(v[i] - predict(v, partner, w, x, y));
			const uint32_t z = (static_cast<uint32_t>(r) << 1) ^ static_cast<uint32_t>(r >> 31);
			planes[i] = uint8_t(z);
			planes[n + i] = uint8_t(z >> 8);
			planes[2 * n + i] = uint8_t(z >> 16);
			planes[3 * n + i] = uint8_t(z >> 24);
		}
	uLongf len = compressBound(static_cast<uLong>(planes.size()));
	const size_t at = out.size();
	out.resize(at + len);
	if (compress2(reinterpret_cast<Bytef *>(&out[at]), &len, planes.data(), static_cast<uLong>(planes.size()),
		      kLevel) != Z_OK)
		return {Error::Internal, "encode_plane: zlib failed"};
	out.resize(at + len);
	return Status::ok();
}

Status decode_plane(const uint8_t *data, size_t size, uint32_t w, uint32_t h, uint32_t *v, const uint32_t *partner)
{
	const size_t n = size_t(w) * h;
	if (n == 0 || 4 * n > UINT_MAX || size > UINT_MAX)
		return {Error::BadInput, "a map of " + std::to_string(w) + "x" + std::to_string(h) + " values in " +
						 std::to_string(size) + " bytes cannot be decoded"};
	std::vector<uint8_t> planes(4 * n);
	z_stream zs{};
	if (inflateInit(&zs) != Z_OK)
		return {Error::Internal, "decode_plane: zlib failed"};
	zs.next_in = const_cast<Bytef *>(data);
	zs.avail_in = static_cast<uInt>(size);
	zs.next_out = planes.data();
	zs.avail_out = static_cast<uInt>(planes.size());
	const int r = inflate(&zs, Z_FINISH);
	const std::string zmsg = zs.msg ? zs.msg : "";
	const size_t got = zs.total_out, left_in = zs.avail_in, left_out = zs.avail_out;
	inflateEnd(&zs);
	const std::string want = std::to_string(planes.size()) + " bytes (" + std::to_string(w) + "x" +
				 std::to_string(h) + " values)";
	if (r == Z_STREAM_END && got != planes.size())
		return {Error::BadInput, "the map inflates to " + std::to_string(got) + " bytes, its size gives " + want};
	if (r == Z_STREAM_END && left_in != 0)
		return {Error::BadInput, "the map has " + std::to_string(left_in) + " bytes after its compressed data"};
	if (r != Z_STREAM_END && left_out == 0)
		return {Error::BadInput, "the map inflates to more than its size gives, " + want};
	if (r == Z_DATA_ERROR)
		return {Error::BadInput, "the map's compressed data is damaged (zlib: " + zmsg + ")"};
	if (r != Z_STREAM_END)
		return {Error::BadInput, "the map's compressed data ends early (" + std::to_string(got) + " of " + want +
						 ")"};
	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			const size_t i = size_t(y) * w + x;
			const uint32_t z = uint32_t(planes[i]) | uint32_t(planes[n + i]) << 8 |
					   uint32_t(planes[2 * n + i]) << 16 | uint32_t(planes[3 * n + i]) << 24;
			v[i] = predict(v, partner, w, x, y) + ((z >> 1) ^ (0u - (z & 1)));
		}
	return Status::ok();
}

} // namespace fringe
