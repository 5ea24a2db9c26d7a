// A small JSON writer for --json summaries (objects, arrays, numbers, strings).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace fringe {

class Json {
public:
	Json &begin_object(const char *key = nullptr) { open(key, '{'); return *this; }
	Json &end_object() { close('}'); return *this; }
	Json &begin_array(const char *key = nullptr) { open(key, '['); return *this; }
	Json &end_array() { close(']'); return *this; }
	Json &num(const char *key, double v)
	{
		sep(key);
		if (!std::isfinite(v)) {
			out_ += "null";
		} else {
			char b[32];
			std::snprintf(b, sizeof b, "%.9g", v);
			out_ += b;
		}
		return *this;
	}
	Json &integer(const char *key, long long v) { sep(key); out_ += std::to_string(v); return *this; }
	Json &boolean(const char *key, bool v) { sep(key); out_ += v ? "true" : "false"; return *this; }
	Json &str(const char *key, const std::string &v) { sep(key); quote(v); return *this; }
	const std::string &text() const { return out_; }

private:
	void open(const char *key, char c) { sep(key); out_ += c; first_.push_back(true); }
	void close(char c) { out_ += c; first_.pop_back(); }
	void sep(const char *key)
	{
		if (!first_.empty()) {
			if (!first_.back())
				out_ += ',';
			first_.back() = false;
		}
		if (key) {
			quote(key);
			out_ += ':';
		}
	}
	void quote(const std::string &s)
	{
		out_ += '"';
		for (char ch : s) {
			unsigned char c = static_cast<unsigned char>(ch);
			if (c == '"' || c == '\\') {
				out_ += '\\';
				out_ += ch;
			} else if (c < 0x20) {
				char b[8];
				std::snprintf(b, sizeof b, "\\u%04x", c);
				out_ += b;
			} else {
				out_ += ch;
			}
		}
		out_ += '"';
	}
	std::string out_;
	std::vector<bool> first_;
};

} // namespace fringe
