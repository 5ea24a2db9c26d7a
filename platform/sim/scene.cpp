#include "platform/sim/scene.hpp"

#include <cmath>
#include <exception>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <opencv2/imgproc.hpp>

#include "io/image_file.hpp"
#include "io/yaml_guard.hpp"

namespace fringe::sim {

bool Projector::project(const Eigen::Vector3d &X, double &u, double &v) const
{
	Eigen::Vector3d p = R * (X - C);
	if (!(p.z() > 0))
		return false;
	u = fx * p.x() / p.z() + cx;
	v = fy * p.y() / p.z() + cy;
	return true;
}

Eigen::Vector3d Texture::at(const Eigen::Vector3d &X) const
{
	const Eigen::Vector3d d = X - origin;
	const double s = d.dot(du) / du.squaredNorm(), t = d.dot(dv) / dv.squaredNorm(); // texels
	if (!(s >= 0 && t >= 0 && s <= rgb.cols && t <= rgb.rows))
		return Eigen::Vector3d::Ones();
	const double fs = s - 0.5, ft = t - 0.5; // texel centres at integer coordinates
	const double x0 = std::floor(fs), y0 = std::floor(ft), ax = fs - x0, ay = ft - y0;
	auto px = [&](double x, double y) {
		int c = static_cast<int>(std::min(std::max(x, 0.0), rgb.cols - 1.0));
		int r = static_cast<int>(std::min(std::max(y, 0.0), rgb.rows - 1.0));
		const cv::Vec3f &v = rgb.at<cv::Vec3f>(r, c);
		return Eigen::Vector3d(v[0], v[1], v[2]);
	};
	return (px(x0, y0) * (1 - ax) + px(x0 + 1, y0) * ax) * (1 - ay) +
	       (px(x0, y0 + 1) * (1 - ax) + px(x0 + 1, y0 + 1) * ax) * ay;
}

bool FaultConfig::any() const
{
	return drop_rate > 0 || late_rate > 0 || duplicate_rate > 0 || stale_rate > 0 || exposure_drift != 0 ||
	       saturate_rate > 0 || trigger_jitter_us > 0 || trigger_miss_rate > 0 || trigger_double_rate > 0 ||
	       usb_error_rate > 0 || usb_open_fails;
}

Eigen::Matrix3d look_at(const Eigen::Vector3d &from, const Eigen::Vector3d &at, const Eigen::Vector3d &right)
{
	Eigen::Vector3d z = (at - from).normalized();
	Eigen::Vector3d x = right - right.dot(z) * z;
	if (x.norm() < 1e-9)
		x = z.unitOrthogonal();
	x.normalize();
	Eigen::Vector3d y = z.cross(x);
	Eigen::Matrix3d R;
	R.row(0) = x;
	R.row(1) = y;
	R.row(2) = z;
	return R;
}

namespace {

// Reading helpers: a key that is absent leaves the value unchanged (so an
// including file overrides only what it names); a key of the wrong kind is an
// error naming the key.
struct Reader {
	std::string file;
	Status err;

