#pragma once
// How a fit parameterises the body pose, recorded in its outputs. With VPoser weights the 21 body joints are
// decoded from a 32-d latent (the reference's setup); without them the 63 axis-angle numbers are optimised
// directly, regularised by the angle prior and the axis-angle L2 prior (priors.h) instead of the latent L2.
#include <string_view>

namespace genzi::body {

enum class PoseSpace { vposer, axis_angle };

std::string_view pose_space_name(PoseSpace space);         // "vposer" | "axis_angle"
std::string_view pose_space_description(PoseSpace space);  // one line for logs and output metadata
// Throws genzi::Error for anything but the two names.
PoseSpace parse_pose_space(std::string_view name);

}  // namespace genzi::body
