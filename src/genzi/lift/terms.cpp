#include "genzi/lift/terms.h"

namespace genzi::lift {

std::string_view term_name(Term term) {
  switch (term) {
    case Term::view_count: return "view_count";
    case Term::joint2d_torso: return "joint2d_torso";
    case Term::joint2d_limb: return "joint2d_limb";
    case Term::pose_prior: return "pose_prior";
    case Term::betas: return "betas";
    case Term::scene_intersect: return "scene_intersect";
    case Term::scene_nocontact: return "scene_nocontact";
    case Term::self_intersect: return "self_intersect";
    case Term::angle: return "angle";
    case Term::floating: return "floating";
    case Term::joint3d: return "joint3d";
  }
  return "unknown";  // unreachable for valid enumerators; keeps -Wreturn-type quiet
}

}  // namespace genzi::lift
