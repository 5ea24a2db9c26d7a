#include "platform/sim/geometry.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

namespace fringe::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d yaw_matrix(double yaw_deg)
{
	double a = yaw_deg * kPi / 180.0;
	Eigen::Matrix3d m;
	m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
	return m;
}

class Plane : public Shape {
public:
	Plane(const Vec3 &p, const Vec3 &n) : n_(n.normalized()), d_(n_.dot(p)) {}
	bool intersect(const Ray &r, double tmin, double tmax, Hit &hit) const override
	{
		double den = n_.dot(r.d);
		if (std::abs(den) < 1e-15)
			return false;
		double t = (d_ - n_.dot(r.o)) / den;
		if (!(t > tmin && t < tmax))
			return false;
		hit.t = t;
		hit.n = n_;
		return true;
	}
	Aabb bounds() const override { return Aabb(); }

private:
	Vec3 n_;
	double d_;
};

class Convex : public Shape {
public:
	explicit Convex(std::vector<Eigen::Vector4d> planes) : planes_(std::move(planes))
	{
		// Bounds: every vertex is the meeting point of three planes.
		size_t n = planes_.size();
		for (size_t i = 0; i < n; i++)
			for (size_t j = i + 1; j < n; j++)
				for (size_t k = j + 1; k < n; k++) {
					Eigen::Matrix3d a;
					a.row(0) = planes_[i].head<3>();
					a.row(1) = planes_[j].head<3>();
					a.row(2) = planes_[k].head<3>();
					if (std::abs(a.determinant()) < 1e-9)
						continue;
					Vec3 x = a.inverse() * Vec3(planes_[i][3], planes_[j][3], planes_[k][3]);
					bool inside = true;
					for (const auto &p : planes_)
						if (p.head<3>().dot(x) > p[3] + 1e-6)
							inside = false;
					if (inside)
						box_.grow(x);
				}
		box_.lo -= Vec3::Constant(1e-6);
		box_.hi += Vec3::Constant(1e-6);
	}
	bool intersect(const Ray &r, double tmin, double tmax, Hit &hit) const override
	{
		Vec3 inv = r.d.cwiseInverse();
		if (!box_.hit(r.o, inv, tmin, tmax))
			return false;
		double t0 = -1e300, t1 = 1e300;
		int i0 = -1, i1 = -1;
		for (size_t i = 0; i < planes_.size(); i++) {
			const auto &p = planes_[i];
			double den = p.head<3>().dot(r.d);
			double dist = p[3] - p.head<3>().dot(r.o);
			if (std::abs(den) < 1e-15) {
				if (dist < 0)
					return false;
				continue;
			}
			double t = dist / den;
			if (den < 0) {
				if (t > t0) {
					t0 = t;
					i0 = static_cast<int>(i);
				}
			} else if (t < t1) {
				t1 = t;
				i1 = static_cast<int>(i);
			}
			if (t0 > t1)
				return false;
		}
		if (t0 > tmin && t0 < tmax && i0 >= 0) {
			hit.t = t0;
			hit.n = planes_[i0].head<3>();
			return true;
		}
		// Origin inside: the exit counts (shadow rays from inside are blocked).
		if (t0 <= tmin && t1 > tmin && t1 < tmax && i1 >= 0) {
			hit.t = t1;
			hit.n = planes_[i1].head<3>();
			return true;
		}
		return false;
	}
	Aabb bounds() const override { return box_; }

private:
	std::vector<Eigen::Vector4d> planes_;
	Aabb box_;
};

class Sphere : public Shape {
public:
	Sphere(const Vec3 &c, double r) : c_(c), r_(r) {}
	bool intersect(const Ray &r, double tmin, double tmax, Hit &hit) const override
	{
		Vec3 oc = r.o - c_;
		double b = oc.dot(r.d);
		double c = oc.squaredNorm() - r_ * r_;
		double disc = b * b - c;
		if (disc < 0)
			return false;
		double s = std::sqrt(disc);
		double t = -b - s;
		if (!(t > tmin && t < tmax)) {
			t = -b + s;
			if (!(t > tmin && t < tmax))
				return false;
		}
		hit.t = t;
		hit.n = (r.o + t * r.d - c_) / r_;
		return true;
	}
	Aabb bounds() const override
	{
		Aabb b;
		b.grow(c_ - Vec3::Constant(r_));
		b.grow(c_ + Vec3::Constant(r_));
		return b;
	}

private:
	Vec3 c_;
	double r_;
};

