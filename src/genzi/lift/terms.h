#pragma once
// The energy terms of a fit (reference-spec §6.5), by the names the config and the loss trace use.
#include <array>
#include <cstddef>
#include <string_view>

namespace genzi::lift {

enum class Term {
  view_count,       // L_VS = relu(tau - sum w), only with >= tau valid views
  joint2d_torso,    // robust 2D fit of the 6 torso joints
  joint2d_limb,     // robust 2D fit of the 11 limb joints
  pose_prior,       // VPoser latent L2 (or the axis-angle L2 without VPoser)
  betas,            // shape prior with the beta0 weight
  scene_intersect,  // mean SDF depth of the vertices below the margin
  scene_nocontact,  // min SDF - margin when nothing penetrates
  self_intersect,   // cone distance-field penalty of the intersecting triangle pairs
  angle,            // the reference's angle prior
  floating,         // mean sigmoid(10 (t_z - p_z)); off in the reference
  joint3d,          // robust distance to the prior's 3D joints; off in the reference
};
inline constexpr std::size_t kNumTerms = 11;
inline constexpr std::array<Term, kNumTerms> kAllTerms = {
    Term::view_count, Term::joint2d_torso, Term::joint2d_limb,    Term::pose_prior, Term::betas,   Term::scene_intersect,
    Term::scene_nocontact, Term::self_intersect, Term::angle, Term::floating, Term::joint3d};

// "view_count", "joint2d_torso", ... (the config key under lift.weights.stageN and the trace's field name).
std::string_view term_name(Term term);

}  // namespace genzi::lift
