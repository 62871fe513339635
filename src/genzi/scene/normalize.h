#pragma once
// The map from file coordinates to the world frame (metres, right-handed, +z up): choosing the unit and the up
// axis, and applying them. Every choice comes with a human-readable reason, because a wrong guess must be easy to
// spot in `genzi scene info` and easy to override (--unit, --up).
//
// Up axis ("auto"): the format's convention when it has one (glTF/GLB: +y by spec; FBX: the file's UpAxis; Collada:
// Assimp converts to +y), otherwise a guess from the surface orientation (guess_up_axis).
//
// Unit ("auto"): the format's unit (glTF: metres by spec; FBX: the file's UnitScaleFactor; formats without one:
// metres assumed) is kept when it makes the scene's height (its extent along the up axis) plausible for
// human-scale content, i.e. within [plausible_min_height_m, plausible_max_height_m]. Otherwise the unit among
// m, cm, mm (and the format's own unit) whose height lies in that range and is closest on a log scale to
// typical_height_m is chosen. Inches are never guessed: they are within a factor 2.54 of centimetres, too close to
// tell apart from an extent, so they come only from the file's metadata or from the caller. Scenes that are too
// flat to have a meaningful height, or implausible under every unit, keep the format's unit.
#include <string>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

inline constexpr double plausible_min_height_m = 0.2;   // below: a single small object at most
inline constexpr double plausible_max_height_m = 50.0;  // above: taller than any scene people interact with
inline constexpr double typical_height_m = 3.0;         // a room: the tie-break between cm and mm
inline constexpr double flat_ratio = 0.02;              // height below this fraction of the width: no height cue

// What a file format (by its spec or in the file's own metadata) says about its unit and up axis.
// (Every member has an initialiser so designated initialisers may name only some without -Wextra warnings.)
struct FormatConvention {
  std::string unit{};         // "m", "cm", "mm" or "in"; empty when the format has no unit
  std::string unit_source{};  // why, e.g. "glTF 2.0 specifies metres"
  char up = 0;                // 'y' or 'z'; 0 when the format has no up axis
  std::string up_source{};
  // Without an up axis: the one the format's files usually have, used when the surface does not tell.
  char usual_up = 'z';
  std::string usual_up_source = "the world's own axis, as nothing else tells";
};

// Metres per unit of "m", "cm", "mm" or "in". Throws genzi::Error naming `field` for anything else.
double metres_per_unit(const std::string& unit, const std::string& field = "unit");

// world = file_to_world * [file, 1] for a file with the given up axis ('y' or 'z') and unit size.
// +y up: world = s * (x, -z, y), the proper rotation about +x by +90 degrees, so the file's +y becomes +z, its +z
// (glTF's "front") becomes -y, and handedness is kept. +z up: world = s * (x, y, z).
Eigen::Matrix4d file_to_world_matrix(char up, double metres_per_unit);

struct UpChoice {
  char up = 'z';
  std::string reason;
};

// Guesses whether +y or +z is up for a mesh in file coordinates, from area-weighted face normals:
// 1. an open surface (a scan: floor seen from above, no underside) has a clear net area facing up, so an axis whose
//    net upward-facing area is at least 10% of the total, and beats the other axis's, wins;
// 2. otherwise (closed models face both ways equally) the axis with the most surface facing along it wins when it
//    leads by 10%: floors, seats, table tops and ceilings outweigh the walls facing either horizontal axis;
// 3. otherwise `fallback` (the format's customary axis), reported as such.
UpChoice guess_up_axis(const TriangleMesh& file_mesh, char fallback, const std::string& fallback_source);

struct UnitChoice {
  std::string unit;
  double metres_per_unit = 1;
  std::string reason;
};

// Chooses the unit of a scene `height` file units tall and `width` wide (its largest horizontal extent), by the
// rule in the header comment. `convention.unit` empty means the format has none (metres are then assumed).
UnitChoice choose_unit(double height, double width, const FormatConvention& convention);

// Decides the normalisation of a mesh in file coordinates. `unit` is "auto" or a unit; `up` is "auto", "y" or
// "z"; explicit values win and are reported as given. Throws genzi::Error (field "unit" / "up") on other values.
Normalization choose_normalization(const TriangleMesh& file_mesh, const FormatConvention& convention,
                                   const std::string& unit, const std::string& up);

// Moves a mesh from file to world coordinates in place: positions by file_to_world, normals by its rotation.
void apply(const Normalization& normalization, TriangleMesh& mesh);

}  // namespace genzi::scene
