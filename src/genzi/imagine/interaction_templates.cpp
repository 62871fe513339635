#include "genzi/imagine/interaction_templates.h"

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <fmt/format.h>
#include <initializer_list>
#include <string>

#include "genzi/core/error.h"

namespace genzi::imagine {

namespace {

using Words = std::vector<std::string_view>;

Words joined(std::initializer_list<Words> parts) {
  Words all;
  for (const Words& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

// The library. Order matters: it breaks ties (see choose_template), so the most ordinary reading of a verb comes
// first (stand, then sit on a chair, then lie on the back). A verb with a space ("go up") matches those words in a
// row.
std::vector<InteractionTemplate> build_library() {
  // Verb forms several templates share.
  const Words sit = {"sit", "sits", "sitting", "sat", "seated", "perch", "perches", "perched", "perching"};
  const Words lie = {"lie", "lies", "lying", "lay", "lays", "laying", "lain", "recline", "reclines", "reclining",
                     "reclined", "sleep", "sleeps", "sleeping", "slept", "nap", "naps", "napping", "napped"};
  const Words rest = {"rest", "rests", "resting", "rested", "relax", "relaxes", "relaxing", "relaxed", "lounge",
                      "lounges", "lounging", "lounged"};
  const Words stand = {"stand", "stands", "standing", "stood", "wait", "waits", "waiting", "waited"};
  const Words lean = {"lean", "leans", "leaning", "leaned", "leant", "prop", "props", "propped", "propping"};
  const Words walk = {"walk", "walks", "walking", "walked", "stroll", "strolls", "strolling", "strolled", "wander",
                      "wanders", "wandering", "wandered", "pace", "paces", "pacing", "paced", "stride", "strides",
                      "striding", "strode", "step", "stepping", "stepped", "go", "goes", "going", "went",
                      "head", "heads", "heading", "headed", "move", "moves", "moving", "moved"};
  const Words climb = {"climb", "climbs", "climbing", "climbed", "ascend", "ascends", "ascending", "ascended",
                       "go up", "goes up", "going up", "went up", "gone up", "walk up", "walks up", "walking up",
                       "walked up", "step up", "steps up", "stepping up", "stepped up", "mount", "mounts",
                       "mounting", "mounted"};
  const Words bathe = {"bathe", "bathes", "bathing", "bathed", "soak", "soaks", "soaking", "soaked"};
  return {
      {"stand", "standing relaxed on the floor, arms down", "stand", SupportSurface::floor,
       stand, {"floor", "ground", "room", "window", "door", "doorway", "wall", "rug", "carpet"}, "sit"},
      {"sit_chair", "sitting upright on a chair or armchair, feet on the floor", "sit", SupportSurface::seat,
       joined({sit, rest}), {"chair", "chairs", "armchair", "armchairs", "seat", "recliner"}, "stand"},
      {"sit_sofa", "sitting on a sofa or couch, feet on the floor", "sit", SupportSurface::seat,
       joined({sit, rest}), {"sofa", "sofas", "couch", "couches", "settee", "loveseat"}, "stand"},
      {"sit_bench", "sitting on a bench, feet on the floor", "sit", SupportSurface::seat,
       joined({sit, rest}), {"bench", "benches", "pew"}, "stand"},
      {"sit_stool", "sitting on a stool, feet on the floor", "sit", SupportSurface::seat,
       sit, {"stool", "stools", "barstool", "ottoman", "pouf"}, "stand"},
      {"sit_bed", "sitting on the edge of a bed, feet on the floor", "sit", SupportSurface::seat,
       sit, {"bed", "beds", "mattress", "bedside"}, "lie_back"},
      {"sit_floor", "sitting on the floor, legs forward", "sit_floor", SupportSurface::floor,
       joined({sit, rest}), {"floor", "ground", "rug", "carpet", "mat", "grass", "legged"}, "stand"},
      {"lie_back", "lying on the back on a bed", "lie_back", SupportSurface::bed,
       joined({lie, rest}), {"bed", "beds", "mattress", "back"}, "sit"},
      {"lie_side", "lying on one side on a bed", "lie_side", SupportSurface::bed,
       joined({lie, rest}), {"side", "sideways", "curled", "fetal", "bed", "beds", "mattress"}, "lie_back"},
      {"lie_floor", "lying on the back on the floor", "lie_back", SupportSurface::floor,
       joined({lie, rest}), {"floor", "ground", "rug", "carpet", "mat", "grass"}, "sit_floor"},
      {"lie_sofa", "lying on the back on a sofa or bench", "lie_back", SupportSurface::bed,
       joined({lie, rest}), {"sofa", "sofas", "couch", "couches", "settee", "bench", "benches"}, "sit"},
      {"lie_bathtub", "reclining in a bathtub, leant back against its end", "recline", SupportSurface::bed,
       joined({lie, rest, sit, bathe}), {"bathtub", "bathtubs", "tub", "bath", "jacuzzi"}, "sit"},
      {"lean_counter", "standing at a counter or table, leaning on it with both hands", "lean", SupportSurface::floor,
       lean,
       {"counter", "countertop", "worktop", "table", "desk", "bar", "shelf", "cabinet", "sink", "kitchen", "island"},
       "stand"},
      {"lean_rail", "standing at a rail, railing or window sill, leaning on it with both hands", "lean",
       SupportSurface::floor, lean,
       {"rail", "railing", "railings", "banister", "balustrade", "balcony", "fence", "window", "windowsill", "sill",
        "ledge", "wall"}, "stand"},
      {"crouch", "crouching (squatting) on the floor", "crouch", SupportSurface::floor,
       {"crouch", "crouches", "crouching", "crouched", "squat", "squats", "squatting", "squatted", "hunker",
        "hunkering", "duck", "ducking", "ducked"}, {"floor", "ground"}, "stand"},
      {"kneel", "kneeling upright on both knees on the floor", "kneel", SupportSurface::floor,
       {"kneel", "kneels", "kneeling", "knelt", "kneeled"}, {"floor", "ground", "rug", "carpet", "mat", "knees"},
       "stand"},
      {"reach_up", "standing, reaching up with both arms", "reach_up", SupportSurface::floor,
       {"reach", "reaches", "reaching", "reached", "stretch", "stretches", "stretching", "stretched", "grab", "grabs",
        "grabbing", "grabbed"},
       {"shelf", "shelves", "cabinet", "cupboard", "ceiling", "top", "lamp", "light", "up", "high"}, "stand"},
      {"walk", "walking across the floor, mid-stride", "walk", SupportSurface::floor,
       walk, {"room", "floor", "hallway", "corridor", "hall", "across", "through"}, "stand"},
      {"climb_stairs", "climbing stairs, one foot on the next step up", "stand_stairs", SupportSurface::step,
       joined({climb, walk, stand}),
       {"stairs", "stair", "staircase", "stairway", "stairwell", "steps", "upstairs"}, "stand"},
      {"step_up", "stepping up onto a tall step or platform", "stand_high_step", SupportSurface::step,
       climb, {"platform", "ledge", "box", "crate", "stage", "podium"}, "stand"},
  };
}

const std::vector<InteractionTemplate>& library() {
  static const std::vector<InteractionTemplate> templates = build_library();
  return templates;
}

constexpr std::string_view kFallbackTemplate = "stand";

// The first entry of `phrases` found in `words` (a phrase "go up" matches consecutive words), or "".
std::string_view first_match(const std::vector<std::string>& words, const std::vector<std::string_view>& phrases) {
  for (std::size_t start = 0; start < words.size(); ++start) {
    for (std::string_view phrase : phrases) {
      std::size_t word = start;
      std::size_t pos = 0;
      bool matched = true;
      while (pos <= phrase.size()) {
        const std::size_t space = std::min(phrase.find(' ', pos), phrase.size());
        if (word >= words.size() || words[word] != phrase.substr(pos, space - pos)) {
          matched = false;
          break;
        }
        ++word;
        pos = space + 1;
      }
      if (matched) return phrase;
    }
  }
  return {};
}

// Every noun of the template that occurs in the prompt, in the template's order.
std::vector<std::string_view> noun_matches(const std::vector<std::string>& words, const InteractionTemplate& t) {
  std::vector<std::string_view> found;
  for (std::string_view noun : t.nouns) {
    if (!first_match(words, {noun}).empty()) found.push_back(noun);
  }
  return found;
}

std::string quoted_list(const std::vector<std::string_view>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) text += i + 1 == items.size() ? " and " : ", ";
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) about "'" + std::string(...).
    text += '\'';
    text += items[i];
    text += '\'';
  }
  return text;
}

}  // namespace