// Triangle mesh with a bounding-volume hierarchy (median split on the
// longest axis of the centroids, leaves of up to 4 triangles).
class Mesh : public Shape {
public:
	explicit Mesh(const TriMesh &m)
	{
		tris_.reserve(m.f.size());
		for (const auto &f : m.f) {
			Tri t;
			t.v0 = m.v[f[0]];
			t.e1 = m.v[f[1]] - t.v0;
			t.e2 = m.v[f[2]] - t.v0;
			Vec3 n = t.e1.cross(t.e2);
			if (n.norm() < 1e-14)
				continue; // degenerate
			t.n = n.normalized();
			tris_.push_back(t);
		}
		std::vector<int> idx(tris_.size());
		for (size_t i = 0; i < idx.size(); i++)
			idx[i] = static_cast<int>(i);
		if (!idx.empty())
			build(idx, 0, static_cast<int>(idx.size()));
		std::vector<Tri> ordered;
		ordered.reserve(tris_.size());
		for (int i : idx)
			ordered.push_back(tris_[i]);
		tris_.swap(ordered);
	}
	bool intersect(const Ray &r, double tmin, double tmax, Hit &hit) const override
	{
		return trace(r, tmin, tmax, &hit);
	}
	bool occludes(const Ray &r, double tmin, double tmax) const override { return trace(r, tmin, tmax, nullptr); }
	Aabb bounds() const override { return nodes_.empty() ? Aabb() : nodes_[0].box; }

private:
	struct Tri {
		Vec3 v0, e1, e2, n;
	};
	struct Node {
		Aabb box;
		int first = 0, count = 0; // leaf: triangles [first, first+count)
		int right = 0;            // inner: right child (left child is the next node)
	};

	Aabb tri_box(const Tri &t) const
	{
		Aabb b;
		b.grow(t.v0);
		b.grow(t.v0 + t.e1);
		b.grow(t.v0 + t.e2);
		return b;
	}

	int build(std::vector<int> &idx, int lo, int hi)
	{
		int me = static_cast<int>(nodes_.size());
		nodes_.emplace_back();
		Aabb box, cbox;
		for (int i = lo; i < hi; i++) {
			const Tri &t = tris_[idx[i]];
			box.grow(tri_box(t));
			cbox.grow(t.v0 + (t.e1 + t.e2) / 3.0);
		}
		nodes_[me].box = box;
		if (hi - lo <= 4) {
			nodes_[me].first = lo;
			nodes_[me].count = hi - lo;
			return me;
		}
		Vec3 ext = cbox.hi - cbox.lo;
		int axis = 0;
		if (ext.y() > ext[axis])
			axis = 1;
		if (ext.z() > ext[axis])
			axis = 2;
		int mid = (lo + hi) / 2;
		std::nth_element(idx.begin() + lo, idx.begin() + mid, idx.begin() + hi, [&](int a, int b) {
			const Tri &ta = tris_[a], &tb = tris_[b];
			return (3 * ta.v0 + ta.e1 + ta.e2)[axis] < (3 * tb.v0 + tb.e1 + tb.e2)[axis];
		});
		build(idx, lo, mid);
		int right = build(idx, mid, hi);
		nodes_[me].right = right;
		return me;
	}