	bool fail(const std::string &key, const std::string &what)
	{
		if (err)
			err = {Error::BadInput, file + ": " + key + ": " + what};
		return false;
	}
	bool num(const cv::FileNode &n, const char *key, double &out)
	{
		cv::FileNode k = n[key];
		if (k.empty())
			return false;
		if (!k.isReal() && !k.isInt())
			return fail(key, "expected a number");
		out = static_cast<double>(k);
		return true;
	}
	bool integer(const cv::FileNode &n, const char *key, int &out)
	{
		double d = out;
		if (!num(n, key, d))
			return false;
		if (d != std::floor(d))
			return fail(key, "expected an integer");
		out = static_cast<int>(d);
		return true;
	}
	bool u32(const cv::FileNode &n, const char *key, uint32_t &out)
	{
		int v = static_cast<int>(out);
		if (!integer(n, key, v))
			return false;
		if (v <= 0 || v > 16384)
			return fail(key, "expected 1..16384");
		out = static_cast<uint32_t>(v);
		return true;
	}
	bool flag(const cv::FileNode &n, const char *key, bool &out)
	{
		cv::FileNode k = n[key];
		if (k.empty())
			return false;
		if (k.isString()) {
			std::string s = static_cast<std::string>(k);
			if (s == "true" || s == "yes" || s == "on")
				out = true;
			else if (s == "false" || s == "no" || s == "off")
				out = false;
			else
				return fail(key, "expected true/false");
			return true;
		}
		double d = 0;
		num(n, key, d);
		out = d != 0;
		return true;
	}
	bool text(const cv::FileNode &n, const char *key, std::string &out)
	{
		cv::FileNode k = n[key];
		if (k.empty())
			return false;
		if (!k.isString())
			return fail(key, "expected a string");
		out = static_cast<std::string>(k);
		return true;
	}
	// A sequence of numbers of length `count` (or, with allow_scalar, one
	// number repeated).
	bool vec(const cv::FileNode &n, const char *key, double *out, int count, bool allow_scalar = false)
	{
		cv::FileNode k = n[key];
		if (k.empty())
			return false;
		if (allow_scalar && (k.isReal() || k.isInt())) {
			for (int i = 0; i < count; i++)
				out[i] = static_cast<double>(k);
			return true;
		}
		if (!k.isSeq() || static_cast<int>(k.size()) != count)
			return fail(key, "expected a list of " + std::to_string(count) + " numbers");
		for (int i = 0; i < count; i++) {
			if (!k[i].isReal() && !k[i].isInt())
				return fail(key, "expected numbers");
			out[i] = static_cast<double>(k[i]);
		}
		return true;
	}
	bool v3(const cv::FileNode &n, const char *key, Eigen::Vector3d &out, bool allow_scalar = false)
	{
		double t[3] = {out[0], out[1], out[2]};
		if (!vec(n, key, t, 3, allow_scalar))
			return false;
		out = Eigen::Vector3d(t[0], t[1], t[2]);
		return true;
	}
};

std::string dir_of(const std::string &p)
{
	size_t s = p.rfind('/');
	return s == std::string::npos ? std::string(".") : p.substr(0, s);
}

std::string join(const std::string &dir, const std::string &p)
{
	if (!p.empty() && p[0] == '/')
		return p;
	return dir + "/" + p;
}

std::string stem_of(const std::string &p)
{
	size_t s = p.rfind('/');
	std::string b = s == std::string::npos ? p : p.substr(s + 1);
	size_t d = b.rfind('.');
	return d == std::string::npos ? b : b.substr(0, d);
}

// A pose: "rotation" (9 numbers, world -> device, row major) or
// "look_at" (+ optional "right"), with "position".
void read_pose(Reader &rd, const cv::FileNode &n, Eigen::Matrix3d &R, Eigen::Vector3d &C)
{
	rd.v3(n, "position", C);
	double r[9];
	if (rd.vec(n, "rotation", r, 9)) {
		Eigen::Matrix3d m;
		m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
		if ((m * m.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || m.determinant() < 0)
			rd.fail("rotation", "not a rotation matrix");
		R = m;
	}
	Eigen::Vector3d at, right(1, 0, 0);
	bool has_right = rd.v3(n, "right", right);
	if (rd.v3(n, "look_at", at)) {
		if ((at - C).norm() < 1e-9)
			rd.fail("look_at", "equals the position");
		else
			R = look_at(C, at, right);
	} else if (has_right) {
		rd.fail("right", "needs look_at");
	}
}

// The pinhole fields a projector and a camera share (fy defaults to fx).
template <typename Pinhole> void read_pinhole(Reader &rd, const cv::FileNode &n, Pinhole &p)
{
	rd.u32(n, "width", p.width);
	rd.u32(n, "height", p.height);
	if (rd.num(n, "fx", p.fx) && n["fy"].empty())
		p.fy = p.fx;
	rd.num(n, "fy", p.fy);
	rd.num(n, "cx", p.cx);
	rd.num(n, "cy", p.cy);
	read_pose(rd, n, p.R, p.C);
}

void read_projector(Reader &rd, const cv::FileNode &n, Projector &p)
{
	if (!n.empty())
		read_pinhole(rd, n, p);
}

void read_camera(Reader &rd, const cv::FileNode &n, CameraModel &c)
{
	if (n.empty())
		return;
	read_pinhole(rd, n, c);
	rd.num(n, "k1", c.k1);
	rd.num(n, "k2", c.k2);
	rd.num(n, "k3", c.k3);
	rd.num(n, "p1", c.p1);
	rd.num(n, "p2", c.p2);
}

void read_radiometry(Reader &rd, const cv::FileNode &n, Radiometry &r)
{
	if (n.empty())
		return;
	rd.v3(n, "gamma", r.gamma, true);
	double x[9];
	if (rd.vec(n, "crosstalk", x, 9))
		r.crosstalk << x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8];
	rd.v3(n, "ambient", r.ambient, true);
	rd.num(n, "gain", r.gain);
	rd.num(n, "exposure_us", r.exposure_us);
	rd.flag(n, "lambert", r.lambert);
	rd.num(n, "blur_sigma_px", r.blur_sigma_px);
	rd.num(n, "electrons_per_dn", r.electrons_per_dn);
	rd.num(n, "read_noise_dn", r.read_noise_dn);
	rd.num(n, "black_level_dn", r.black_level_dn);
}

void read_render(Reader &rd, const cv::FileNode &n, RenderSettings &r)
{
	if (n.empty())
		return;
	rd.integer(n, "supersample", r.supersample);
	rd.flag(n, "supersample_all", r.supersample_all);
	rd.num(n, "depth_jump_mm", r.depth_jump_mm);
	int t = static_cast<int>(r.threads);
	if (rd.integer(n, "threads", t))
		r.threads = t < 0 ? 0 : static_cast<unsigned>(t);
}

void read_faults(Reader &rd, const cv::FileNode &n, FaultConfig &f)
{
	if (n.empty())
		return;
	rd.num(n, "drop_rate", f.drop_rate);
	rd.num(n, "late_rate", f.late_rate);
	rd.num(n, "late_ms", f.late_ms);
	rd.num(n, "duplicate_rate", f.duplicate_rate);
	rd.num(n, "stale_rate", f.stale_rate);
	rd.num(n, "exposure_drift", f.exposure_drift);
	rd.num(n, "saturate_rate", f.saturate_rate);
	rd.num(n, "saturate_gain", f.saturate_gain);
	rd.num(n, "trigger_jitter_us", f.trigger_jitter_us);
	rd.num(n, "trigger_miss_rate", f.trigger_miss_rate);
	rd.num(n, "trigger_double_rate", f.trigger_double_rate);
	rd.num(n, "trigger_double_us", f.trigger_double_us);
	rd.num(n, "usb_error_rate", f.usb_error_rate);
	rd.flag(n, "usb_open_fails", f.usb_open_fails);
	for (double r : {f.drop_rate, f.late_rate, f.duplicate_rate, f.stale_rate, f.saturate_rate,
			 f.trigger_miss_rate, f.trigger_double_rate, f.usb_error_rate})
		if (!(r >= 0 && r <= 1))
			rd.fail("faults", "rates must lie in [0, 1]");
	if (!(f.late_ms >= 0) || !(f.saturate_gain > 0) || !(f.trigger_jitter_us >= 0) || !(f.trigger_double_us >= 0))
		rd.fail("faults", "late_ms, trigger_jitter_us, trigger_double_us >= 0 and saturate_gain > 0");
}

// An albedo image (`texture: FILE`, or a map with `image`) over the face of
// centre c, in-face axes ex (image columns) and ey (image rows run along -ey,
// so the image reads unmirrored from the side ez = ex x ey faces), w x h mm.
// A map may set `center` ([x, y] or [x, y, z]) and `size` [w, h] (planes).
std::shared_ptr<Texture> read_texture(Reader &rd, const cv::FileNode &n, const std::string &dir, Vec3 c,
				      const Vec3 &ex, const Vec3 &ey, double w, double h)
{
	if (n.empty())
		return nullptr;
	std::string file;
	if (n.isString()) {
		file = static_cast<std::string>(n);
	} else if (n.isMap()) {
		rd.text(n, "image", file);
		double cc[3] = {c.x(), c.y(), c.z()}, sz[2] = {w, h};
		if (!n["center"].empty() && n["center"].isSeq() && n["center"].size() == 2) {
			rd.vec(n, "center", cc, 2);
			c = Vec3(cc[0], cc[1], c.z());
		} else {
			rd.v3(n, "center", c);
		}
		rd.vec(n, "size", sz, 2);
		w = sz[0];
		h = sz[1];
	}
	if (file.empty()) {
		rd.fail("texture", "expected an image file name or a map with `image`");
		return nullptr;
	}
	if (!(w > 0 && h > 0)) {
		rd.fail("texture", "size must be positive");
		return nullptr;
	}
	cv::Mat bgr;
	Status s = read_frame(join(dir, file), bgr);
	if (!s) {
		if (rd.err)
			rd.err = s.context(rd.file + ": texture");
		return nullptr;
	}
	auto t = std::make_shared<Texture>();
	cv::Mat rgb;
	cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
	rgb.convertTo(t->rgb, CV_32FC3, 1.0 / 255.0);
	t->origin = c - ex * (w / 2) + ey * (h / 2);
	t->du = ex * (w / bgr.cols);
	t->dv = -ey * (h / bgr.rows);
	return t;
}

// Rz(rz) Ry(ry) Rx(rx), degrees: a plate's frame in the world.
Eigen::Matrix3d tilt_rotation(const double deg[3])
{
	const double k = 3.14159265358979323846 / 180.0;
	return (Eigen::AngleAxisd(deg[2] * k, Vec3::UnitZ()) * Eigen::AngleAxisd(deg[1] * k, Vec3::UnitY()) *
		Eigen::AngleAxisd(deg[0] * k, Vec3::UnitX()))
		.toRotationMatrix();
}

void read_object(Reader &rd, const cv::FileNode &n, const std::string &dir, std::vector<Object> &out, size_t index)
{
	Object o;
	o.name = "object" + std::to_string(index);
	if (!rd.text(n, "type", o.type)) {
		rd.fail("objects", "every object needs a type");
		return;
	}
	rd.text(n, "name", o.name);
	rd.v3(n, "albedo", o.albedo, true);
	if (o.albedo.minCoeff() < 0 || o.albedo.maxCoeff() > 1.5)
		rd.fail("albedo", "expected 0..1.5");
	double yaw = 0, base = 0;
	rd.num(n, "yaw", yaw);
	rd.num(n, "base", base);
	const std::string &t = o.type;
	if (t == "plane") {
		double z = 0;
		rd.num(n, "z", z);
		Vec3 p(0, 0, z), nn(0, 0, 1);
		rd.v3(n, "point", p);
		rd.v3(n, "normal", nn);
		if (nn.norm() < 1e-9) {
			rd.fail("normal", "zero vector");
		} else {
			o.shape = make_plane(p, nn);
			Vec3 ez = nn.normalized(), ex = Vec3::UnitX() - Vec3::UnitX().dot(ez) * ez;
			if (ex.norm() < 1e-6)
				ex = ez.unitOrthogonal();
			ex.normalize();
			o.texture = read_texture(rd, n["texture"], dir, p, ex, ez.cross(ex), 100, 100);
		}
	} else if (t == "box") {
		double c[2] = {0, 0};
		Vec3 size(10, 10, 10);
		rd.vec(n, "center", c, 2);
		rd.v3(n, "size", size);
		if (size.minCoeff() <= 0)
			rd.fail("size", "must be positive");
		o.shape = make_convex(box_planes(Vec3(c[0], c[1], base + size.z() / 2), size, yaw));
		const double a = yaw * 3.14159265358979323846 / 180.0;
		const Vec3 ex(std::cos(a), std::sin(a), 0), ey(-std::sin(a), std::cos(a), 0);
		o.texture = read_texture(rd, n["texture"], dir, Vec3(c[0], c[1], base + size.z()), ex, ey, size.x(),
					 size.y()); // on the top face
	} else if (t == "plate") {
		// A thin rectangular plate at any pose (a calibration board held in
		// view): `center` of its top face, `size` [w, h], `thickness`, and
		// `tilt` [rx, ry, rz] degrees (R = Rz Ry Rx; the top face's normal is
		// R z); a texture covers the top face.
		Vec3 c(0, 0, 50);
		double sz[2] = {100, 100}, th = 3, tilt[3] = {0, 0, 0};
		rd.v3(n, "center", c);
		rd.vec(n, "size", sz, 2);
		rd.num(n, "thickness", th);
		rd.vec(n, "tilt", tilt, 3);
		if (!(sz[0] > 0 && sz[1] > 0 && th > 0)) {
			rd.fail("plate", "size and thickness must be positive");
			return;
		}
		const Eigen::Matrix3d Rb = tilt_rotation(tilt);
		const Vec3 ex = Rb.col(0), ey = Rb.col(1), ez = Rb.col(2);
		std::vector<Eigen::Vector4d> pl;
		for (const auto &[axis, half] : {std::pair<Vec3, double>{ex, sz[0] / 2}, {ey, sz[1] / 2}}) {
			pl.emplace_back(axis.x(), axis.y(), axis.z(), axis.dot(c) + half);
			pl.emplace_back(-axis.x(), -axis.y(), -axis.z(), -axis.dot(c) + half);
		}
		pl.emplace_back(ez.x(), ez.y(), ez.z(), ez.dot(c));
		pl.emplace_back(-ez.x(), -ez.y(), -ez.z(), -ez.dot(c) + th);
		o.shape = make_convex(pl);
		o.texture = read_texture(rd, n["texture"], dir, c, ex, ey, sz[0], sz[1]);
	} else if (t == "wedge") {
		double c[2] = {0, 0}, width = 40, height = 20, length = 100, apex = 0;
		rd.vec(n, "center", c, 2);
		rd.num(n, "width", width);
		rd.num(n, "height", height);
		rd.num(n, "length", length);
		rd.num(n, "apex_offset", apex);
		if (width <= 0 || height <= 0 || length <= 0 || std::abs(apex) >= width / 2)
			rd.fail("wedge", "width, height, length > 0 and |apex_offset| < width / 2");
		o.shape = make_convex(wedge_planes(c[0], c[1], base, width, height, length, apex, yaw));
	} else if (t == "sphere") {
		Vec3 c(0, 0, 0);
		double r = 20;
		rd.v3(n, "center", c);
		rd.num(n, "radius", r);
		if (r <= 0)
			rd.fail("radius", "must be positive");
		o.shape = make_sphere(c, r);
	} else if (t == "blade") {
		BladeParams p;
		Vec3 pos(0, 0, 30);
		rd.v3(n, "position", pos);
		rd.num(n, "span", p.span);
		rd.num(n, "chord_root", p.chord_root);
		rd.num(n, "chord_tip", p.chord_tip);
		rd.num(n, "twist_root", p.twist_root_deg);
		rd.num(n, "twist_tip", p.twist_tip_deg);
		rd.num(n, "camber", p.camber);
		rd.num(n, "thickness", p.thickness);
		rd.integer(n, "chord_steps", p.chord_steps);
		rd.integer(n, "span_steps", p.span_steps);
		if (p.span <= 0 || p.chord_root <= 0 || p.chord_tip <= 0 || p.thickness <= 0 || p.chord_steps < 2 ||
		    p.span_steps < 2 || p.chord_steps * p.span_steps > 1000000)
			rd.fail("blade", "span, chords, thickness > 0; 2 <= steps, chord_steps * span_steps <= 1e6");
		else
			o.shape = make_mesh(blade_mesh(p, pos, yaw));
	} else if (t == "steps") {
		// A staircase: step i covers [origin + i run, origin + (i+1) run) along
		// the local x axis, `width` across, from base up to heights[i].
		double org[2] = {0, 0}, width = 100, run = 40;
		rd.vec(n, "origin", org, 2);
		rd.num(n, "width", width);
		rd.num(n, "run", run);
		cv::FileNode h = n["heights"];
		if (!h.isSeq() || h.size() == 0 || width <= 0 || run <= 0) {
			rd.fail("steps", "needs heights (a list), width > 0, run > 0");
			return;
		}
		double a = yaw * 3.14159265358979323846 / 180.0;
		Vec3 ax(std::cos(a), std::sin(a), 0);
		for (size_t i = 0; i < h.size(); i++) {
			double hi = static_cast<double>(h[static_cast<int>(i)]);
			if (!(hi > 0)) {
				rd.fail("heights", "must be positive");
				return;
			}
			Object s = o;
			s.name = o.name + "." + std::to_string(i);
			Vec3 c = Vec3(org[0], org[1], base + hi / 2) + ax * (run * (static_cast<double>(i) + 0.5));
			s.shape = make_convex(box_planes(c, Vec3(run, width, hi), yaw));
			out.push_back(s);
		}
		return;
	} else if (t == "mesh") {
		std::string file;
		double scale = 1;
		Vec3 tr(0, 0, 0);
		if (!rd.text(n, "file", file)) {
			rd.fail("mesh", "needs a file");
			return;
		}
		rd.num(n, "scale", scale);
		rd.v3(n, "translate", tr);
		TriMesh m;
		Status s = load_mesh(join(dir, file), m);
		if (!s) {
			if (rd.err)
				rd.err = s;
			return;
		}
		transform_mesh(m, scale, yaw, tr);
		o.shape = make_mesh(m);
	} else {
		rd.fail("type", "unknown object type '" + t +
					"' (plane, box, plate, wedge, sphere, blade, steps, mesh)");
		return;
	}
	if (o.shape)
		out.push_back(o);
}

// A scene reads at most kMaxSceneFiles files, includes counted each time
// they are read: files that include the next one several times would
// otherwise multiply (8 files including the next 8 times: 8^8 reads).
constexpr int kMaxSceneFiles = 64;

Status parse(const std::string &path, Scene &sc, int depth, int &files_read)
{
	if (depth > 8)
		return {Error::BadInput, path + ": include nesting deeper than 8 (a cycle?)"};
	if (++files_read > kMaxSceneFiles)
		return {Error::BadInput, path + ": more than " + std::to_string(kMaxSceneFiles) +
						 " files read for one scene (includes repeated or nested too often)"};
	cv::FileStorage fs;
	Status rs = open_yaml(path, "scene", size_t(16) << 20, "not a readable YAML file", fs);
	if (!rs)
		return rs;
	Reader rd;
	rd.file = path;
	cv::FileNode root = fs.root();
	std::string dir = dir_of(path);
	cv::FileNode inc = root["include"];
	if (!inc.empty()) {
		std::vector<std::string> files;
		if (inc.isString())
			files.push_back(static_cast<std::string>(inc));
		else if (inc.isSeq())
			for (size_t i = 0; i < inc.size(); i++)
				files.push_back(static_cast<std::string>(inc[static_cast<int>(i)]));
		else
			return {Error::BadInput, path + ": include: expected a file name or a list"};
		for (const auto &f : files) {
			Status s = parse(join(dir, f), sc, depth + 1, files_read);
			if (!s)
				return s.context(path);
		}
	}
	rd.text(root, "name", sc.name);
	read_projector(rd, root["projector"], sc.projector);
	read_camera(rd, root["camera"], sc.camera);
	read_radiometry(rd, root["radiometry"], sc.radiometry);
	read_render(rd, root["render"], sc.render);
	read_faults(rd, root["faults"], sc.faults);
	bool clear = false;
	rd.flag(root, "clear_objects", clear);
	if (clear)
		sc.objects.clear();
	cv::FileNode objs = root["objects"];
	if (!objs.empty()) {
		if (!objs.isSeq())
			return {Error::BadInput, path + ": objects: expected a list"};
		for (size_t i = 0; i < objs.size() && rd.err; i++) {
			cv::FileNode o = objs[static_cast<int>(i)];
			if (!o.isMap())
				return {Error::BadInput, path + ": objects: every entry is a map"};
			read_object(rd, o, dir, sc.objects, sc.objects.size());
		}
	}
	return rd.err;
}

Status validate(const Scene &sc)
{
	const Projector &p = sc.projector;
	const CameraModel &c = sc.camera;
	const Radiometry &r = sc.radiometry;
	if (!(p.fx > 0 && p.fy > 0))
		return {Error::BadInput, "projector: fx and fy must be positive"};
	if (!c.valid())
		return {Error::BadInput, "camera: width, height, fx, fy must be positive"};
	if (r.gamma.minCoeff() <= 0 || r.gamma.maxCoeff() > 10)
		return {Error::BadInput, "radiometry: gamma must lie in (0, 10]"};
	if (r.crosstalk.minCoeff() < 0 || r.crosstalk.maxCoeff() > 2)
		return {Error::BadInput, "radiometry: crosstalk entries must lie in [0, 2]"};
	if (r.ambient.minCoeff() < 0 || !(r.gain > 0) || !(r.exposure_us > 0) || r.blur_sigma_px < 0 ||
	    r.blur_sigma_px > 20 || r.electrons_per_dn < 0 || r.read_noise_dn < 0)
		return {Error::BadInput, "radiometry: ambient, blur, noise >= 0; gain, exposure_us > 0; blur <= 20"};
	if (sc.render.supersample < 1 || sc.render.supersample > 4 || !(sc.render.depth_jump_mm > 0))
		return {Error::BadInput, "render: supersample 1..4 and depth_jump_mm > 0"};
	if (sc.objects.size() > 250)
		return {Error::BadInput, "at most 250 objects"};
	return Status::ok();
}

// The shipped scenes are installed under <prefix>/share/fringe/scenes (make
// install); the installed fringe is <prefix>/bin/fringe. A relative scene
// path that does not exist as given ("platform/sim/scenes/plane_0.yaml" or
// "plane_0.yaml") is looked up there, so the examples of the help texts work
// outside the repository.
std::string installed_scene(const std::string &path)
{
	struct stat st;
	if (path.empty() || path[0] == '/' || stat(path.c_str(), &st) == 0)
		return path;
	char exe[4096];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
	if (n <= 0)
		return path;
	exe[n] = '\0';
	const std::string share = dir_of(dir_of(exe)) + "/share/fringe/scenes/";
	const std::string prefix = "platform/sim/scenes/";
	std::string rel = path.compare(0, prefix.size(), prefix) == 0 ? path.substr(prefix.size()) : path;
	std::string cand = share + rel;
	return stat(cand.c_str(), &st) == 0 ? cand : path;
}

} // namespace

Status load_scene(const std::string &given, Scene &out)
{
	const std::string path = installed_scene(given);
	Scene sc;
	sc.name = stem_of(path);
	sc.path = path;
	// Defaults before any file: the thesis-like rig (scenes/rig.yaml states
	// it explicitly; these keep a file that names nothing sensible).
	sc.camera.width = 1280;
	sc.camera.height = 960;
	sc.camera.fx = sc.camera.fy = 3800;
	sc.camera.cx = 639.5;
	sc.camera.cy = 479.5;
	sc.camera.C = Eigen::Vector3d(200, 0, 600);
	sc.camera.R = look_at(sc.camera.C, Eigen::Vector3d(0, 66, 0), Eigen::Vector3d(1, 0, 0));
	sc.projector.C = Eigen::Vector3d(0, 0, 600);
	sc.projector.R = look_at(sc.projector.C, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0));
	Status s;
	try {
		int files_read = 0;
		s = parse(path, sc, 0, files_read);
	} catch (const std::exception &e) { // a node of another type than its key needs (e.g. a list as the root)
		return {Error::BadInput, path + ": malformed scene: " + std::string(e.what())};
	}
	if (!s)
		return s;
	s = validate(sc);
	if (!s)
		return s.context(path);
	sc.path = path;
	out = std::move(sc);
	return Status::ok();
}

Status load_faults(const std::string &path, FaultConfig &out)
{
	cv::FileStorage fs;
	Status s = open_yaml(path, "fault file", size_t(16) << 20, "not a readable YAML file", fs);
	if (!s)
		return s;
	Reader rd;
	rd.file = path;
	FaultConfig f;
	try {
		cv::FileNode n = fs.root()["faults"];
		read_faults(rd, n.empty() ? fs.root() : n, f);
	} catch (const std::exception &e) {
		return {Error::BadInput, path + ": malformed fault file: " + std::string(e.what())};
	}
	if (!rd.err)
		return rd.err;
	out = f;
	return Status::ok();
}

} // namespace fringe::sim
