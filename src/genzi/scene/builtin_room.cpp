#include "genzi/scene/builtin_room.h"

#include <array>

#include "genzi/scene/scene_builder.h"

namespace genzi::scene {
namespace {

using Eigen::Vector3f;

// Room shell.
constexpr float half_x = 3.0f, half_y = 2.5f, wall_height = 2.6f;
constexpr float tile = 1.0f, tile_thickness = 0.1f;

// Furniture dimensions (reference points chosen so that no solid corner lands on another solid's corner).
constexpr float bench_x0 = -2.3f, bench_y0 = -1.7f, bench_length = 1.4f, bench_depth = 0.4f, seat_height = 0.45f;
constexpr float chair_x0 = 0.375f, chair_y0 = -1.7f, chair_size = 0.45f;
constexpr float bed_x0 = -2.84f, bed_y0 = 0.6f, bed_length = 2.0f, bed_width = 1.4f, mattress_top = 0.55f;
constexpr float table_x0 = 0.0f, table_y0 = -0.4f, table_length = 1.2f, table_depth = 0.8f, table_top = 0.75f;
constexpr float stairs_x0 = 0.5f, stairs_y0 = 1.3f, stairs_width = 1.0f;
constexpr float step_rise = 0.17f, step_run = 0.28f, landing_length = 1.0f;
constexpr int num_steps = 4;
constexpr float landing_height = num_steps * step_rise;  // 0.68 m: the fourth tread is level with the landing

// Four square legs under a slab spanning [x0, x1] x [y0, y1], inset so their corners stay off the slab's.
void legs(SceneBuilder& b, float x0, float y0, float x1, float y1, float top, float size, float inset, int material) {
  for (const float x : {x0 + inset, x1 - inset - size}) {
    for (const float y : {y0 + inset, y1 - inset - size}) b.box({x, y, 0.f}, {x + size, y + size, top}, material);
  }
}

// The staircase and its landing as one closed solid: the side profile (a stack of columns of rising height,
// the last one the landing) extruded across y in [y0, y1]. One solid rather than touching boxes, so the sign
// test sees a single surface piece with no internal faces.
void staircase(SceneBuilder& b, int material) {
  struct Column {
    float x0, x1, height;
  };
  std::vector<Column> columns;
  for (int k = 0; k < num_steps; ++k) {
    columns.push_back({stairs_x0 + step_run * float(k), stairs_x0 + step_run * float(k + 1), step_rise * float(k + 1)});
  }
  const float landing_x0 = stairs_x0 + step_run * num_steps;
  columns.push_back({landing_x0, landing_x0 + landing_length, landing_height});

  const float y0 = stairs_y0, y1 = stairs_y0 + stairs_width;
  float previous_height = 0.f;
  for (const Column& c : columns) {
    const Vector3f lo(c.x0, y0, 0.f), hi(c.x1, y1, c.height);
    auto p = [&](int x, int y, float z) { return Vector3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z); };
    b.quad(p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0), material);                          // bottom, -z
    b.quad(p(0, 0, c.height), p(1, 0, c.height), p(1, 1, c.height), p(0, 1, c.height), material);  // tread, +z
    b.quad(p(0, 0, 0), p(1, 0, 0), p(1, 0, c.height), p(0, 0, c.height), material);            // side, -y
    b.quad(p(0, 1, 0), p(0, 1, c.height), p(1, 1, c.height), p(1, 1, 0), material);            // side, +y
    if (c.height > previous_height) {  // riser from the previous tread (or the floor), -x
      b.quad(p(0, 0, previous_height), p(0, 0, c.height), p(0, 1, c.height), p(0, 1, previous_height), material);
    }
    previous_height = c.height;
  }
  const Column& last = columns.back();
  b.quad({last.x1, y0, 0.f}, {last.x1, y1, 0.f}, {last.x1, y1, last.height}, {last.x1, y0, last.height},
         material);  // back of the landing, +x
}