	bool trace(const Ray &r, double tmin, double tmax, Hit *hit) const
	{
		if (nodes_.empty())
			return false;
		Vec3 inv = r.d.cwiseInverse();
		int stack[64];
		int sp = 0;
		stack[sp++] = 0;
		bool found = false;
		double best = tmax;
		int best_tri = -1;
		while (sp > 0) {
			const Node &nd = nodes_[stack[--sp]];
			if (!nd.box.hit(r.o, inv, tmin, best))
				continue;
			if (nd.count > 0) {
				for (int i = nd.first; i < nd.first + nd.count; i++) {
					const Tri &t = tris_[i];
					// Moller-Trumbore.
					Vec3 p = r.d.cross(t.e2);
					double det = t.e1.dot(p);
					if (std::abs(det) < 1e-14)
						continue;
					double id = 1.0 / det;
					Vec3 s = r.o - t.v0;
					double u = s.dot(p) * id;
					if (u < 0 || u > 1)
						continue;
					Vec3 q = s.cross(t.e1);
					double v = r.d.dot(q) * id;
					if (v < 0 || u + v > 1)
						continue;
					double tt = t.e2.dot(q) * id;
					if (tt > tmin && tt < best) {
						if (!hit)
							return true;
						best = tt;
						best_tri = i;
						found = true;
					}
				}
			} else {
				int self = static_cast<int>(&nd - nodes_.data());
				if (sp + 2 > 64)
					continue; // cannot happen for a median-split tree of < 2^60 triangles
				stack[sp++] = nd.right;
				stack[sp++] = self + 1;
			}
		}
		if (found) {
			hit->t = best;
			hit->n = tris_[best_tri].n;
		}
		return found;
	}

	std::vector<Tri> tris_;
	std::vector<Node> nodes_;
};

} // namespace

bool Aabb::hit(const Vec3 &o, const Vec3 &inv, double tmin, double tmax) const
{
	for (int a = 0; a < 3; a++) {
		double t0 = (lo[a] - o[a]) * inv[a];
		double t1 = (hi[a] - o[a]) * inv[a];
		if (t0 > t1)
			std::swap(t0, t1);
		// NaN (origin on a slab with a zero direction) keeps the box.
		if (t0 > tmin)
			tmin = t0;
		if (t1 < tmax)
			tmax = t1;
		if (tmin > tmax)
			return false;
	}
	return true;
}

std::shared_ptr<Shape> make_plane(const Vec3 &p, const Vec3 &n) { return std::make_shared<Plane>(p, n); }
std::shared_ptr<Shape> make_convex(const std::vector<Eigen::Vector4d> &planes)
{
	return std::make_shared<Convex>(planes);
}
std::shared_ptr<Shape> make_sphere(const Vec3 &c, double r) { return std::make_shared<Sphere>(c, r); }
std::shared_ptr<Shape> make_mesh(const TriMesh &m) { return std::make_shared<Mesh>(m); }

static Eigen::Vector4d plane_through(const Vec3 &n, const Vec3 &p)
{
	Vec3 u = n.normalized();
	Eigen::Vector4d r;
	r << u, u.dot(p);
	return r;
}

std::vector<Eigen::Vector4d> box_planes(const Vec3 &c, const Vec3 &size, double yaw_deg)
{
	Eigen::Matrix3d rot = yaw_matrix(yaw_deg);
	std::vector<Eigen::Vector4d> out;
	for (int a = 0; a < 3; a++)
		for (int s = -1; s <= 1; s += 2) {
			Vec3 n = Vec3::Zero();
			n[a] = s;
			Vec3 nw = rot * n;
			out.push_back(plane_through(nw, c + nw * (size[a] / 2)));
		}
	return out;
}

std::vector<Eigen::Vector4d> wedge_planes(double cx, double cy, double base_z, double width, double height,
					  double length, double apex_offset, double yaw_deg)
{
	Eigen::Matrix3d rot = yaw_matrix(yaw_deg);
	Vec3 c(cx, cy, base_z);
	// Local cross-section in (x, z): base from -w/2 to w/2 at z = 0, apex at (a, h).
	Vec3 left(-width / 2, 0, 0), right(width / 2, 0, 0), apex(apex_offset, 0, height);
	Vec3 y(0, 1, 0);
	auto world = [&](const Vec3 &p) { return c + rot * p; };
	std::vector<Eigen::Vector4d> out;
	out.push_back(plane_through(rot * Vec3(0, 0, -1), world(left)));                // base
	Vec3 nl = (apex - left).cross(y);                                                // left flank
	if (nl.x() > 0)
		nl = -nl;
	out.push_back(plane_through(rot * nl, world(left)));
	Vec3 nr = (apex - right).cross(y);                                               // right flank
	if (nr.x() < 0)
		nr = -nr;
	out.push_back(plane_through(rot * nr, world(right)));
	out.push_back(plane_through(rot * Vec3(0, 1, 0), world(Vec3(0, length / 2, 0)))); // ends
	out.push_back(plane_through(rot * Vec3(0, -1, 0), world(Vec3(0, -length / 2, 0))));
	return out;
}

