#include "genzi/body/standin_skeleton.h"

#include <cmath>

namespace genzi::body::standin {
namespace {

using Eigen::Vector3d;

Vector3d in_xz_plane(double degrees_towards_front) {
  const double a = degrees_towards_front * 3.14159265358979323846 / 180.0;
  return {std::cos(a), 0.0, std::sin(a)};
}

// The left hand, palm down, fingers along +x. The fingers fan out a little (as a relaxed flat hand does) so
// that the gaps between them grow from ~3 mm at the knuckles to ~8 mm at the middle joints: the mesher's
// finest voxels (2 mm) then keep every finger apart beyond the web.
std::array<DigitLayout, kDigits> make_left_hand() {
  std::array<DigitLayout, kDigits> hand{};
  hand[kIndex] = {{0.797, 0.093, 0.011}, in_xz_plane(8.0), {0.040, 0.024, 0.021}, {0.0085, 0.0080, 0.0072, 0.0065}};
  hand[kMiddle] = {{0.801, 0.093, -0.010}, in_xz_plane(1.5), {0.044, 0.027, 0.022}, {0.0088, 0.0082, 0.0074, 0.0066}};
  hand[kRing] = {{0.797, 0.093, -0.031}, in_xz_plane(-5.0), {0.041, 0.026, 0.021}, {0.0082, 0.0077, 0.0070, 0.0063}};
  hand[kPinky] = {{0.789, 0.092, -0.050}, in_xz_plane(-12.0), {0.032, 0.020, 0.019}, {0.0072, 0.0068, 0.0062, 0.0056}};
  // The thumb leaves the heel of the palm forwards, outwards and a little down, clear of the index finger.
  hand[kThumb] = {{0.718, 0.086, 0.006}, Vector3d(0.60, -0.28, 0.75).normalized(), {0.038, 0.031, 0.027},
                  {0.0125, 0.0105, 0.0095, 0.0085}};
  return hand;
}

RestSkeleton make_skeleton() {
  RestSkeleton s;
  auto& J = s.joints;
  auto& E = s.bone_ends;
  J[kPelvis] = {0.0, -0.350, 0.000};
  J[kSpine1] = {0.0, -0.240, -0.020};
  J[kSpine2] = {0.0, -0.115, -0.020};
  J[kSpine3] = {0.0, -0.045, -0.010};
  J[kNeck] = {0.0, 0.140, -0.030};
  J[kHead] = {0.0, 0.245, -0.005};
  J[kJaw] = {0.0, 0.282, 0.025};
  J[kLeftEye] = {0.032, 0.325, 0.080};
  J[kLeftHip] = {0.085, -0.430, -0.005};
  J[kLeftKnee] = {0.098, -0.830, 0.000};
  J[kLeftAnkle] = {0.098, -1.200, -0.035};
  J[kLeftFoot] = {0.110, -1.258, 0.090};
  J[kLeftCollar] = {0.070, 0.110, -0.020};
  J[kLeftShoulder] = {0.180, 0.100, -0.025};
  J[kLeftElbow] = {0.450, 0.095, -0.030};
  J[kLeftWrist] = {0.700, 0.093, -0.022};

  E[kPelvis] = J[kSpine1];
  E[kSpine1] = J[kSpine2];
  E[kSpine2] = J[kSpine3];
  E[kSpine3] = J[kNeck];
  E[kNeck] = J[kHead];
  E[kHead] = {0.0, kCrownY, 0.0};
  E[kJaw] = {0.0, 0.212, 0.062};  // chin
  E[kLeftEye] = J[kLeftEye] + Vector3d(0, 0, 0.012);
  E[kLeftHip] = J[kLeftKnee];
  E[kLeftKnee] = J[kLeftAnkle];
  E[kLeftAnkle] = J[kLeftFoot];
  E[kLeftFoot] = {0.106, -1.262, 0.185};  // tip of the toes
  E[kLeftCollar] = J[kLeftShoulder];
  E[kLeftShoulder] = J[kLeftElbow];
  E[kLeftElbow] = J[kLeftWrist];

  const auto& hand = left_hand_layout();
  E[kLeftWrist] = hand[kMiddle].base;
  for (int d = 0; d < kDigits; ++d) {
    Vector3d p = hand[d].base;
    for (int seg = 0; seg < 3; ++seg) {
      const int j = digit_joint(true, d, seg);
      J[j] = p;
      p += hand[d].length[seg] * hand[d].direction;
      E[j] = p;
    }
  }

  // The right side mirrors the left.
  for (const auto& [left, right] : left_right_pairs()) {
    J[right] = mirror_x(J[left]);
    E[right] = mirror_x(E[left]);
  }
  return s;
}

}  // namespace

int digit_joint(bool left, int digit, int segment) {
  return (left ? kLeftHandFirst : kRightHandFirst) + 3 * digit + segment;
}

const std::array<DigitLayout, kDigits>& left_hand_layout() {
  static const std::array<DigitLayout, kDigits> hand = make_left_hand();
  return hand;
}

const std::vector<std::pair<int, int>>& left_right_pairs() {
  static const std::vector<std::pair<int, int>> pairs = [] {
    std::vector<std::pair<int, int>> p = {{kLeftHip, kRightHip},           {kLeftKnee, kRightKnee},
                                          {kLeftAnkle, kRightAnkle},       {kLeftFoot, kRightFoot},
                                          {kLeftCollar, kRightCollar},     {kLeftShoulder, kRightShoulder},
                                          {kLeftElbow, kRightElbow},       {kLeftWrist, kRightWrist},
                                          {kLeftEye, kRightEye}};
    for (int j = 0; j < 15; ++j) p.emplace_back(kLeftHandFirst + j, kRightHandFirst + j);
    return p;
  }();
  return pairs;
}

int on_side(bool left, int left_joint) {
  if (left) return left_joint;
  for (const auto& [l, r] : left_right_pairs())
    if (l == left_joint) return r;
  return left_joint;
}

const std::array<int, kJoints>& joint_parents() {
  static const std::array<int, kJoints> parents = [] {
    std::array<int, kJoints> p{};
    const int body[22] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
    for (int j = 0; j < 22; ++j) p[j] = body[j];
    p[kJaw] = p[kLeftEye] = p[kRightEye] = kHead;
    for (int side = 0; side < 2; ++side) {
      const int first = side == 0 ? kLeftHandFirst : kRightHandFirst;
      const int wrist = side == 0 ? kLeftWrist : kRightWrist;
      for (int d = 0; d < kDigits; ++d) {
        p[first + 3 * d] = wrist;
        p[first + 3 * d + 1] = first + 3 * d;
        p[first + 3 * d + 2] = first + 3 * d + 1;
      }
    }
    return p;
  }();
  return parents;
}

const RestSkeleton& rest_skeleton() {
  static const RestSkeleton skeleton = make_skeleton();
  return skeleton;
}

}  // namespace genzi::body::standin
