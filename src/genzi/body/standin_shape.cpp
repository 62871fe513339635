#include "genzi/body/standin_shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "genzi/body/standin_skeleton.h"
#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::AlignedBox3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kFar = 1e3;  // the value of a dropped primitive: outside everything, beyond every blend

// Polynomial smooth minimum: exactly min(a, b) once |a - b| >= k, so distant parts never influence each
// other, and 1-Lipschitz like its arguments.
double smooth_min(double a, double b, double k) {
  if (k <= 0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * h * h * k;
}

Primitive round_cone(const Vector3d& a, double r1, const Vector3d& b, double r2, int part) {
  Primitive p;
  p.kind = Primitive::Kind::round_cone;
  p.a = a;
  p.b = b;
  p.r1 = r1;
  p.r2 = r2;
  p.part = part;
  return p;
}

Primitive ellipsoid(const Vector3d& centre, const Vector3d& radii, int part) {
  Primitive p;
  p.kind = Primitive::Kind::ellipsoid;
  p.a = centre;
  p.extent = radii;
  p.part = part;
  return p;
}

Primitive rounded_box(const Vector3d& centre, const Vector3d& half_extent, double rounding, int part) {
  Primitive p;
  p.kind = Primitive::Kind::rounded_box;
  p.a = centre;
  p.extent = half_extent;
  p.r1 = rounding;
  p.part = part;
  return p;
}

// Loft frame for a vertical loft: sections in (x, z), axis along y.
Matrix3d vertical_frame() {
  Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, 1,   //
      0, 1, 0;
  return m;
}

Primitive loft(const Matrix3d& frame, std::vector<LoftStation> stations, double cap_start, double cap_end, int part) {
  Primitive p;
  p.kind = Primitive::Kind::loft;
  p.frame = frame;
  p.stations = std::move(stations);
  p.cap_start = cap_start;
  p.cap_end = cap_end;
  p.part = part;
  return p;
}

}  // namespace