std::string_view support_surface_name(SupportSurface surface) {
  switch (surface) {
    case SupportSurface::seat: return "seat";
    case SupportSurface::bed: return "bed";
    case SupportSurface::floor: return "floor";
    case SupportSurface::step: return "step";
  }
  return "?";
}

std::span<const InteractionTemplate> interaction_templates() { return library(); }

const InteractionTemplate& interaction_template(std::string_view name) {
  std::string known;
  for (const InteractionTemplate& t : library()) {
    if (t.name == name) return t;
    known += (known.empty() ? "" : ", ") + std::string(t.name);
  }
  throw Error("unknown interaction template", {.field = "template", .value = std::string(name), .expected = known});
}

std::vector<std::string> prompt_words(std::string_view prompt) {
  std::vector<std::string> words;
  std::string word;
  for (char c : prompt) {
    const auto u = static_cast<unsigned char>(c);
    // ASCII letters only: bytes of multi-byte UTF-8 characters separate words like punctuation does.
    if (u < 128 && std::isalpha(u)) {
      word += static_cast<char>(std::tolower(u));
    } else if (!word.empty()) {
      words.push_back(std::move(word));
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

// Scoring. A template is a candidate when one of its verbs occurs in the prompt; a candidate's score is the
// number of its nouns that occur. The highest score wins; equal scores go to the earlier template in the library
// (the more ordinary reading), and the other equal candidates are the alternatives. So "sitting on a bench"
// chooses sit_bench (verb and noun) over sit_chair (verb only), "lying on her side on the bed" chooses lie_side
// (two nouns) over lie_back (one), and plain "sitting" chooses sit_chair, the first template with that verb.
// No candidate at all: the fallback template "stand", with fallback = true.
TemplateChoice choose_template(std::string_view prompt) {
  const std::vector<std::string> words = prompt_words(prompt);
  struct Candidate {
    const InteractionTemplate* t;
    std::string_view verb;
    std::vector<std::string_view> nouns;
  };
  std::vector<Candidate> candidates;
  for (const InteractionTemplate& t : library()) {
    const std::string_view verb = first_match(words, t.verbs);
    if (!verb.empty()) candidates.push_back({&t, verb, noun_matches(words, t)});
  }

  TemplateChoice choice;
  if (candidates.empty()) {
    choice.chosen = &interaction_template(kFallbackTemplate);
    choice.fallback = true;
    choice.reason = fmt::format("no template's verb occurs in the prompt; fallback {}", kFallbackTemplate);
    return choice;
  }
  const Candidate* best = &candidates.front();
  for (const Candidate& c : candidates) {
    if (c.nouns.size() > best->nouns.size()) best = &c;
  }
  for (const Candidate& c : candidates) {
    if (&c != best && c.nouns.size() == best->nouns.size()) choice.alternatives.push_back(c.t->name);
  }
  choice.chosen = best->t;
  if (best->nouns.empty()) {
    choice.reason = fmt::format("verb '{}' matches {} (no noun of a template with that verb occurs; {} comes first "
                                "in the library)", best->verb, best->t->name, best->t->name);
  } else {
    choice.reason = fmt::format("verb '{}' and noun{} {} match {}", best->verb, best->nouns.size() > 1 ? "s" : "",
                                quoted_list(best->nouns), best->t->name);
  }
  return choice;
}

}  // namespace genzi::imagine
