#include "genzi/lift/synthetic_cases.h"

#include <algorithm>
#include <fmt/format.h>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/import.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/views/select.h"

namespace genzi::lift {

namespace {

const scene::RoomAnchor& room_anchor(const std::string& name) {
  for (const scene::RoomAnchor& anchor : scene::builtin_room_anchors())
    if (anchor.name == name) return anchor;
  throw Error("the built-in room has no such anchor", {.field = "anchor", .value = name});
}

// A case on a built-in room anchor. `head_first` turns the facing into a head direction for lying (the room's
// bed faces +x, away from its headboard).
SyntheticCaseSpec room_case(std::string name, std::string prompt, const std::string& anchor_name, std::string pose,
                            std::string decoy, bool head_first = false, double setback = 0) {
  const scene::RoomAnchor& anchor = room_anchor(anchor_name);
  return {std::move(name), std::move(prompt), kBuiltinRoomScene, std::move(pose), anchor.point,
          head_first ? Eigen::Vector3d(-anchor.facing) : anchor.facing, std::move(decoy), setback};
}

std::vector<SyntheticCaseSpec> all_specs() {
  std::vector<SyntheticCaseSpec> specs;
  specs.push_back(room_case("room_bench_sit", "sit on the bench", "bench_seat", "sit", "stand"));
  specs.push_back(room_case("room_chair_sit", "sit on the chair", "chair_seat", "sit", "stand"));
  specs.push_back(room_case("room_bed_lie", "lie on the bed", "bed_top", "lie_back", "sit", true));
  specs.push_back(room_case("room_stairs_stand", "climb the stairs", "stairs_step1", "stand_stairs", "sit", false, 0.17));
  // Third-party scenes (data/scenes/INDEX.md); points and directions in file coordinates (y up).
  specs.push_back({"fzk_armchair_sit", "sit in the armchair", "fzk_haus/fzk_haus.glb", "sit", {10.84, 0.42, -2.53},
                   {-1, 0, 0}, "stand", 0});
  specs.push_back({"fzk_bed_lie", "lie on the double bed", "fzk_haus/fzk_haus.glb", "lie_back", {8.67, 0.50, -7.67},
                   {0, 0, -1}, "sit", 0});
  specs.push_back({"weight_bench_lie", "lie on the weight bench", "weight_bench_set/scene.gltf", "lie_back",
                   {1.5, 65.1, -50.8}, {0, 0, -1}, "sit", 0});
  // The temple's treads are about 0.75 units deep and 0.3-0.5 high: the tall-step pose, the supporting ankle
  // 10 cm ahead of the tread's centre so that the raised foot reaches the next tread and the toes clear the riser.
  specs.push_back({"temple_stairs_stand", "climb the front stairs", "japanese_temple/japanese_temple.glb",
                   "stand_high_step", {0, 0.60, 12.4}, {0, 0, -1}, "sit", -0.10});
  return specs;
}

}  // namespace

const std::vector<SyntheticCaseSpec>& synthetic_case_specs() {
  static const std::vector<SyntheticCaseSpec> specs = all_specs();
  return specs;
}

std::vector<SyntheticCaseSpec> select_case_specs(const std::vector<std::string>& filters) {
  std::vector<SyntheticCaseSpec> chosen;
  for (const std::string& filter : filters) {
    const bool any = std::any_of(synthetic_case_specs().begin(), synthetic_case_specs().end(),
                                 [&](const SyntheticCaseSpec& s) { return s.name.find(filter) != std::string::npos; });
    std::string names;
    for (const SyntheticCaseSpec& s : synthetic_case_specs()) names += (names.empty() ? "" : ", ") + s.name;
    require(any, "no benchmark case matches the filter", {.field = "--cases", .value = filter, .expected = names});
  }
  for (const SyntheticCaseSpec& s : synthetic_case_specs()) {
    const bool wanted = filters.empty() || std::any_of(filters.begin(), filters.end(), [&](const std::string& f) {
                          return s.name.find(f) != std::string::npos;
                        });
    if (wanted) chosen.push_back(s);
  }
  return chosen;
}

SyntheticCase build_case(const SyntheticCaseSpec& spec, const body::BodyModel& model, const Config& config,
                         const std::filesystem::path& scenes_dir) {
  SyntheticCase c;
  c.spec = spec;
  scene::Scene scene;
  if (spec.scene == kBuiltinRoomScene) {
    scene = scene::make_builtin_room();
  } else {
    const std::filesystem::path path = scenes_dir / spec.scene;
    require(std::filesystem::exists(path), "a benchmark case's scene file is missing",
            {.file = path.string(), .field = spec.name,
             .expected = "the shipped scenes (data/scenes, or --scenes DIR), or --cases naming only the built-in room cases"});
    scene = scene::load_scene(path, {.unit = config.text("scene.unit"), .up = config.text("scene.up")});
  }
  c.unit = scene.normalization.unit;
  c.metres_per_unit = scene.normalization.metres_per_unit;
  c.unit_reason = scene.normalization.unit_reason;
  c.point_world = scene.normalization.to_world(spec.point_file);
  const Eigen::Vector3d direction_world =
      scene.normalization.file_to_world.topLeftCorner<3, 3>() * spec.direction_file;

  const scene::RayIndex index(scene.mesh);
  const std::vector<double> box = config.numbers("sdf.box_size");
  require(box.size() == 3, "the SDF box needs three sizes", {.field = "sdf.box_size", .expected = "[x, y, z] (metres)"});
  c.sdf = scene::build_sdf(index, c.point_world, Eigen::Vector3d(box[0], box[1], box[2]), config.number("sdf.voxel_size"),
                           scene::parse_sign_method(config.text("sdf.sign")), float(config.number("sdf.sign_reach")));
  c.views = views::select_views(scene, index, spec.point_file, views::ViewOptions::from_config(config)).views;

  // The spec's direction first; if the body does not fit the furniture that way (an armrest, a backrest), the
  // other yaws, nearest first. The direction used is recorded and logged.
  const std::vector<PlacementTry> tries =
      try_placement_yaws(model, spec.pose, c.sdf, c.point_world, direction_world, spec.setback, spec.name);
  const auto placed = std::find_if(tries.begin(), tries.end(), [](const PlacementTry& t) { return t.placement.has_value(); });
  require(placed != tries.end(), "a benchmark case's ground truth fits no direction",
          {.field = spec.name, .value = tries.front().failure});
  c.truth = *placed->placement;
  c.decoy_joints = pose_body(model, spec.decoy_pose, c.truth.body.orientation, c.truth.body.transl).fit_joints;
  if (placed->yaw_from_hint_deg != 0.0)
    log::warn(fmt::format("case {}: placed turned {} degrees from its direction; that way: {}", spec.name,
                          placed->yaw_from_hint_deg, tries.front().failure));
  log::info(fmt::format("case {}: {} in {} ({} = {} m), {} views, direction ({:.2f}, {:.2f}); min SDF {:.4f} m, "
                        "non-collision {:.4f}, reference joints {:.3f} m above the point",
                        spec.name, spec.pose, spec.scene, c.unit, c.metres_per_unit, c.views.size(),
                        c.truth.direction.x(), c.truth.direction.y(), c.truth.metrics.min_psi,
                        c.truth.metrics.non_collision, c.truth.anchor_height));
  return c;
}

}  // namespace genzi::lift