void Primitive::prepare() {
  bounds = AlignedBox3d();
  axis_aligned_ = frame.isIdentity(0.0);
  switch (kind) {
    case Kind::round_cone:
      length_ = (b - a).norm();
      axis_ = (b - a) / length_;
      sin_ = (r1 - r2) / length_;
      cos_ = std::sqrt(std::max(0.0, 1.0 - sin_ * sin_));
      bounds.extend(a - Vector3d::Constant(r1));
      bounds.extend(a + Vector3d::Constant(r1));
      bounds.extend(b - Vector3d::Constant(r2));
      bounds.extend(b + Vector3d::Constant(r2));
      break;
    case Kind::loft: {
      require(stations.size() >= 2, "stand-in loft needs two stations");
      Eigen::AlignedBox3d local;
      for (const LoftStation& s : stations) {
        local.extend(Vector3d(s.u - s.width, s.v - s.height, s.t));
        local.extend(Vector3d(s.u + s.width, s.v + s.height, s.t));
      }
      local.min().z() -= cap_start;
      local.max().z() += cap_end;
      for (int corner = 0; corner < 8; ++corner) bounds.extend(a + frame * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
      break;
    }
    case Kind::ellipsoid:
    case Kind::rounded_box: {
      inverse_extent_ = extent.cwiseInverse();
      const Vector3d half = frame.cwiseAbs() * (extent + Vector3d::Constant(kind == Kind::rounded_box ? r1 : 0.0));
      bounds.extend(a - half);
      bounds.extend(a + half);
      break;
    }
  }
}

double Primitive::distance(const Vector3d& p) const {
  switch (kind) {
    case Kind::round_cone: {
      // In the plane of the axis: t along it from a, q away from it. The lateral surface is the line
      // tangent to both end circles, with outward normal (sin th, cos th), sin th = (r1 - r2) / L; s is the
      // position along that line, 0 and L cos th where it touches the end spheres.
      const Vector3d pa = p - a;
      const double t = pa.dot(axis_);
      const double q = std::sqrt(std::max(0.0, pa.squaredNorm() - t * t));
      const double s = t * cos_ - q * sin_;
      if (s < 0) return std::sqrt(t * t + q * q) - r1;
      if (s > length_ * cos_) return std::sqrt((t - length_) * (t - length_) + q * q) - r2;
      return t * sin_ + q * cos_ - r1;
    }
    case Kind::ellipsoid: {
      // k0 (k0 - 1) / k1: the usual first-order distance estimate, exact on the surface and close near it.
      const Vector3d local = axis_aligned_ ? Vector3d(p - a) : Vector3d(frame.transpose() * (p - a));
      const Vector3d scaled = local.cwiseProduct(inverse_extent_);
      const double k0 = scaled.norm();
      const double k1 = scaled.cwiseProduct(inverse_extent_).norm();
      if (k1 < 1e-12) return -extent.minCoeff();
      return k0 * (k0 - 1.0) / k1;
    }
    case Kind::rounded_box: {
      const Vector3d local = axis_aligned_ ? Vector3d(p - a) : Vector3d(frame.transpose() * (p - a));
      const Vector3d q = local.cwiseAbs() - extent;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r1;
    }
    case Kind::loft: {
      // The ellipsoid estimate again, on the section at this t; beyond the ends the section is held and
      // the cap adds an axial half-axis.
      const Vector3d local = axis_aligned_ ? Vector3d(p - a) : Vector3d(frame.transpose() * (p - a));
      const double t0 = stations.front().t, t1 = stations.back().t;
      const LoftStation s = section(std::clamp(local.z(), t0, t1));
      const double du = (local.x() - s.u) / s.width, dv = (local.y() - s.v) / s.height;
      double k0 = du * du + dv * dv;
      double k1 = du * du / (s.width * s.width) + dv * dv / (s.height * s.height);
      if (local.z() < t0 || local.z() > t1) {
        const double cap = local.z() < t0 ? cap_start : cap_end;
        const double dt = (local.z() < t0 ? local.z() - t0 : local.z() - t1) / cap;
        k0 += dt * dt;
        k1 += dt * dt / (cap * cap);
      }
      k0 = std::sqrt(k0);
      k1 = std::sqrt(k1);
      if (k1 < 1e-12) return -std::min(s.width, s.height);
      return k0 * (k0 - 1.0) / k1;
    }
  }
  return kFar;
}

LoftStation Primitive::section(double t) const {
  // Cubic Hermite between stations with Catmull-Rom slopes (one-sided at the ends): smooth profiles.
  const std::size_t n = stations.size();
  std::size_t i = 0;
  while (i + 2 < n && t > stations[i + 1].t) ++i;
  const LoftStation& s0 = stations[i];
  const LoftStation& s1 = stations[i + 1];
  auto slope = [&](std::size_t k, double LoftStation::*f) {
    const std::size_t lo = k == 0 ? 0 : k - 1, hi = std::min(n - 1, k + 1);
    return (stations[hi].*f - stations[lo].*f) / (stations[hi].t - stations[lo].t);
  };
  const double h = s1.t - s0.t;
  const double x = std::clamp((t - s0.t) / h, 0.0, 1.0);
  const double x2 = x * x, x3 = x2 * x;
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x, h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  LoftStation out{t, 0, 0, 0, 0};
  for (double LoftStation::*f : {&LoftStation::width, &LoftStation::height, &LoftStation::u, &LoftStation::v})
    out.*f = h00 * s0.*f + h10 * h * slope(i, f) + h01 * s1.*f + h11 * h * slope(i + 1, f);
  return out;
}

int Primitive::part_of(const Vector3d& p) const {
  if (split_t.empty()) return part;
  const double t = (frame.transpose() * (p - a)).z();
  std::size_t k = 0;
  while (k < split_t.size() && t >= split_t[k]) ++k;
  return split_parts[k];
}

int BodyShape::leaf(Primitive primitive) {
  require(primitives_.size() < kMaxPrimitives, "stand-in body: too many primitives");
  primitive.prepare();
  primitives_.push_back(primitive);
  Node node{static_cast<int>(primitives_.size()) - 1, 0.0, false, {}, {}};
  node.below.set(primitives_.size() - 1);
  nodes_.push_back(node);
  return static_cast<int>(nodes_.size()) - 1;
}

int BodyShape::carve(double blend, int base, std::vector<int> holes) {
  holes.insert(holes.begin(), base);
  const int node = group(blend, std::move(holes));
  nodes_[static_cast<std::size_t>(node)].subtract = true;
  return node;
}

int BodyShape::group(double blend, std::vector<int> children) {
  Node node{-1, blend, false, std::move(children), {}};
  for (const int child : node.children) node.below |= nodes_[static_cast<std::size_t>(child)].below;
  nodes_.push_back(std::move(node));
  return static_cast<int>(nodes_.size()) - 1;
}

double BodyShape::evaluate(int node, const Vector3d& p, const PrimitiveSet* active) const {
  const Node& n = nodes_[static_cast<std::size_t>(node)];
  if (active && (n.below & *active).none()) return kFar;
  if (n.primitive >= 0) return primitives_[static_cast<std::size_t>(n.primitive)].distance(p);
  if (n.subtract) {
    double value = evaluate(n.children.front(), p, active);
    for (std::size_t c = 1; c < n.children.size(); ++c)
      value = -smooth_min(-value, evaluate(n.children[c], p, active), n.blend);
    return value;
  }
  double value = kFar;
  for (const int child : n.children) value = smooth_min(value, evaluate(child, p, active), n.blend);
  return value;
}

Vector3d BodyShape::project(const Vector3d& p) const {
  const Local field = local(AlignedBox3d(p - Vector3d::Constant(0.02), p + Vector3d::Constant(0.02)));
  if (field.empty()) return p;
  constexpr double h = 1e-5;
  Vector3d x = p;
  for (int it = 0; it < 4; ++it) {
    const double f = field.value(x);
    if (std::abs(f) < 1e-8) break;
    Vector3d g;
    for (int a = 0; a < 3; ++a) {
      Vector3d d = Vector3d::Zero();
      d[a] = h;
      g[a] = (field.value(x + d) - field.value(x - d)) / (2 * h);
    }
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12) break;
    Vector3d step = f / g2 * g;
    if (step.norm() > 0.005) step *= 0.005 / step.norm();  // stay on this sheet of the surface
    x -= step;
  }
  return x;
}

