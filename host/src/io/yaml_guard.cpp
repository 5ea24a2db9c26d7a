#include "io/yaml_guard.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "io/image_file.hpp"

namespace fringe {

namespace {

bool is_b64(char c)
{
	return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' || c == '/' ||
	       c == '=';
}

int b64_value(char c)
{
	if (c >= 'A' && c <= 'Z')
		return c - 'A';
	if (c >= 'a' && c <= 'z')
		return c - 'a' + 26;
	if (c >= '0' && c <= '9')
		return c - '0' + 52;
	return c == '+' ? 62 : c == '/' ? 63 : -1;
}

// OpenCV's base64 data starts with a 24-byte header: the element type ("1i",
// "3u", "d", ...) padded with spaces. Its parser loops on a malformed one.
bool opencv_b64_header_ok(const std::string &b64)
{
	if (b64.size() < 32)
		return false;
	uint8_t h[24];
	for (size_t i = 0; i < 8; i++) {
		uint32_t v = 0;
		for (size_t j = 0; j < 4; j++) {
			int d = b64_value(b64[4 * i + j]);
			if (d < 0)
				return false;
			v = v << 6 | uint32_t(d);
		}
		h[3 * i] = uint8_t(v >> 16);
		h[3 * i + 1] = uint8_t(v >> 8);
		h[3 * i + 2] = uint8_t(v);
	}
	size_t i = 0;
	while (i < 24 && h[i] >= '1' && h[i] <= '9')
		i++;
	size_t letters = 0;
	while (i < 24 && std::strchr("ucwsifdhr", h[i]) && h[i]) {
		i++;
		letters++;
	}
	if (letters == 0)
		return false;
	for (; i < 24; i++)
		if (h[i] != ' ')
			return false;
	return true;
}

size_t line_end(const std::string &t, size_t from)
{
	size_t e = t.find('\n', from);
	return e == std::string::npos ? t.size() : e;
}

} // namespace

Status check_yaml_text(const std::string &text, const std::string &what)
{
	static const std::string tag = "!!binary";
	// A %YAML directive must be followed by "---" (only blank or comment
	// lines between): OpenCV loops on content before the document start.
	if (!text.empty() && text[0] == '%') {
		size_t ls = line_end(text, 0) + 1, no = 2;
		while (ls < text.size()) {
			size_t le = line_end(text, ls);
			size_t p = text.find_first_not_of(" \t\r", ls);
			if (p < le && text[p] != '#')
				break;
			ls = le + 1;
			no++;
		}
		if (ls >= text.size() || text.compare(ls, 3, "---") != 0)
			return {Error::BadInput, what + ": line " + std::to_string(no) +
							 ": the %YAML line must be followed by the document start \"---\""};
	}
	for (size_t ls = 0, no = 1; ls < text.size(); no++) {
		size_t le = line_end(text, ls);
		if (text.compare(ls, 3, "---") == 0) {
			size_t p = text.find_first_not_of(" \t\r", ls + 3);
			if (p < le && text[p] != '#')
				return {Error::BadInput, what + ": line " + std::to_string(no) +
								 ": content after the document start \"---\""};
		}
		ls = le + 1;
	}
	for (size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + tag.size())) {
		size_t line_no = 1;
		for (size_t i = 0; i < at; i++)
			line_no += text[i] == '\n';
		auto bad = [&](const char *why) {
			return Status(Error::BadInput, what + ": line " + std::to_string(line_no) + ": !!binary " + why);
		};
		// Indentation of the line holding the tag.
		size_t ls = text.rfind('\n', at);
		ls = ls == std::string::npos ? 0 : ls + 1;
		size_t indent = 0;
		while (ls + indent < at && text[ls + indent] == ' ')
			indent++;
		// The rest of the line: "|" and nothing else.
		size_t e = line_end(text, at);
		std::string rest = text.substr(at + tag.size(), e - at - tag.size());
		size_t p = rest.find_first_not_of(" \t\r");
		if (p == std::string::npos || rest[p] != '|' || rest.find_first_not_of(" \t\r", p + 1) != std::string::npos)
			return bad("must be a block (\"!!binary |\" and the data on the lines below)");
		// The block: lines indented deeper, base64 characters only.
		size_t lines = 0;
		size_t pos = e + 1;
		std::string data;
		while (pos < text.size()) {
			size_t le = line_end(text, pos);
			size_t ind = 0;
			while (pos + ind < le && text[pos + ind] == ' ')
				ind++;
			if (pos + ind == le || (pos + ind + 1 == le && text[le - 1] == '\r'))
				break; // an empty line ends the block
			if (ind <= indent)
				break; // dedent: the next key
			for (size_t i = pos + ind; i < le; i++) {
				if (!is_b64(text[i]) && !(text[i] == '\r' && i + 1 == le))
					return bad("data holds a character that is not base64");
				if (data.size() < 32 && text[i] != '\r')
					data += text[i];
			}
			lines++;
			pos = le + 1;
		}
		if (lines == 0)
			return bad("block is empty");
		if (!opencv_b64_header_ok(data))
			return bad("data does not start with an element-type header");
	}
	return Status::ok();
}

Status read_yaml_file(const std::string &path, std::string &text, size_t max_bytes)
{
	Status s = read_file_bytes(path, text, max_bytes);
	if (!s)
		return s;
	return check_yaml_text(text, path);
}

Status open_yaml(const std::string &path, const std::string &kind, size_t max_bytes, const std::string &unreadable,
		 cv::FileStorage &fs)
{
	std::string text;
	Status s = read_yaml_file(path, text, max_bytes);
	if (s.code() == Error::NotFound)
		return {Error::NotFound, "cannot open " + kind + " " + path};
	if (!s)
		return s;
	try {
		if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML))
			return {Error::BadInput, path + ": " + unreadable};
	} catch (const std::exception &e) {
		return {Error::BadInput, path + ": " + unreadable + " (" + e.what() + ")"};
	}
	return Status::ok();
}

} // namespace fringe
