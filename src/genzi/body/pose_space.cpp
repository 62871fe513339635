#include "genzi/body/pose_space.h"

#include <string>

#include "genzi/core/error.h"

namespace genzi::body {

std::string_view pose_space_name(PoseSpace space) {
  return space == PoseSpace::vposer ? "vposer" : "axis_angle";
}

std::string_view pose_space_description(PoseSpace space) {
  return space == PoseSpace::vposer
             ? "body pose decoded from a 32-d VPoser v2 latent; priors: latent L2 and angle prior"
             : "body pose optimised directly as 21 x 3 axis-angle; priors: axis-angle L2 and angle prior";
}

PoseSpace parse_pose_space(std::string_view name) {
  if (name == "vposer") return PoseSpace::vposer;
  if (name == "axis_angle") return PoseSpace::axis_angle;
  throw Error("unknown pose space", {.field = "pose_space", .value = std::string(name), .expected = "vposer or axis_angle"});
}

}  // namespace genzi::body