void floor_and_walls(SceneBuilder& b) {
  const std::array<int, 2> floor = {b.material({0.40f, 0.30f, 0.20f}), b.material({0.34f, 0.25f, 0.16f})};
  const int walls = b.material({0.70f, 0.68f, 0.62f});
  const int tiles_x = int(2 * half_x / tile), tiles_y = int(2 * half_y / tile);
  for (int i = 0; i < tiles_x; ++i) {
    for (int j = 0; j < tiles_y; ++j) {
      const float x = -half_x + tile * float(i), y = -half_y + tile * float(j);
      b.box({x, y, -tile_thickness}, {x + tile, y + tile, 0.f}, floor[(i + j) % 2]);
    }
  }
  // The walls reach 5 cm below the floor top (hidden by the tiles) so no wall corner sits on a tile corner.
  constexpr float z0 = -0.05f, z1 = wall_height;
  const Vector3f lo(-half_x, -half_y, z0), hi(half_x, half_y, z1);
  auto p = [&](int x, int y, int z) { return Vector3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
  b.quad(p(0, 0, 0), p(0, 0, 1), p(1, 0, 1), p(1, 0, 0), walls);  // y = -2.5, facing +y
  b.quad(p(0, 1, 0), p(1, 1, 0), p(1, 1, 1), p(0, 1, 1), walls);  // y = +2.5, facing -y
  b.quad(p(0, 0, 0), p(0, 1, 0), p(0, 1, 1), p(0, 0, 1), walls);  // x = -3, facing +x
  b.quad(p(1, 0, 0), p(1, 0, 1), p(1, 1, 1), p(1, 1, 0), walls);  // x = +3, facing -x
}

void furnish(SceneBuilder& b) {
  const int dark_wood = b.material({0.25f, 0.13f, 0.06f});
  const int chair_wood = b.material({0.50f, 0.30f, 0.12f});
  const int cushion = b.material({0.08f, 0.32f, 0.14f});
  const int bed_wood = b.material({0.32f, 0.18f, 0.09f});
  const int mattress = b.material({0.55f, 0.60f, 0.75f});
  const int light_wood = b.material({0.62f, 0.44f, 0.24f});
  const int stone = b.material({0.42f, 0.42f, 0.46f});

  // Bench: a 5 cm slab on four legs, no back.
  constexpr float slab = 0.05f;
  b.box({bench_x0, bench_y0, seat_height - slab}, {bench_x0 + bench_length, bench_y0 + bench_depth, seat_height},
        dark_wood);
  legs(b, bench_x0, bench_y0, bench_x0 + bench_length, bench_y0 + bench_depth, seat_height - slab, 0.05f, 0.05f,
       dark_wood);

  // Chair: cushioned seat on legs, backrest on the -y edge (the sitter faces +y, towards the table).
  b.box({chair_x0, chair_y0, seat_height - slab}, {chair_x0 + chair_size, chair_y0 + chair_size, seat_height},
        cushion);
  legs(b, chair_x0, chair_y0, chair_x0 + chair_size, chair_y0 + chair_size, seat_height - slab, 0.04f, 0.02f,
       chair_wood);
  b.box({chair_x0 + 0.01f, chair_y0, seat_height}, {chair_x0 + chair_size - 0.01f, chair_y0 + 0.05f, 0.95f},
        chair_wood);

  // Bed: wooden base, mattress on top, headboard at the -x end.
  constexpr float base_top = 0.30f;
  b.box({bed_x0 + 0.01f, bed_y0 + 0.01f, 0.f}, {bed_x0 + bed_length - 0.01f, bed_y0 + bed_width - 0.01f, base_top},
        bed_wood);
  b.box({bed_x0, bed_y0, base_top}, {bed_x0 + bed_length, bed_y0 + bed_width, mattress_top}, mattress);
  b.box({bed_x0 - 0.06f, bed_y0 - 0.02f, 0.f}, {bed_x0, bed_y0 + bed_width + 0.02f, 1.0f}, bed_wood);

  // Table: a 4 cm top on legs.
  constexpr float top_slab = 0.04f;
  b.box({table_x0, table_y0, table_top - top_slab}, {table_x0 + table_length, table_y0 + table_depth, table_top},
        light_wood);
  legs(b, table_x0, table_y0, table_x0 + table_length, table_y0 + table_depth, table_top - top_slab, 0.06f, 0.03f,
       light_wood);

  staircase(b, stone);
}

// The room's dimensions are whole millimetres, computed in float for the mesh; anchors round them back to the
// exact decimal millimetre, so an anchor's height reads 0.45 rather than 0.4499999881.
RoomAnchor anchor(std::string name, const Eigen::Vector3d& point, const Eigen::Vector3d& facing,
                  std::string surface) {
  const Eigen::Vector3d exact = (point * 1000.0).array().round() / 1000.0;
  return {std::move(name), exact, facing, std::move(surface), exact.z()};
}

}  // namespace

Scene make_builtin_room() {
  SceneBuilder b;
  floor_and_walls(b);
  furnish(b);
  return b.build("builtin room");
}

const std::vector<RoomAnchor>& builtin_room_anchors() {
  static const std::vector<RoomAnchor> anchors = [] {
    const Eigen::Vector3d plus_x(1, 0, 0), minus_x(-1, 0, 0), plus_y(0, 1, 0), minus_y(0, -1, 0);
    std::vector<RoomAnchor> a;
    a.push_back(anchor("bench_seat", {bench_x0 + bench_length / 2.0, bench_y0 + bench_depth / 2.0, seat_height},
                       plus_y, "seat"));
    // Seat centre in x; in y halfway between the backrest's front (y0 + 0.05) and the seat's front edge.
    a.push_back(anchor("chair_seat", {chair_x0 + chair_size / 2.0, chair_y0 + (0.05 + chair_size) / 2.0, seat_height},
                       plus_y, "seat"));
    a.push_back(anchor("bed_top", {bed_x0 + bed_length / 2.0, bed_y0 + bed_width / 2.0, mattress_top}, plus_x, "bed"));
    for (int k = 0; k < num_steps; ++k) {
      a.push_back(anchor("stairs_step" + std::to_string(k + 1),
                         {stairs_x0 + step_run * (k + 0.5), stairs_y0 + stairs_width / 2.0, step_rise * (k + 1)},
                         plus_x, "step"));
    }
    a.push_back(anchor("floor_free", {2.1, -0.9, 0.0}, minus_x, "floor"));
    a.push_back(anchor("landing",
                       {stairs_x0 + step_run * num_steps + landing_length / 2.0, stairs_y0 + stairs_width / 2.0,
                        landing_height},
                       minus_y, "step"));
    return a;
  }();
  return anchors;
}

}  // namespace genzi::scene