TriMesh blade_mesh(const BladeParams &p, const Vec3 &pos, double yaw_deg)
{
	Eigen::Matrix3d rot = yaw_matrix(yaw_deg);
	int nc = std::max(2, p.chord_steps), ns = std::max(2, p.span_steps);
	TriMesh m;
	// Vertices: for each side (0 upper, 1 lower), span i, chord j.
	auto vid = [&](int side, int i, int j) { return (side * (ns + 1) + i) * (nc + 1) + j; };
	m.v.resize(2 * (ns + 1) * (nc + 1));
	for (int i = 0; i <= ns; i++) {
		double s = p.span * i / ns;
		double f = s / p.span;
		double c = p.chord_root + (p.chord_tip - p.chord_root) * f;
		double th = (p.twist_root_deg + (p.twist_tip_deg - p.twist_root_deg) * f) * kPi / 180.0;
		for (int j = 0; j <= nc; j++) {
			double u = c * (static_cast<double>(j) / nc - 0.5);
			double w = 2 * u / c;
			double zm = p.camber * c * (1 - w * w);
			double dz = -8 * p.camber * u / c; // d zm / du
			double nn = std::sqrt(1 + dz * dz);
			double nu = -dz / nn, nz = 1 / nn;
			for (int side = 0; side < 2; side++) {
				double off = (side == 0 ? 0.5 : -0.5) * p.thickness;
				double x = u + off * nu, z = zm + off * nz;
				Vec3 local(x * std::cos(th) - z * std::sin(th), s, x * std::sin(th) + z * std::cos(th));
				m.v[vid(side, i, j)] = pos + rot * local;
			}
		}
	}
	auto quad = [&](int a, int b, int c, int d) {
		m.f.emplace_back(a, b, c);
		m.f.emplace_back(a, c, d);
	};
	for (int side = 0; side < 2; side++)
		for (int i = 0; i < ns; i++)
			for (int j = 0; j < nc; j++)
				quad(vid(side, i, j), vid(side, i + 1, j), vid(side, i + 1, j + 1), vid(side, i, j + 1));
	for (int i = 0; i < ns; i++) { // leading and trailing edges
		quad(vid(0, i, 0), vid(1, i, 0), vid(1, i + 1, 0), vid(0, i + 1, 0));
		quad(vid(0, i, nc), vid(1, i, nc), vid(1, i + 1, nc), vid(0, i + 1, nc));
	}
	for (int j = 0; j < nc; j++) { // root and tip
		quad(vid(0, 0, j), vid(1, 0, j), vid(1, 0, j + 1), vid(0, 0, j + 1));
		quad(vid(0, ns, j), vid(1, ns, j), vid(1, ns, j + 1), vid(0, ns, j + 1));
	}
	return m;
}

