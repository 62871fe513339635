#pragma once
// Template mode's interaction library: each template is a body pose from the pose library
// (lift/synthetic_poses.h) plus how it meets the scene, and the words of a prompt that choose it.
//
// Template mode stands in for diffusion inpainting plus 2D pose estimation when no image model is given: it poses
// a template at the interaction point and reports what a perfect-but-noisy detector would see (template_source.h).
// No image model is involved, and every output of a template-mode run says so.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "genzi/lift/synthetic_poses.h"

namespace genzi::imagine {

// Which surface the template's anchor rests on, for finding it near the interaction point.
enum class SupportSurface {
  seat,   // a raised horizontal surface at sitting height (chair, bench, stool, sofa, bed edge)
  bed,    // a raised horizontal surface to lie on (bed, sofa, bench, bathtub bottom)
  floor,  // the floor or the ground, or any walkable surface under the point
  step,   // a stair tread
};
std::string_view support_surface_name(SupportSurface surface);  // "seat" | "bed" | "floor" | "step"

struct InteractionTemplate {
  std::string_view name;         // e.g. "sit_chair"
  std::string_view description;  // one line, for run.json and the report
  std::string_view pose;         // a lift::synthetic_poses() name
  SupportSurface support = SupportSurface::floor;
  // Prompt words that choose this template: verbs (any form listed: "sit", "sitting", "sits", "seated") and
  // nouns ("bench"). Matching is on whole lower-case words.
  std::vector<std::string_view> verbs;
  std::vector<std::string_view> nouns;
  std::string_view decoy_pose;   // the pose an inconsistent view shows instead (another library pose)
};

// Every template, at least: stand, sit (chair, bench, stool, floor), lie (back, side), lean (rail or counter),
// crouch, kneel, reach up, walk, climb stairs, and bed and bathtub variants. Each pose name exists in
// lift::synthetic_poses().
std::span<const InteractionTemplate> interaction_templates();
// Throws genzi::Error (field "template") for an unknown name, listing the known ones.
const InteractionTemplate& interaction_template(std::string_view name);

// The template a prompt asks for, and why.
struct TemplateChoice {
  const InteractionTemplate* chosen = nullptr;
  std::string reason;      // e.g. "verb 'sitting' and noun 'bench' match sit_bench"
  bool fallback = false;   // no verb matched: the fallback template (stand) was used
  std::vector<std::string_view> alternatives;  // other templates that matched equally well, best first
};

// Scoring, documented in the .cpp and tested: a template needs a verb match to be chosen; among those, the one
// with the most of its nouns in the prompt wins, then the earlier one in the library. No verb match: the fallback
// "stand" with fallback = true (the caller warns). Never throws for any text.
TemplateChoice choose_template(std::string_view prompt);

// The prompt's lower-case words (letters only; everything else separates words).
std::vector<std::string> prompt_words(std::string_view prompt);

}  // namespace genzi::imagine
