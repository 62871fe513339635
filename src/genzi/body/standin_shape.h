#pragma once
// The stand-in body as an implicit surface: a tree of smooth unions (and, for the eye sockets, smooth
// subtractions) of round cones, ellipsoids, rounded boxes and lofts laid along the rest skeleton
// (standin_skeleton.h). value(p) < 0 inside, about the distance to the surface near it (exact for round
// cones and boxes, a first-order estimate for ellipsoids and lofts). Every primitive belongs to the joint
// whose bone carries it (a loft to several, by position along it), which seeds the skinning weights.
//
// Fingers are combined with a hard union among themselves and blended into the palm only, so neighbouring
// fingers never bridge; limbs, torso, neck and head blend with radii of 1-5 cm.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <bitset>
#include <vector>

namespace genzi::body::standin {

// A cross-section of a loft: an ellipse of half-axes (width, height) centred at (u, v) in the loft's
// frame, at position t along its axis.
struct LoftStation {
  double t, width, height, u, v;
};

struct Primitive {
  enum class Kind { round_cone, ellipsoid, rounded_box, loft };
  Kind kind = Kind::ellipsoid;
  Eigen::Vector3d a{0, 0, 0};        // cone start; ellipsoid / box centre
  Eigen::Vector3d b{0, 0, 0};        // cone end
  double r1 = 0, r2 = 0;             // cone radii at a and b; box rounding radius in r1
  Eigen::Vector3d extent{0, 0, 0};   // ellipsoid radii; box half extents inside the rounding
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  // ellipsoid / box / loft axes as columns
  // Loft: elliptic sections interpolated (Catmull-Rom) along frame column 2 from origin a, closed by
  // half-ellipsoid caps of these lengths.
  std::vector<LoftStation> stations;
  double cap_start = 0, cap_end = 0;
  int part = 0;                      // SMPL-X joint index
  // Optional: a loft spanning several joints' bones names them by position along its axis, split_parts[i]
  // below split_t[i] and the last one above them all.
  std::vector<double> split_t;
  std::vector<int> split_parts;
  Eigen::AlignedBox3d bounds;        // axis-aligned box around the primitive

  double distance(const Eigen::Vector3d& p) const;
  int part_of(const Eigen::Vector3d& p) const;
  void prepare();
  LoftStation section(double t) const;  // a loft's section at t (clamped to its stations)  // fills the bounds and the cached constants below from the fields above

 private:
  // Cached by prepare(): cone axis, length and the sine / cosine of its half-angle; inverse radii.
  Eigen::Vector3d axis_{0, 0, 0};
  double length_ = 0, sin_ = 0, cos_ = 1;
  Eigen::Vector3d inverse_extent_{0, 0, 0};
  bool axis_aligned_ = true;
};

class BodyShape {
 public:
  static constexpr std::size_t kMaxPrimitives = 128;
  using PrimitiveSet = std::bitset<kMaxPrimitives>;

  BodyShape();  // the stand-in body

  // Primitives farther than this from a region are dropped from its local field: larger than the largest
  // blend radius (5 cm) plus what nested blends add, so the surface is the same with and without them.
  static constexpr double kCullDistance = 0.08;

  double value(const Eigen::Vector3d& p) const { return evaluate(root_, p, nullptr); }
  // p moved onto the surface along the field's gradient (Newton steps); p itself where the gradient vanishes.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const;
  // The body part p belongs to: the joint of the nearest primitive, except that a limb's part starts at
  // its joint (points on the parent's side of the plane through the joint, across the bone, go to the
  // next nearest primitive), so the thighs do not claim the groin nor the upper arms the chest.
  int part_at(const Eigen::Vector3d& p) const;
  const std::vector<Primitive>& primitives() const { return primitives_; }
  Eigen::AlignedBox3d bounds() const;

  // The field with only the primitives within kCullDistance of `region` (the mesher's blocks): the others
  // are beyond every blend radius there, so it equals value() near the surface (the tests check it) and
  // stays well positive where they alone would have been close.
  class Local {
   public:
    double value(const Eigen::Vector3d& p) const { return shape_->evaluate(shape_->root_, p, &active_); }
    bool empty() const { return empty_; }

   private:
    friend class BodyShape;
    const BodyShape* shape_ = nullptr;
    PrimitiveSet active_;
    bool empty_ = true;
  };
  Local local(const Eigen::AlignedBox3d& region) const;

 private:
  struct Node {
    int primitive = -1;       // leaf: index into primitives_
    double blend = 0;         // inner node: smooth-union radius (0 = hard union)
    bool subtract = false;    // inner node: the first child minus the others (smooth over `blend`)
    std::vector<int> children;
    PrimitiveSet below;       // the primitives in this subtree
  };
  int leaf(Primitive primitive);
  int group(double blend, std::vector<int> children);
  int carve(double blend, int base, std::vector<int> holes);
  double evaluate(int node, const Eigen::Vector3d& p, const PrimitiveSet* active) const;

  std::vector<Primitive> primitives_;
  std::vector<Node> nodes_;
  int root_ = -1;
};

}  // namespace genzi::body::standin