namespace {

// A limb's part starts at its joint: a point on the parent's side of the plane through the joint, across
// the bone, belongs to the parent even where the limb's rounded end is nearer (the top of the thigh
// would otherwise claim the groin and lower belly, the upper arm the chest beside the armpit).
bool starts_at_joint(int joint) {
  switch (joint) {
    case kLeftHip: case kRightHip: case kLeftKnee: case kRightKnee: case kNeck: case kLeftCollar:
    case kRightCollar: case kLeftShoulder: case kRightShoulder: case kLeftElbow: case kRightElbow:
      return true;
    default:
      return joint >= kLeftHandFirst;
  }
}

bool may_own(int joint, const Vector3d& p) {
  if (!starts_at_joint(joint)) return true;
  const RestSkeleton& s = rest_skeleton();
  const Vector3d& a = s.joints[static_cast<std::size_t>(joint)];
  return (p - a).dot(s.bone_ends[static_cast<std::size_t>(joint)] - a) >= 0;
}

}  // namespace

int BodyShape::part_at(const Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  int part = kPelvis;
  for (const Primitive& prim : primitives_) {
    const double d = prim.distance(p);
    if (d >= best) continue;
    const int candidate = prim.part_of(p);
    if (!may_own(candidate, p)) continue;
    best = d;
    part = candidate;
  }
  return part;
}

AlignedBox3d BodyShape::bounds() const {
  AlignedBox3d box;
  for (const Primitive& p : primitives_) box.extend(p.bounds);
  return box;
}

BodyShape::Local BodyShape::local(const AlignedBox3d& region) const {
  Local local;
  local.shape_ = this;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    if (primitives_[i].bounds.exteriorDistance(region) < kCullDistance) {
      local.active_.set(i);
      local.empty_ = false;
    }
  }
  return local;
}

