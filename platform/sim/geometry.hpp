// Ray-traced scene geometry of the simulated head: shapes, their ray
// intersections, triangle meshes with a BVH, and the fan-blade tessellation.
//
// World frame as fringe::CameraModel: the reference plane is z = 0, z points up
// towards the projector and camera, millimetres.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/status.hpp"

namespace fringe::sim {

using Vec3 = Eigen::Vector3d;

struct Ray {
	Vec3 o;  // origin, mm
	Vec3 d;  // unit direction
};

struct Hit {
	double t = 0;  // distance along the ray, mm
	Vec3 n = Vec3::Zero(); // unit surface normal (any side; the renderer orients it)
};

struct Aabb {
	Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
	void grow(const Vec3 &p) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
	void grow(const Aabb &b) { lo = lo.cwiseMin(b.lo); hi = hi.cwiseMax(b.hi); }
	bool empty() const { return lo.x() > hi.x(); }
	// Slab test: does the ray meet the box within [tmin, tmax]? inv = 1 / d.
	bool hit(const Vec3 &o, const Vec3 &inv, double tmin, double tmax) const;
};

class Shape {
public:
	virtual ~Shape() = default;
	// Nearest intersection with t in (tmin, tmax); fills hit and returns true.
	virtual bool intersect(const Ray &r, double tmin, double tmax, Hit &hit) const = 0;
	// Any intersection with t in (tmin, tmax) (shadow rays).
	virtual bool occludes(const Ray &r, double tmin, double tmax) const
	{
		Hit h;
		return intersect(r, tmin, tmax, h);
	}
	// Bounds (empty bounds = unbounded, e.g. a plane).
	virtual Aabb bounds() const = 0;
};

// Infinite plane through p with normal n.
std::shared_ptr<Shape> make_plane(const Vec3 &p, const Vec3 &n);
// Convex polyhedron: the intersection of half-spaces n_i . x <= d_i
// (n_i unit outward normals). Used for boxes, wedges and steps.
std::shared_ptr<Shape> make_convex(const std::vector<Eigen::Vector4d> &planes);
std::shared_ptr<Shape> make_sphere(const Vec3 &c, double r);

// Triangle mesh (any triangle soup; BVH built at construction).
struct TriMesh {
	std::vector<Vec3> v;
	std::vector<Eigen::Vector3i> f;
};
std::shared_ptr<Shape> make_mesh(const TriMesh &m);

// Half-spaces of a box of size (sx, sy, sz) centred at c, turned by yaw_deg
// about the vertical axis.
std::vector<Eigen::Vector4d> box_planes(const Vec3 &c, const Vec3 &size, double yaw_deg);
// A triangular beam lying on z = base_z: cross-section a triangle of base
// `width` (local x) and apex `height` (apex at local x = apex_offset from the
// centre line), extruded over `length` along local y; centre (cx, cy), turned
// by yaw_deg about the vertical.
std::vector<Eigen::Vector4d> wedge_planes(double cx, double cy, double base_z, double width, double height,
					  double length, double apex_offset, double yaw_deg);

// A fan blade: a thin cambered plate twisted along its span (closed surface).
struct BladeParams {
	double span = 140;          // mm, along local y
	double chord_root = 60;     // mm, chord at the root (s = 0)
	double chord_tip = 40;      // mm, chord at the tip (s = span)
	double twist_root_deg = 35; // section angle about the span axis at the root
	double twist_tip_deg = 10;  // and at the tip
	double camber = 0.08;       // camber height as a fraction of the chord (circular-ish arc)
	double thickness = 2.0;     // mm, plate thickness
	int chord_steps = 48;       // tessellation
	int span_steps = 120;
};
// Blade in its local frame (span along +y from 0, chord along x, span axis at
// z = 0), then turned by yaw_deg and moved to (x, y, z).
TriMesh blade_mesh(const BladeParams &p, const Vec3 &pos, double yaw_deg);

// Loads an ASCII PLY (vertex x y z first three properties; faces as
// "n i0 i1 ... " lists) or a Wavefront OBJ ("v", "f" with v, v/t, v//n, v/t/n;
// polygons are fanned into triangles). Binary PLY is not supported.
Status load_mesh(const std::string &path, TriMesh &out);
// Scales by `scale`, turns by yaw_deg about z, then translates.
void transform_mesh(TriMesh &m, double scale, double yaw_deg, const Vec3 &translate);

} // namespace fringe::sim