static Status load_ply(std::istream &in, const std::string &path, TriMesh &out)
{
	std::string line;
	struct Element {
		std::string name;
		long count = 0;
		std::vector<std::string> props;
	};
	std::vector<Element> elems;
	bool ascii = false;
	while (std::getline(in, line)) {
		std::istringstream ls(line);
		std::string w;
		ls >> w;
		if (w == "format") {
			std::string f;
			ls >> f;
			ascii = f == "ascii";
		} else if (w == "element") {
			Element e;
			ls >> e.name >> e.count;
			if (!ls || e.count < 0)
				return {Error::BadInput, path + ": bad PLY element line"};
			elems.push_back(e);
		} else if (w == "property") {
			if (elems.empty())
				return {Error::BadInput, path + ": PLY property before any element"};
			std::string type, name;
			ls >> type;
			if (type == "list") {
				std::string a, b;
				ls >> a >> b;
			}
			ls >> name;
			elems.back().props.push_back(name);
		} else if (w == "end_header") {
			break;
		}
	}
	if (!ascii)
		return {Error::BadInput, path + ": only ASCII PLY is supported (convert binary PLY to ASCII)"};
	for (const auto &e : elems) {
		for (long i = 0; i < e.count; i++) {
			if (!std::getline(in, line))
				return {Error::BadInput, path + ": PLY truncated in element " + e.name};
			std::istringstream ls(line);
			if (e.name == "vertex") {
				std::vector<double> vals;
				double x;
				while (ls >> x)
					vals.push_back(x);
				int ix = -1, iy = -1, iz = -1;
				for (size_t k = 0; k < e.props.size(); k++) {
					if (e.props[k] == "x")
						ix = static_cast<int>(k);
					if (e.props[k] == "y")
						iy = static_cast<int>(k);
					if (e.props[k] == "z")
						iz = static_cast<int>(k);
				}
				if (ix < 0 || iy < 0 || iz < 0 || vals.size() < e.props.size())
					return {Error::BadInput, path + ": PLY vertex without x, y, z"};
				out.v.emplace_back(vals[ix], vals[iy], vals[iz]);
			} else if (e.name == "face") {
				long n;
				ls >> n;
				std::vector<long> id(n > 0 ? n : 0);
				for (long k = 0; k < n; k++)
					ls >> id[k];
				if (!ls || n < 3)
					return {Error::BadInput, path + ": bad PLY face"};
				for (long k = 1; k + 1 < n; k++)
					out.f.emplace_back(static_cast<int>(id[0]), static_cast<int>(id[k]),
							   static_cast<int>(id[k + 1]));
			}
		}
	}
	return Status::ok();
}

static Status load_obj(std::istream &in, const std::string &path, TriMesh &out)
{
	std::string line;
	while (std::getline(in, line)) {
		std::istringstream ls(line);
		std::string w;
		ls >> w;
		if (w == "v") {
			double x, y, z;
			ls >> x >> y >> z;
			if (!ls)
				return {Error::BadInput, path + ": bad OBJ vertex: " + line};
			out.v.emplace_back(x, y, z);
		} else if (w == "f") {
			std::vector<long> id;
			std::string tok;
			while (ls >> tok) {
				long k = std::strtol(tok.c_str(), nullptr, 10);
				if (k == 0)
					return {Error::BadInput, path + ": bad OBJ face: " + line};
				id.push_back(k > 0 ? k - 1 : static_cast<long>(out.v.size()) + k);
			}
			if (id.size() < 3)
				return {Error::BadInput, path + ": OBJ face with fewer than 3 vertices"};
			for (size_t k = 1; k + 1 < id.size(); k++)
				out.f.emplace_back(static_cast<int>(id[0]), static_cast<int>(id[k]),
						   static_cast<int>(id[k + 1]));
		}
	}
	return Status::ok();
}

Status load_mesh(const std::string &path, TriMesh &out)
{
	struct stat st;
	if (stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
		return {Error::BadInput, path + ": not a regular file"}; // a device or FIFO would never end
	std::ifstream in(path);
	if (!in)
		return {Error::NotFound, "cannot open mesh " + path};
	out = TriMesh();
	std::string first;
	std::getline(in, first);
	Status s;
	if (first.rfind("ply", 0) == 0) {
		s = load_ply(in, path, out);
	} else {
		in.seekg(0);
		s = load_obj(in, path, out);
	}
	if (!s)
		return s;
	if (out.f.empty())
		return {Error::BadInput, path + ": mesh has no faces"};
	for (const auto &f : out.f)
		for (int k = 0; k < 3; k++)
			if (f[k] < 0 || f[k] >= static_cast<int>(out.v.size()))
				return {Error::BadInput, path + ": face index out of range"};
	return Status::ok();
}

void transform_mesh(TriMesh &m, double scale, double yaw_deg, const Vec3 &translate)
{
	Eigen::Matrix3d rot = yaw_matrix(yaw_deg);
	for (auto &v : m.v)
		v = rot * (v * scale) + translate;
}

} // namespace fringe::sim