BodyShape::BodyShape() {
  const RestSkeleton& skeleton = rest_skeleton();
  const auto& J = skeleton.joints;

  // Torso: one loft of elliptic sections from the crotch to the shoulders (y up), split among the pelvis
  // and spine joints at the joints' heights, with buttocks and pectorals on it.
  Primitive trunk = loft(vertical_frame(), {{-0.44, 0.150, 0.092, 0.0, -0.015},
                                       {-0.37, 0.165, 0.105, 0.0, -0.015},
                                       {-0.27, 0.152, 0.102, 0.0, -0.002},
                                       {-0.17, 0.142, 0.100, 0.0, 0.002},
                                       {-0.07, 0.148, 0.102, 0.0, 0.000},
                                       {0.03, 0.160, 0.106, 0.0, -0.002},
                                       {0.10, 0.158, 0.098, 0.0, -0.012}},
                         0.05, 0.06, kSpine3);
  trunk.split_t = {J[kSpine1].y(), J[kSpine2].y(), J[kSpine3].y()};
  trunk.split_parts = {kPelvis, kSpine1, kSpine2, kSpine3};
  const int torso = group(0.04, {
      leaf(trunk),
      leaf(ellipsoid({0.066, -0.420, -0.045}, {0.080, 0.090, 0.075}, kPelvis)),   // buttocks
      leaf(ellipsoid({-0.066, -0.420, -0.045}, {0.080, 0.090, 0.075}, kPelvis)),
      leaf(ellipsoid({0.062, 0.030, 0.045}, {0.065, 0.050, 0.055}, kSpine3)),    // pectorals
      leaf(ellipsoid({-0.062, 0.030, 0.045}, {0.065, 0.050, 0.055}, kSpine3)),
  });
  const int neck = leaf(round_cone({0.0, 0.100, -0.030}, 0.058, {0.0, 0.270, -0.008}, 0.050, kNeck));

  // Head: cranium and the jaw's lower face with brow, cheekbones, mouth and chin; eye sockets carved out
  // with eyeballs in them; then nose and ears.
  std::vector<int> face = {
      leaf(ellipsoid({0.0, 0.325, 0.000}, {0.078, 0.095, 0.100}, kHead)),
      leaf(ellipsoid({0.0, 0.262, 0.030}, {0.058, 0.058, 0.070}, kJaw)),
      leaf(ellipsoid({0.0, 0.252, 0.068}, {0.036, 0.028, 0.032}, kJaw)),     // mouth
      leaf(ellipsoid({0.0, 0.216, 0.060}, {0.022, 0.014, 0.018}, kJaw)),     // chin
  };
  std::vector<int> sockets, head_parts;
  for (const double s : {1.0, -1.0}) {
    face.push_back(leaf(ellipsoid({s * 0.042, 0.300, 0.062}, {0.025, 0.018, 0.022}, kHead)));  // cheekbone
    face.push_back(leaf(ellipsoid({s * 0.030, 0.347, 0.080}, {0.024, 0.009, 0.010}, kHead)));  // brow
    sockets.push_back(leaf(ellipsoid({s * 0.033, 0.326, 0.104}, {0.019, 0.014, 0.017}, kHead)));
    head_parts.push_back(leaf(ellipsoid({s * 0.032, 0.325, 0.080}, Vector3d::Constant(0.0125), kHead)));  // eyeball
    head_parts.push_back(leaf(ellipsoid({s * 0.077, 0.305, -0.008}, {0.012, 0.030, 0.018}, kHead)));      // ear
  }
  head_parts.insert(head_parts.begin(), carve(0.008, group(0.03, face), sockets));
  head_parts.push_back(leaf(round_cone({0.0, 0.322, 0.092}, 0.007, {0.0, 0.287, 0.113}, 0.011, kHead)));  // nose
  const int head = group(0.01, head_parts);

  std::vector<int> arms, legs;
  for (const bool left : {true, false}) {
    const double s = left ? 1.0 : -1.0;
    auto at = [s](double x, double y, double z) { return Vector3d(s * x, y, z); };
    auto side = [left](int left_joint) { return on_side(left, left_joint); };

    // Hand: palm and wrist, the thumb blended wide (its ball), the four fingers hard-joined and blended
    // into the palm only.
    std::vector<int> fingers;
    int thumb = -1;
    for (int d = 0; d < kDigits; ++d) {
      const DigitLayout& digit = left_hand_layout()[static_cast<std::size_t>(d)];
      std::vector<int> segments;
      for (int seg = 0; seg < 3; ++seg) {
        const int j = digit_joint(left, d, seg);
        const Vector3d a = J[static_cast<std::size_t>(j)];
        Vector3d b = skeleton.bone_ends[static_cast<std::size_t>(j)];
        const double ra = digit.radius[static_cast<std::size_t>(seg)];
        const double rb = digit.radius[static_cast<std::size_t>(seg) + 1];
        if (seg == 2) b -= rb * (b - a).normalized();  // the tip sphere ends at the bone end
        segments.push_back(leaf(round_cone(a, ra, b, rb, j)));
      }
      const int chain = group(0.0, segments);
      if (d == kThumb)
        thumb = chain;
      else
        fingers.push_back(chain);
    }
    const int wrist = side(kLeftWrist);
    const int palm = group(0.018, {
        leaf(rounded_box(at(0.750, 0.092, -0.0195), {0.043, 0.006, 0.0325}, 0.008, wrist)),
        leaf(ellipsoid(at(0.700, 0.093, -0.021), {0.030, 0.019, 0.030}, wrist)),
        thumb,
    });
    const int hand = group(0.009, {palm, group(0.0, fingers)});

    const int shoulder = side(kLeftShoulder), elbow = side(kLeftElbow);
    const Vector3d& js = J[static_cast<std::size_t>(shoulder)];
    const Vector3d& je = J[static_cast<std::size_t>(elbow)];
    const int arm = group(0.014, {
        group(0.02, {
            leaf(round_cone(js, 0.050, je, 0.038, shoulder)),
            leaf(round_cone(je, 0.038, at(0.675, 0.093, -0.022), 0.024, elbow)),
            leaf(ellipsoid(at(0.520, 0.095, -0.028), {0.085, 0.036, 0.040}, elbow)),  // forearm muscles
        }),
        hand,
    });
    const int collar = side(kLeftCollar);
    arms.push_back(group(0.03, {
        leaf(round_cone(at(0.030, 0.125, -0.025), 0.052, at(0.175, 0.108, -0.025), 0.048, collar)),
        arm,
    }));

    const int hip = side(kLeftHip), knee = side(kLeftKnee), ankle = side(kLeftAnkle), foot = side(kLeftFoot);
    const Vector3d& jh = J[static_cast<std::size_t>(hip)];
    const Vector3d& jk = J[static_cast<std::size_t>(knee)];
    const Vector3d& ja = J[static_cast<std::size_t>(ankle)];
    // Foot: a loft along z from the heel to the toes (flat on the floor), a big-toe bulge on its inner side.
    Primitive sole = loft(Matrix3d::Identity(), {{-0.045, 0.028, 0.030, s * 0.097, -1.248},
                                                {0.000, 0.033, 0.040, s * 0.098, -1.240},
                                                {0.060, 0.040, 0.029, s * 0.102, -1.251},
                                                {0.115, 0.045, 0.018, s * 0.106, -1.262},
                                                {0.160, 0.040, 0.013, s * 0.109, -1.267}},
                          0.03, 0.022, ankle);
    sole.split_t = {J[static_cast<std::size_t>(foot)].z()};
    sole.split_parts = {ankle, foot};
    const int foot_shape = group(0.008, {
        leaf(sole),
        leaf(ellipsoid(at(0.084, -1.266, 0.158), {0.014, 0.012, 0.026}, foot)),  // big toe
    });
    legs.push_back(group(0.02, {
        group(0.03, {
            leaf(round_cone(jh, 0.085, jk, 0.052, hip)),
            leaf(round_cone(jk, 0.052, ja, 0.034, knee)),
            leaf(ellipsoid(at(0.098, -0.950, -0.030), {0.050, 0.100, 0.052}, knee)),  // calf
        }),
        foot_shape,
    }));
  }

  root_ = group(0.035, {
      group(0.03, {torso, neck}),
      group(0.0, arms),
  });
  root_ = group(0.04, {root_, group(0.0, legs)});
  root_ = group(0.03, {root_, head});
}

}  // namespace genzi::body::standin
